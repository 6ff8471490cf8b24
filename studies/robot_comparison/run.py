"""Hexa or Gough–Stewart for this task? Both robots optimised on the same task and compared; the Delta on its
mirrored task beside them.

    python studies/robot_comparison/run.py [--budget-hexa 10000] [--budget-gs 30000] [--budget-delta 10000]
                                           [--seeds 3] [--runs DIR] [--out DIR]

For each robot's problem of :mod:`hexa_sym.problems` ("hexa-paper" and "gough-stewart": the same
workspace cube x, y in ±0.05 m, z in [0.25, 0.35] m, constraints checked on the paper grid), NSGA-II
runs ``--seeds`` seeds of ``--budget-hexa`` / ``--budget-gs`` evaluations (the Gough–Stewart's feasible
set is a far smaller share of its box, and its seeds still disagree at 10 000 evaluations; the budgets
are per robot because the question is each robot's best front, not an optimiser race). The Delta's
problem "delta" has the same cube mirrored below the base (z in [−0.35, −0.25] m, grid ``paper@z=-0.3``),
and every grid of it below is moved there alike (``gauss:4@z=-0.3``, the plane z = −0.30 m); its
translational indices are not those of the 6-DOF robots, so it gets its own panel, and
``translational`` in ``summary.json`` compares what can be compared (README.md). Run
directories go to ``--runs`` (default
``results/robot_comparison/runs``; a re-run resumes or reuses them). The union of each robot's fronts is
re-evaluated with the converged rule ``gauss:4`` (4³ Gauss–Legendre nodes; the convergence table is in
``summary.json``), and the script writes into ``--out`` (default: the folder of this script):

* ``fronts.png``: the Hexa and Gough–Stewart fronts in one (η_J, η_M) panel, the Delta's in another (gauss:4);
* ``index_maps.png``: 1/k_J and 1/k_M over the plane z = ±0.30 m for the designs at both ends of each front;
* ``fronts.csv`` (every front point, both grids), ``summary.json`` (end designs, convergence, settings).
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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import moocore  # noqa: E402
import numpy as np  # noqa: E402

import hexa_sym as hs  # noqa: E402
from hexa_sym.optim.benchmark.metrics import hypervolume  # noqa: E402
from hexa_sym.problems import get as get_problem  # noqa: E402
from hexa_sym.serialize import package_versions  # noqa: E402

HERE = Path(__file__).resolve().parent
PROBLEMS = ("hexa-paper", "gough-stewart", "delta")
LABELS = {"hexa-paper": "Hexa (6-RUS)", "gough-stewart": "Gough–Stewart (6-UPS)", "delta": "Delta (3-RUU)"}
COLOURS = {"hexa-paper": "tab:blue", "gough-stewart": "tab:red", "delta": "tab:green"}
ROBOT = {"hexa-paper": "hexa", "gough-stewart": "gough-stewart", "delta": "delta"}
FINE = "gauss:4"
CONVERGENCE = ("paper", "gauss:2", "gauss:3", "gauss:4", "gauss:6")
Z_PLANE = 0.30


def moved(problem: str, rule: str) -> str:
    """The grid ``rule`` on the problem's task cube (the centre of its grid spec: ``@z=-0.3`` for the Delta)."""
    centre = get_problem(problem).grid.name.split("|")[0].partition("@")[2]
    return f"{rule}@{centre}" if centre else rule


def z_plane(problem: str) -> float:
    """The mid plane of the problem's task cube [m]."""
    return float(np.mean(get_problem(problem).grid.poses[:, 2]))


def translational(problem: str, x: np.ndarray) -> dict:
    """Mean and min over the task cube (gauss:4) of 1/cond₂ of the translational columns of J (6×3 for the
    6-DOF robots: their dexterity for a translation-only motion at R = I; J itself, 3×3, for the Delta)."""
    g = hs.make_grid(moved(problem, FINE))
    r = hs.local_indices(x, g.poses, robot=ROBOT[problem])
    s = np.linalg.svd(np.asarray(r.J)[:, :, :3], compute_uv=False)
    k = s[:, -1] / s[:, 0]
    return {"mean_inv_cond_JT": float(k @ g.weights), "min_inv_cond_JT": float(k.min())}


