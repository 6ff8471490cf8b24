"""Orientation in the task workspace: quadrature convergence, capability maps, the tilt study.

    python studies/orientation/run.py [--only convergence,capability,tilt] [--out DIR] [--quick]
                                      [--workers N | --scheduler ADDRESS]

(``--only tilt-replot`` redoes the tilt study's analysis and figure from ``DIR/summary_tilt.json``.)

Writes the figures into ``studies/orientation/figures/`` (committed) and the numbers into
``DIR/summary_<stage>.json`` (default ``results/orientation``). See the README next to this script.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import hexa_sym as hs
from hexa_sym.robots.hexa.paper import TABLE2, table2_designs, table2_point

HERE = Path(__file__).resolve().parent
FIGS = HERE / "figures"
log = logging.getLogger("orientation")

TASK = "tilt=10,torsion=15"
CONV_RULES = ("gauss:1", "gauss:2", "gauss:3", "gauss:4", "gauss:6", "gauss:8")
CONV_REFERENCE = "gauss:12"
CONV_POSITIONS = "gauss:4"
TILTS = (0, 5, 10, 15)
STUDY_RULE = "lobatto:3,8,1"   # rings at 0°, ~T/√2 and T with 8 azimuths, torsion 0
CAP_POINTS = (1, 60, 120)


def _mpl():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 150, "axes.grid": True, "grid.alpha": 0.35,
                         "font.size": 9})
    return plt


def _env() -> dict:
    import casadi
    import pymoo
    return {"machine": platform.machine(), "platform": platform.platform(), "cpu_count": os.cpu_count(),
            "python": sys.version.split()[0], "numpy": np.__version__, "casadi": casadi.__version__,
            "pymoo": pymoo.__version__, "hexa_sym": hs.__version__}


# ----------------------------------------------------------------------------------------- convergence
def convergence(quick: bool) -> dict:
    """η_J, η_M of Table 2 point 60 on the task set tilt ≤ 10°, torsion ±15° against the orientation rule."""
    d = table2_point(60)
    rules = CONV_RULES[:4] if quick else CONV_RULES
    ref_rule = "gauss:6" if quick else CONV_REFERENCE
    out = {"design": "Table 2 point 60", "orientations": TASK, "positions": CONV_POSITIONS, "rows": []}
    g = hs.make_grid(CONV_POSITIONS, orientations=TASK, orientation_rule=ref_rule)
    r = hs.global_indices(d, grid=g)
    out["reference"] = {"rule": ref_rule, "n_orientations": g.n_orientations, "n_poses": g.n,
                        "eta_J": float(r.eta_J[0]), "eta_M": float(r.eta_M[0])}
    level = hs.global_indices(d, grid=CONV_POSITIONS)
    out["level"] = {"eta_J": float(level.eta_J[0]), "eta_M": float(level.eta_M[0])}
    for kind in ("gauss", "lobatto"):
        for rule in rules:
            rule = rule.replace("gauss", kind)
            if kind == "lobatto" and rule.endswith(":1"):
                continue
            g = hs.make_grid(CONV_POSITIONS, orientations=TASK, orientation_rule=rule)
            r = hs.global_indices(d, grid=g)
            out["rows"].append({"rule": rule, "kind": kind, "n_orientations": g.n_orientations,
                                "eta_J": float(r.eta_J[0]), "eta_M": float(r.eta_M[0]),
                                "err_J": float(r.eta_J[0] - out["reference"]["eta_J"]),
                                "err_M": float(r.eta_M[0] - out["reference"]["eta_M"])})
    paper_pos = hs.global_indices(d, grid=hs.task_grid("hexa-6d"))
    out["hexa-6d"] = {"eta_J": float(paper_pos.eta_J[0]), "eta_M": float(paper_pos.eta_M[0])}
    plt = _mpl()
    fig, axes = plt.subplots(1, 2, figsize=(8.4, 3.4))
    for ax, key, lab in ((axes[0], "err_J", r"$\eta_J$"), (axes[1], "err_M", r"$\eta_M$")):
        for kind, mk in (("gauss", "o-"), ("lobatto", "s--")):
            rows = [x for x in out["rows"] if x["kind"] == kind]
            ax.loglog([x["n_orientations"] for x in rows], [max(abs(x[key]), 1e-12) for x in rows], mk,
                      label=f"{kind}:n")
        ax.set_xlabel("orientations per position")
        ax.set_ylabel(f"|{lab} − reference|")
        ax.set_title(f"{lab}: reference {out['reference'][key.replace('err', 'eta')]:.5f}")
        ax.legend()
    fig.suptitle(f"Orientation quadrature, Table 2 point 60, tilt ≤ 10°, torsion ±15°, positions "
                 f"{CONV_POSITIONS}; reference {ref_rule}")
    fig.tight_layout()
    fig.savefig(FIGS / "orientation_convergence.png")
    plt.close(fig)
    return out


# ----------------------------------------------------------------------------------------- capability
def capability(quick: bool) -> dict:
    from hexa_sym.indices.capability import capability_maps
    n = 9 if quick else 15
    zs = (0.25, 0.30, 0.35)
    res = {}
    maps = {}
    for p in CAP_POINTS:
        t = time.perf_counter()
        m = capability_maps(table2_point(p), n=n, z_planes=zs)
        maps[p] = m
        res[str(p)] = {"seconds": time.perf_counter() - t,
                       "tilt_deg": {f"z={z:g}": {"min": float(np.nanmin(m.tilt_deg[k])),
                                                 "centre": float(m.tilt_deg[k][n // 2, n // 2]),
                                                 "max": float(np.nanmax(m.tilt_deg[k]))}
                                    for k, z in enumerate(zs)},
                       "torsion_deg": {f"z={z:g}": {"min": float(np.nanmin(m.torsion_deg[k])),
                                                    "centre": float(m.torsion_deg[k][n // 2, n // 2])}
                                       for k, z in enumerate(zs)}}
    for p in CAP_POINTS:      # which constraints end the tilt / torsion just past the edge
        res[str(p)]["binding"] = _binding(table2_point(p), maps[p], n)
    plt = _mpl()
    for key, stem, lab, levels in (
            ("tilt_deg", "capability_tilt", "largest tilt in every azimuth [deg]", [15, 20, 25, 30]),
            ("torsion_deg", "capability_torsion", "largest torsion range ± [deg] (level)", [70, 75, 80, 85])):
        vmax = max(float(np.nanmax(getattr(m, key))) for m in maps.values())
        fig, axes = plt.subplots(len(zs), len(CAP_POINTS), figsize=(9, 8.4), squeeze=False)
        for j, p in enumerate(CAP_POINTS):
            m = maps[p]
            for k, z in enumerate(zs):
                ax = axes[k, j]
                ax.grid(False)
                im = ax.imshow(getattr(m, key)[k].T, origin="lower", vmin=0, vmax=vmax, cmap="viridis",
                               extent=[m.x[0] * 1e3, m.x[-1] * 1e3, m.y[0] * 1e3, m.y[-1] * 1e3])
                cs = ax.contour(m.x * 1e3, m.y * 1e3, getattr(m, key)[k].T, levels=levels,
                                colors="w", linewidths=0.6)
                ax.clabel(cs, fmt="%g°", fontsize=7)
                ax.set_title(f"point {p}, z = {z:.2f} m", fontsize=8)
                if k == len(zs) - 1:
                    ax.set_xlabel("x [mm]")
                if j == 0:
                    ax.set_ylabel("y [mm]")
        fig.colorbar(im, ax=axes, shrink=0.6, label=lab)
        fig.suptitle(f"Orientation capability of Table 2 points 1, 60, 120 (paper mode): {lab}")
        fig.savefig(FIGS / f"{stem}.png")
        plt.close(fig)
    return res


def _binding(design, m, n) -> dict:
    """Constraint names violated 0.1° past the tilt edge (worst azimuth) and the torsion edge, at the
    centre and at the corner (x, y) = (+h, +h) of each z plane."""
    from hexa_sym.indices.capability import pose_constraints
    from hexa_sym.indices.constraints import constraint_names
    from hexa_sym.workspace.orientation import orientation_poses
    names = constraint_names("paper")
    out = {}
    for k, z in enumerate(m.z):
        for tag, (i, j) in (("centre", (n // 2, n // 2)), ("corner", (n - 1, n - 1))):
            pos = [m.x[i], m.y[j], z]
            az = 2 * np.pi * np.arange(36) / 36
            t, s = np.radians(m.tilt_deg[k, i, j] + 0.1), np.radians(m.torsion_deg[k, i, j] + 0.1)
            ang = np.vstack([np.column_stack([np.full(36, t), az, np.zeros(36)]), [[0, 0, s], [0, 0, -s]]])
            G = pose_constraints(design, np.column_stack([np.tile(pos, (38, 1)), orientation_poses(ang)]))
            out[f"z={z:g} {tag}"] = {
                "tilt": sorted({names[c] for c in np.flatnonzero(G[:36].max(axis=0) > 0)}),
                "torsion": sorted({names[c] for c in np.flatnonzero(G[36:].max(axis=0) > 0)})}
    return out


# ----------------------------------------------------------------------------------------- tilt study
def _nondominated(F: np.ndarray) -> np.ndarray:
    keep = np.ones(len(F), bool)
    for i in range(len(F)):
        dom = np.all(F >= F[i], axis=1) & np.any(F > F[i], axis=1)
        keep[i] = not dom.any()
    return keep


def tilt_run(tilt: float, seed: int, budget: int, mode: str):
    """One optimisation of the tilt study (a Dask task when a client is given): (X, F, wall time)."""
    from hexa_sym.optim import optimize
    g = hs.make_grid("paper", orientations=f"tilt={tilt}", orientation_rule=STUDY_RULE)
    r = optimize("nsga2", budget=budget, seed=seed, grid=g, mode=mode)
    return r.X, r.F, r.wall_time


def tilt_study(quick: bool, budget: int, seeds: int, mode: str = "paper", client=None) -> dict:
    from hexa_sym.distributed import run_tasks
    res = {"algo": "nsga2", "budget": budget, "seeds": list(range(seeds)), "rule": STUDY_RULE,
           "torsion_deg": 0, "positions": "paper", "mode": mode, "levels": {}}
    jobs = [dict(tilt=T, seed=s, budget=budget, mode=mode) for T in TILTS for s in range(seeds)]
    names = [f"tilt {j['tilt']:g} seed {j['seed']}" for j in jobs]
    runs = dict(zip(((j["tilt"], j["seed"]) for j in jobs),
                    run_tasks(client, tilt_run, jobs, names, desc="tilt study", logger=log)))
    for T in TILTS:
        g = hs.make_grid("paper", orientations=f"tilt={T}", orientation_rule=STUDY_RULE)
        Xs, Fs, times = (list(v) for v in zip(*(runs[(T, s)] for s in range(seeds))))
        X, F = np.vstack(Xs), np.vstack(Fs)
        k = _nondominated(F)
        X, F = X[k], F[k]
        o = np.argsort(F[:, 1])
        X, F = X[o], F[o]
        cv = hs.constraint_values(table2_designs(), grid=g, mode=mode)
        res["levels"][str(T)] = {
            "n_orientations": g.n_orientations, "n_poses": g.n, "wall_time_s": times,
            "front_X": X.tolist(), "front_F": F.tolist(),
            "end_eta_J": {"X": X[np.argmax(F[:, 0])].tolist(), "F": F[np.argmax(F[:, 0])].tolist()},
            "end_eta_M": {"X": X[np.argmax(F[:, 1])].tolist(), "F": F[np.argmax(F[:, 1])].tolist()},
            "table2_feasible": dict(zip(TABLE2[:, 0].astype(int).astype(str).tolist(),
                                        cv.feasible.tolist())),
            "table2_eta": np.column_stack([cv.indices.eta_J, cv.indices.eta_M]).tolist(),
            "table2_violated": {str(int(p)): [cv.names[i] for i in np.flatnonzero(cv.G[j] > 0)]
                                for j, p in enumerate(TABLE2[:, 0])},
        }
    return tilt_analysis(res)


def tilt_analysis(res: dict) -> dict:
    """Hypervolumes, the level front re-checked on every tilted grid, and the figure (from stored runs)."""
    from pymoo.indicators.hv import HV
    from hexa_sym.optim.benchmark.metrics import REF_POINT
    hv = HV(ref_point=np.asarray(REF_POINT, float))
    X0 = np.array(res["levels"]["0"]["front_X"])
    for T in TILTS:
        L = res["levels"][str(T)]
        F = np.array(L["front_F"])
        L["hypervolume"] = float(hv(-F))
        g = hs.make_grid("paper", orientations=f"tilt={T}", orientation_rule=res["rule"])
        cv = hs.constraint_values(X0, grid=g, mode=res["mode"])
        ok = cv.feasible
        F0 = np.column_stack([cv.indices.eta_J, cv.indices.eta_M])[ok]
        L["level_front_on_this_grid"] = {
            "n": int(len(X0)), "n_feasible": int(ok.sum()),
            "best_eta_J": float(F0[:, 0].max()) if ok.any() else None,
            "best_eta_M": float(F0[:, 1].max()) if ok.any() else None,
            "hypervolume": float(hv(-F0)) if ok.any() else 0.0,
            "violated": sorted({cv.names[c] for c in np.flatnonzero((cv.G[~ok] > 0).any(axis=0))})}
    plt = _mpl()
    fig, axes = plt.subplots(2, 2, figsize=(9.5, 7.0))
    for T in TILTS:
        L = res["levels"][str(T)]
        F, X = np.array(L["front_F"]), np.array(L["front_X"])
        lab = f"tilt ≤ {T}°"
        axes[0, 0].plot(F[:, 1], F[:, 0], ".", ms=3, label=lab)
        for ax, j in ((axes[0, 1], 2), (axes[1, 0], 1), (axes[1, 1], 0)):
            ax.plot(F[:, 1], X[:, j], ".", ms=3, label=lab)
    if res["mode"] == "paper":
        axes[0, 0].plot(TABLE2[:, 2], TABLE2[:, 1], "kx", ms=5, label="paper Table 2 (level)")
    axes[0, 0].set_ylabel(r"$\eta_J$")
    axes[0, 0].set_title("Pareto fronts (union of seeds)")
    for ax, lab in ((axes[0, 1], r"$\theta_P$ [deg]"), (axes[1, 0], r"$r_P$ [m]"), (axes[1, 1], r"$r_B$ [m]")):
        ax.set_ylabel(lab)
        ax.set_title(f"{lab} along the front")
    from matplotlib.ticker import MaxNLocator
    for ax in axes.ravel():
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.set_xlabel(r"$\eta_M$")
        ax.legend(fontsize=7)
    if res["mode"] == "paper":
        axes[0, 1].set_ylim(119.9, 120.01)
    fig.suptitle(f"NSGA-II, {res['budget']} evaluations × {len(res['seeds'])} seeds per tilt, paper positions "
                 f"× tilt rule {res['rule']}, torsion 0, {res['mode']} mode", fontsize=9)
    fig.tight_layout()
    fig.savefig(FIGS / ("tilt_fronts.png" if res["mode"] == "paper" else f"tilt_fronts_{res['mode']}.png"))
    plt.close(fig)
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="convergence,capability,tilt")
    ap.add_argument("--out", default="results/orientation")
    ap.add_argument("--quick", action="store_true", help="coarser rules, maps and budgets (a minute or two)")
    ap.add_argument("--budget", type=int, default=None, help="evaluations per tilt-study run (10000)")
    ap.add_argument("--seeds", type=int, default=None, help="seeds per tilt level (3)")
    ap.add_argument("--mode", default="paper", choices=["paper", "realistic"], help="constraint mode of the tilt study")
    ap.add_argument("--workers", type=int, default=None, help="tilt-study runs on a local Dask cluster of N workers")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS", help="tilt-study runs on this Dask scheduler")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("fontTools").setLevel(logging.WARNING)
    logging.getLogger("matplotlib").setLevel(logging.WARNING)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    FIGS.mkdir(exist_ok=True)
    budget = args.budget or (1000 if args.quick else 10000)
    seeds = args.seeds or (1 if args.quick else 3)
    suffix = "" if args.mode == "paper" else f"_{args.mode}"
    for stage in args.only.split(","):
        t = time.perf_counter()
        if stage == "convergence":
            s = convergence(args.quick)
        elif stage == "capability":
            s = capability(args.quick)
        elif stage == "tilt":
            from hexa_sym.distributed import client_for
            with client_for(workers=args.workers, scheduler=args.scheduler) as client:
                s = tilt_study(args.quick, budget, seeds, args.mode, client)
        elif stage == "tilt-replot":       # analysis and figure again from the stored runs
            stage = "tilt"
            s = tilt_analysis(json.loads((out / f"summary_{stage}{suffix}.json").read_text()))
            t = time.perf_counter() - s["seconds"]      # keep the runs' time
        else:
            raise SystemExit(f"unknown stage {stage!r}: use convergence, capability, tilt")
        s["seconds"] = time.perf_counter() - t
        s["environment"] = _env()
        path = out / f"summary_{stage}{suffix if stage == 'tilt' else ''}.json"
        path.write_text(json.dumps(s, indent=1, ensure_ascii=False))
        print(f"{stage}: {s['seconds']:.0f} s -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