def optimise(problem: str, budget: int, seeds: int, runs: Path) -> tuple[np.ndarray, list[dict]]:
    """Union of the NSGA-II fronts of ``seeds`` seeds: design rows X (k, n_var) and per-run records."""
    X, F, recs = [], [], []
    for seed in range(seeds):
        rd = runs / f"{problem}-nsga2-b{budget}-seed{seed}"
        kw = dict(problem=problem, budget=budget, seed=seed)
        res = hs.optimize("nsga2", resume=rd, **kw) if (rd / "manifest.json").exists() else \
            hs.optimize("nsga2", out=rd, **kw)
        X.append(res.X)
        F.append(res.F)
        recs.append({"seed": seed, "n_evals": res.n_evals, "wall_time_s": round(res.wall_time, 1),
                     "n_front": len(res.F), "best_eta_J": float(res.F[:, 0].max()),
                     "best_eta_M": float(res.F[:, 1].max()),
                     "hypervolume": hypervolume(res.F, get_problem(problem).ref_point)})
    X, F = np.vstack(X), np.vstack(F)
    keep = moocore.is_nondominated(-F, keep_weakly=False)
    return X[keep], recs


def fine_front(problem: str, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(X, F on the paper grid, F on gauss:4) of the designs non-dominated after re-evaluation."""
    p = get_problem(problem)
    Fp = -p.evaluate_designs(X)[0]
    g = hs.global_indices(X, grid=moved(problem, FINE), robot=ROBOT[problem])
    Ff = np.column_stack([g.eta_J, g.eta_M])
    ok = np.isfinite(Ff).all(axis=1)
    X, Fp, Ff = X[ok], Fp[ok], Ff[ok]
    keep = moocore.is_nondominated(-Ff, keep_weakly=False)
    order = np.argsort(Ff[keep, 0])
    return X[keep][order], Fp[keep][order], Ff[keep][order]


def convergence(problem: str, X: np.ndarray) -> dict:
    """η_J, η_M of the rows of X on each rule of :data:`CONVERGENCE`."""
    out = {}
    for rule in CONVERGENCE:
        g = hs.global_indices(X, grid=moved(problem, rule), robot=ROBOT[problem])
        out[rule] = {"eta_J": g.eta_J.tolist(), "eta_M": g.eta_M.tolist()}
    return out


def index_maps(designs: list[tuple[str, str, np.ndarray]], path: Path, n: int = 41) -> None:
    """1/k_J (top row) and 1/k_M (bottom row) over the mid plane of each task cube (z = ±Z_PLANE) for each
    (problem, label, design row)."""
    xs = np.linspace(-0.05, 0.05, n)
    xx, yy = np.meshgrid(xs, xs)
    fig, axes = plt.subplots(2, len(designs), figsize=(3.3 * len(designs), 6.2), constrained_layout=True)
    for j, (problem, label, x) in enumerate(designs):
        poses = np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, z_plane(problem)), np.zeros((xx.size, 3))])
        r = hs.local_indices(x, poses, robot=ROBOT[problem])
        for i, (key, name) in enumerate((("inv_kJ", "1/k_J"), ("inv_kM", "1/k_M"))):
            ax = axes[i, j]
            v = np.asarray(r[key]).reshape(n, n)
            im = ax.contourf(xx * 1e3, yy * 1e3, v, levels=14, cmap="viridis")
            fig.colorbar(im, ax=ax, shrink=0.85)
            ax.set_aspect("equal")
            ax.set_title(f"{LABELS[problem].split(' (')[0]}, {label}\n{name}, min {np.nanmin(v):.3f}", fontsize=9)
            ax.set_xlabel("x [mm]", fontsize=8)
            if j == 0:
                ax.set_ylabel("y [mm]", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.suptitle(f"Local indices over the mid plane of the task cube, z = {Z_PLANE} m (the Delta: "
                 f"z = -{Z_PLANE} m), R = I", fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def fronts_figure(fronts: dict, path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.6), constrained_layout=True)
    for problem, (X, Fp, Ff) in fronts.items():
        ax = axes[1] if problem == "delta" else axes[0]
        ax.plot(Ff[:, 0], Ff[:, 1], "o-", ms=3, lw=1, color=COLOURS[problem],
                label=f"{LABELS[problem]}: {len(Ff)} designs")
        for k in (0, -1):
            ax.annotate("max η_M" if k == 0 else "max η_J", Ff[k], textcoords="offset points",
                        xytext=(4, 4), fontsize=7, color=COLOURS[problem])
    for ax, title in zip(axes, ("6-DOF robots on the same task (NSGA-II, union of seeds)",
                                "Delta on the mirrored task: 3-DOF indices, another scale")):
        ax.set_xlabel("η_J (mean 1/k_J over the cube, gauss:4)")
        ax.set_ylabel("η_M (mean 1/k_M over the cube, gauss:4)")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-hexa", type=int, default=10000)
    ap.add_argument("--budget-gs", type=int, default=30000)
    ap.add_argument("--budget-delta", type=int, default=10000)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--runs", default="results/robot_comparison/runs")
    ap.add_argument("--out", default=str(HERE))
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    out, runs = Path(args.out), Path(args.runs)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    budgets = {"hexa-paper": args.budget_hexa, "gough-stewart": args.budget_gs, "delta": args.budget_delta}
    fronts, summary = {}, {"settings": {"algo": "nsga2", "budgets": budgets, "seeds": args.seeds,
                                        "constraint_grid": "paper", "front_grid": FINE, "z_plane": Z_PLANE},
                           "machine": {"platform": platform.platform(), "cpu_count": os.cpu_count(),
                                       "versions": package_versions()}, "robots": {}}
    rows, maps = [], []
    for problem in PROBLEMS:
        X, recs = optimise(problem, budgets[problem], args.seeds, runs)
        Xf, Fp, Ff = fine_front(problem, X)
        fronts[problem] = (Xf, Fp, Ff)
        names = get_problem(problem).var_names
        ends = {"max_eta_J": int(np.argmax(Ff[:, 0])), "max_eta_M": int(np.argmax(Ff[:, 1]))}
        summary["robots"][problem] = {
            "runs": recs, "n_front": len(Ff),
            "ends": {k: {"design": dict(zip(names, Xf[i].round(6).tolist())),
                         "eta_J": float(Ff[i, 0]), "eta_M": float(Ff[i, 1]),
                         "eta_J_paper_grid": float(Fp[i, 0]), "eta_M_paper_grid": float(Fp[i, 1])}
                     for k, i in ends.items()},
            "convergence": convergence(problem, Xf[[ends["max_eta_J"], ends["max_eta_M"]]]),
            "translational": {k: translational(problem, Xf[i]) for k, i in ends.items()},
        }
        for i in range(len(Ff)):
            rows.append([problem, *Ff[i], *Fp[i], " ".join(f"{n}={v:.6g}" for n, v in zip(names, Xf[i]))])
        maps += [(problem, "max η_J", Xf[ends["max_eta_J"]]), (problem, "max η_M", Xf[ends["max_eta_M"]])]
    fronts_figure(fronts, out / "fronts.png")
    index_maps(maps, out / "index_maps.png")
    with open(out / "fronts.csv", "w") as fh:
        fh.write("problem,eta_J,eta_M,eta_J_paper_grid,eta_M_paper_grid,design\n")
        for r in rows:
            fh.write(f"{r[0]},{r[1]:.6f},{r[2]:.6f},{r[3]:.6f},{r[4]:.6f},{r[5]}\n")
    summary["wall_time_s"] = round(time.perf_counter() - t0, 1)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps({p: {k: {kk: round(vv, 4) if isinstance(vv, float) else vv for kk, vv in e.items()}
                          for k, e in s["ends"].items()} for p, s in summary["robots"].items()}, indent=1))
    print(f"wrote fronts.png, index_maps.png, fronts.csv, summary.json to {out} in {summary['wall_time_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
