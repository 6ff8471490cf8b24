"""The paper study: Figs. 6–13 and Table 2 of Mirshekari et al. (2016) reproduced, plus two figures it lacks.

:func:`run_paper_study` writes, into one folder,

``fig06_pareto_front``        the MOBA front with the ε-IPOPT reference front and the Table 2 points
``fig07_r_B`` … ``fig11_l2``  each design parameter against η_J and η_M along the front
``fig12_inv_kJ_planes``       1/k_J over the planes z = 0.25, 0.30, 0.35 m for Table 2 point 60
``fig13_inv_kM_planes``       1/k_M over the same planes
``fig14_grid_refinement``     η on refined grids against the converged integral (the paper used 3³ nodes)
``fig15_realistic_front``     the front with a minimum joint spacing (realistic mode) beside the paper's
``table2.csv``, ``table2.md`` our front's first, middle and last points in the paper's format, and the
                              paper's nine designs re-evaluated beside the printed values
``summary.json``              key numbers, timings, and every checked claim (stated, measured, holds)

each figure as PNG (200 dpi) and PDF, column width (3.5 in), one style (:data:`STYLE`). Everything goes
through the public API: :func:`hexa_sym.optim.optimize` ("moba" and "eps-ipopt"),
:func:`hexa_sym.global_indices`, :func:`hexa_sym.local_indices`.

Two configurations, :data:`FULL` (the paper's MOBA: Table 1 sizes until 120 non-dominated designs, capped) and
:data:`QUICK` (a couple of minutes on two cores); any field of :class:`StudyConfig` can be overridden by keyword.
The library logs (logger ``hexa_sym.study``) and never prints.
"""
from __future__ import annotations

import csv
import dataclasses
import json
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import global_indices, local_indices
from .constraints import ConstraintLimits, joint_spacing
from .design import BOUNDS_LOWER, BOUNDS_UPPER, Design
from .distributed import run_tasks
from .errors import InvalidOptionError
from .paper import TABLE2, table2_designs, table2_point
from .serialize import jsonable, package_versions

log = logging.getLogger(__name__)

__all__ = ["StudyConfig", "FULL", "QUICK", "STYLE", "run_paper_study", "FIGURES"]

#: Figure file stems, in the order they are written.
FIGURES = ("fig06_pareto_front", "fig07_r_B", "fig08_r_P", "fig09_theta_P", "fig10_l1", "fig11_l2",
           "fig12_inv_kJ_planes", "fig13_inv_kM_planes", "fig14_grid_refinement", "fig15_realistic_front")

#: Column width of a two-column paper [in]; every figure is this wide.
COLUMN_WIDTH = 3.5

#: The one style of every figure (matplotlib rcParams, applied with ``rc_context``).
STYLE: dict[str, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 6.5,
    "legend.frameon": False,
    "legend.handlelength": 1.6,
    "axes.linewidth": 0.6,
    "axes.grid": True,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.35,
    "lines.linewidth": 1.0,
    "lines.markersize": 3.0,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.major.size": 2.5,
    "ytick.major.size": 2.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "mathtext.fontset": "dejavusans",
    "savefig.dpi": 200,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
    "figure.dpi": 100,
    "pdf.fonttype": 42,
}

#: Colours / markers used consistently: MOBA, ε-IPOPT, the paper's printed points, the paper's designs
#: re-evaluated, the realistic-mode front.
_C = {"moba": "#1f77b4", "eps": "black", "paper": "#d62728", "reeval": "#d62728", "real": "#2ca02c",
      "real_eps": "#145214"}

#: Design parameters of Figs. 7–11: (column of X, file stem, axis label).
_PARAMS = (
    (0, "fig07_r_B", r"$r_B$ [m]"),
    (1, "fig08_r_P", r"$r_P$ [m]"),
    (2, "fig09_theta_P", r"$\theta_P$ [°]"),
    (3, "fig10_l1", r"$l_1$ [m]"),
    (4, "fig11_l2", r"$l_2$ [m]"),
)

_PLANES = (0.25, 0.30, 0.35)
_HALF = 0.05


@dataclass(frozen=True)
class StudyConfig:
    """Sizes of one study run.

    Attributes
    ----------
    budget : evaluation cap of the paper-mode MOBA run (it stops earlier at ``n_nondominated``)
    n_nondominated : MOBA stops once its archive holds this many non-dominated designs (the paper: 120)
    eps_levels, eps_sweep : ε-IPOPT reference front (levels per sweep; "eta_M" or "both")
    realistic_budget, realistic_eps_levels : the same for the realistic-mode front (Fig. 15)
    map_n : nodes per axis of each plane of Figs. 12–13 (odd, so the centre is a node)
    refine_nodes, refine_cells : grid sizes n of Fig. 14 (n³ nodes; n³ cell centres)
    reference_grid : the converged integral of Fig. 14
    moba : extra MOBA options for :func:`hexa_sym.optim.optimize` (none: the paper's Table 1)
    """

    budget: int = 200_000
    n_nondominated: int = 120
    eps_levels: int = 25
    eps_sweep: str = "both"
    realistic_budget: int = 120_000
    realistic_eps_levels: int = 20
    map_n: int = 41
    refine_nodes: tuple[int, ...] = (2, 3, 4, 5, 7, 9, 11, 15, 21, 31, 41)
    refine_cells: tuple[int, ...] = (1, 2, 3, 4, 6, 8, 11, 16, 24, 32)
    reference_grid: str = "gauss:20"
    moba: dict = field(default_factory=dict)

    def __post_init__(self):
        for f in ("budget", "n_nondominated", "eps_levels", "realistic_budget", "realistic_eps_levels",
                  "map_n"):
            v = getattr(self, f)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 1:
                raise InvalidOptionError(f"study option {f} must be a positive integer, got {v!r}")
        if self.eps_levels < 2 or self.realistic_eps_levels < 2:
            raise InvalidOptionError("eps_levels and realistic_eps_levels must be at least 2")
        if self.map_n < 3 or self.map_n % 2 == 0:
            raise InvalidOptionError(f"map_n must be odd and at least 3 (the centre must be a node), got "
                                     f"{self.map_n}")
        if self.eps_sweep not in ("eta_M", "both"):
            raise InvalidOptionError(f"eps_sweep must be 'eta_M' or 'both', got {self.eps_sweep!r}")
        if 3 not in self.refine_nodes:
            raise InvalidOptionError("refine_nodes must include 3 (the paper's grid)")


#: Paper-size run: Table 1 MOBA until 120 non-dominated designs (capped), fine maps, 25-level ε sweeps.
FULL = StudyConfig()
#: Well under two minutes on two cores: the same paper-mode MOBA rule (it stops at 120 designs, ~52,000
#: evaluations), fewer ε levels, a smaller realistic-mode budget, coarser maps and refinement.
QUICK = StudyConfig(budget=60_000, eps_levels=8, eps_sweep="eta_M", realistic_budget=30_000,
                    realistic_eps_levels=6, map_n=31, refine_nodes=(2, 3, 5, 7, 11, 15, 21, 31),
                    refine_cells=(1, 2, 4, 8, 16, 32), reference_grid="gauss:16")


# ============================================================================================ helpers
def _claim(cid: str, source: str, stated: str, measured: str, holds: bool, criterion: str,
           value=None) -> dict:
    return {"id": cid, "source": source, "stated": stated, "measured": measured, "criterion": criterion,
            "holds": bool(holds), "value": value}


def _front_positions(k: int) -> list[tuple[int, int]]:
    """(our 1-based point, the paper's point at the same position) for the first, middle and last three."""
    if k <= 0:
        return []
    mid = (k + 1) // 2
    ours = [1, 2, 3, mid - 1, mid, mid + 1, k - 2, k - 1, k]
    paper = [1, 2, 3, 59, 60, 61, 118, 119, 120]
    out, seen = [], set()
    for o, p in zip(ours, paper):
        if 1 <= o <= k and o not in seen:
            seen.add(o)
            out.append((o, p))
    return out


def _hypervolume(F: np.ndarray) -> float:
    """Hypervolume of a maximised (η_J, η_M) front above the package's reference point (η_J 0.40, η_M 0.060)."""
    from moocore import hypervolume

    from .optim import REF_POINT
    ref = -np.asarray(REF_POINT, float)
    F = np.asarray(F, float).reshape(-1, 2)
    F = F[np.all(F > ref, axis=1)]
    if len(F) == 0:
        return 0.0
    return float(hypervolume(F, ref=ref, maximise=True))


def _dominated_by(front: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """For each point (η_J, η_M), whether some member of ``front`` dominates it (maximisation)."""
    front = np.asarray(front, float).reshape(-1, 2)
    out = []
    for p in np.asarray(pts, float).reshape(-1, 2):
        ge = np.all(front >= p, axis=1) & np.any(front > p, axis=1)
        out.append(bool(ge.any()))
    return np.array(out, dtype=bool)


def _gap_to_front(front: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """η_J the front reaches at each point's η_M (piecewise-linear interpolation) minus the point's η_J."""
    f = np.asarray(front, float).reshape(-1, 2)
    f = f[np.argsort(f[:, 1])]
    out = []
    for ej, em in np.asarray(pts, float).reshape(-1, 2):
        if em < f[0, 1] or em > f[-1, 1]:
            out.append(np.nan)
        else:
            out.append(float(np.interp(em, f[:, 1], f[:, 0]) - ej))
    return np.array(out)


def _spearman(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 3:
        return float("nan")
    ra, rb = np.argsort(np.argsort(a)), np.argsort(np.argsort(b))
    return float(np.corrcoef(ra, rb)[0, 1])


# ============================================================================================ computations
def _moba(cfg: "StudyConfig", *, budget: int, seed: int, mode: str, n_threads: int, progress, backend):
    from .optim import optimize
    return optimize("moba", budget=budget, seed=seed, grid="paper", mode=mode, progress=progress,
                    n_threads=n_threads, backend=backend, n_nondominated=cfg.n_nondominated,
                    **cfg.moba).sorted()


def _eps_front(n_levels: int, mode: str, sweep: str, *, progress, backend):
    from .optim import optimize
    return optimize("eps-ipopt", grid="paper", mode=mode, progress=progress, backend=backend,
                    n_levels=n_levels, sweep=sweep).sorted()


def study_run(kind: str, cfg: "StudyConfig", kw: dict):
    """One optimiser run of the study, ``kind`` "moba" or "eps" (the unit of work of a Dask task)."""
    return _moba(cfg, **kw) if kind == "moba" else _eps_front(**kw)


def _table2_reevaluated(n_threads: int, backend: str) -> dict:
    g = global_indices(table2_designs(), grid="paper", n_threads=n_threads, backend=backend)
    pts = TABLE2[:, 0].astype(int)
    return {"point": pts, "X": TABLE2[:, 3:], "eta_J_printed": TABLE2[:, 1], "eta_M_printed": TABLE2[:, 2],
            "eta_J": np.asarray(g.eta_J), "eta_M": np.asarray(g.eta_M),
            "dev_J_pct": (np.asarray(g.eta_J) / TABLE2[:, 1] - 1) * 100,
            "dev_M_pct": (np.asarray(g.eta_M) / TABLE2[:, 2] - 1) * 100,
            "min_inv_kJ": np.asarray(g.min_inv_kJ), "min_inv_kM": np.asarray(g.min_inv_kM)}


def _plane_maps(design: Design, n: int, backend: str) -> dict:
    t = np.linspace(-_HALF, _HALF, n)
    X, Y = np.meshgrid(t, t, indexing="ij")
    q = np.zeros((len(_PLANES), n * n, 6))
    for k, z in enumerate(_PLANES):
        q[k, :, 0], q[k, :, 1], q[k, :, 2] = X.ravel(), Y.ravel(), z
    r = local_indices(design, q.reshape(-1, 6), backend=backend)
    return {"t": t, "inv_kJ": np.asarray(r.inv_kJ).reshape(len(_PLANES), n, n),
            "inv_kM": np.asarray(r.inv_kM).reshape(len(_PLANES), n, n),
            "reachable": np.asarray(r.reachable).reshape(len(_PLANES), n, n)}


def _map_stats(maps: dict) -> dict:
    t = maps["t"]
    n = len(t)
    c = n // 2
    step = t[1] - t[0]
    out = {}
    for key in ("inv_kJ", "inv_kM"):
        V = maps[key]
        planes = []
        for k, z in enumerate(_PLANES):
            v = V[k]
            imax = np.unravel_index(np.nanargmax(v), v.shape)
            imin = np.unravel_index(np.nanargmin(v), v.shape)
            planes.append({
                "z": z, "mean": float(np.nanmean(v)), "max": float(np.nanmax(v)), "min": float(np.nanmin(v)),
                "centre": float(v[c, c]),
                "argmax_xy": [float(t[imax[0]]), float(t[imax[1]])],
                "argmin_xy": [float(t[imin[0]]), float(t[imin[1]])],
                "max_at_centre": bool(math.hypot(t[imax[0]], t[imax[1]]) <= 0.5 * step),
                "min_at_corner": bool(imin[0] in (0, n - 1) and imin[1] in (0, n - 1)),
            })
        kmax = int(np.nanargmax([p["max"] for p in planes]))
        kmin = int(np.nanargmin([p["min"] for p in planes]))
        out[key] = {"planes": planes, "global_max_plane_z": _PLANES[kmax], "global_min_plane_z": _PLANES[kmin],
                    "global_max": planes[kmax]["max"], "global_min": planes[kmin]["min"],
                    "n_unreachable": int((~maps["reachable"]).sum())}
    out["n_per_axis"] = n
    return out


def _grid_refinement(cfg: StudyConfig, n_threads: int, backend: str) -> dict:
    pts = (1, 60, 120)
    designs = [table2_point(p) for p in pts]
    ref = global_indices(designs, grid=cfg.reference_grid, n_threads=n_threads, backend=backend)
    res = {"points": list(pts), "reference_grid": cfg.reference_grid,
           "reference": {"eta_J": np.asarray(ref.eta_J), "eta_M": np.asarray(ref.eta_M)}}
    for kind, sizes in (("nodes", cfg.refine_nodes), ("cells", cfg.refine_cells)):
        eJ, eM, npos = [], [], []
        for n in sizes:
            g = global_indices(designs, grid=f"{kind}:{n}", n_threads=n_threads, backend=backend)
            eJ.append(g.eta_J)
            eM.append(g.eta_M)
            npos.append(n ** 3)
        res[kind] = {"n": list(sizes), "n_poses": npos, "eta_J": np.array(eJ), "eta_M": np.array(eM)}
    return res


# ============================================================================================ figures
def _mpl():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out: Path, stem: str, written: list[Path]) -> None:
    for ext in ("png", "pdf"):
        p = out / f"{stem}.{ext}"
        fig.savefig(p)
        written.append(p)
    _mpl().close(fig)


def _plot_front_layers(ax, moba, eps, t2, *, label_points=True):
    if eps is not None and len(eps.F):
        Fe = eps.F[np.argsort(eps.F[:, 0])]
        ax.plot(Fe[:, 0], Fe[:, 1], "-D", color=_C["eps"], lw=0.7, ms=1.6, zorder=2,
                label=f"ε-IPOPT reference ({len(Fe)} pts)")
    ax.plot(moba.F[:, 0], moba.F[:, 1], "o", color=_C["moba"], ms=2.2, mew=0, alpha=0.85, zorder=3,
            label=f"MOBA, this work ({len(moba.F)} pts)")
    ax.plot(t2["eta_J_printed"], t2["eta_M_printed"], "s", mfc="none", mec=_C["paper"], ms=3.6, mew=0.7,
            zorder=4, label="Table 2, printed")
    ax.plot(t2["eta_J"], t2["eta_M"], "x", color=_C["reeval"], ms=3.6, mew=0.7, zorder=5,
            label="Table 2, re-evaluated")
    if label_points:
        for p, ej, em in zip(t2["point"], t2["eta_J_printed"], t2["eta_M_printed"]):
            off = {1: (1, -10), 60: (5, 2), 120: (5, 2)}.get(int(p))
            if off is not None:
                ax.annotate(str(p), (ej, em), xytext=off, textcoords="offset points", fontsize=6.5,
                            color=_C["paper"])


def _fig_front(out, moba, eps, t2, written):
    plt = _mpl()
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 2.6))
    _plot_front_layers(ax, moba, eps, t2)
    ax.set_xlabel(r"kinematic index $\eta_J$ [–]")
    ax.set_ylabel(r"dynamic index $\eta_M$ [–]")
    ax.legend(loc="lower left")
    ax.set_title("Pareto front, paper mode, 3³-node grid")
    _save(fig, out, "fig06_pareto_front", written)


def _fig_params(out, moba, eps, t2, written):
    plt = _mpl()
    for j, stem, label in _PARAMS:
        fig, axs = plt.subplots(1, 2, figsize=(COLUMN_WIDTH, 1.9), sharey=True)
        for ax, k, xl in ((axs[0], 0, r"$\eta_J$ [–]"), (axs[1], 1, r"$\eta_M$ [–]")):
            if eps is not None and len(eps.F):
                o = np.argsort(eps.F[:, k])
                ax.plot(eps.F[o, k], eps.X[o, j], "-D", color=_C["eps"], lw=0.7, ms=1.6, label="ε-IPOPT")
            ax.plot(moba.F[:, k], moba.X[:, j], "o", color=_C["moba"], ms=2.2, mew=0, alpha=0.85,
                    label="MOBA")
            ax.plot(t2["eta_J_printed"] if k == 0 else t2["eta_M_printed"], t2["X"][:, j], "s", mfc="none",
                    mec=_C["paper"], ms=3.6, mew=0.7, label="Table 2")
            ax.axhline(BOUNDS_UPPER[j], color="0.4", lw=0.6, ls="--")
            ax.set_xlabel(xl)
            ax.tick_params(axis="x", labelrotation=0)
            ax.locator_params(axis="x", nbins=4)
        lo = min(np.nanmin(moba.X[:, j]), np.nanmin(t2["X"][:, j]))
        hi = max(np.nanmax(moba.X[:, j]), np.nanmax(t2["X"][:, j]), BOUNDS_UPPER[j])
        pad = 0.08 * max(hi - lo, 1e-3 * (BOUNDS_UPPER[j] - BOUNDS_LOWER[j]))
        axs[0].set_ylim(lo - pad, hi + pad)
        axs[0].set_ylabel(label)
        axs[0].legend(loc="best")
        fig.tight_layout(w_pad=0.4)
        _save(fig, out, stem, written)


def _fig_maps(out, maps, key, stem, label, design_label, written):
    plt = _mpl()
    from matplotlib.ticker import MaxNLocator
    t = maps["t"] * 1000.0
    V = maps[key]
    vmin, vmax = float(np.nanmin(V)), float(np.nanmax(V))
    fig, axs = plt.subplots(1, 3, figsize=(COLUMN_WIDTH, 1.75), sharey=True)
    levels = np.linspace(vmin, vmax, 15)
    cs = None
    for k, (ax, z) in enumerate(zip(axs, _PLANES)):
        v = V[k]
        cs = ax.contourf(t, t, v.T, levels=levels, cmap="viridis")
        ax.contour(t, t, v.T, levels=levels[::2], colors="white", linewidths=0.25, alpha=0.6)
        imax = np.unravel_index(np.nanargmax(v), v.shape)
        imin = np.unravel_index(np.nanargmin(v), v.shape)
        ax.plot(t[imax[0]], t[imax[1]], "^", color="white", mec="black", mew=0.4, ms=3.5, clip_on=False,
                zorder=5)
        ax.plot(t[imin[0]], t[imin[1]], "v", color="black", mec="white", mew=0.4, ms=3.5, clip_on=False,
                zorder=5)
        ax.set_aspect("equal")
        ax.grid(False)
        ax.set_title(f"z = {z:.2f} m\nmean {np.nanmean(v):.4f}", fontsize=6.5)
        ax.set_xticks([-40, 0, 40])
        ax.set_yticks([-40, 0, 40])
        ax.set_xlabel("x [mm]")
    axs[0].set_ylabel("y [mm]")
    cb = fig.colorbar(cs, ax=axs, orientation="horizontal", fraction=0.07, pad=0.32, aspect=40)
    cb.set_label(f"{label}   ({design_label}; ▲ max, ▼ min)", fontsize=6.5)
    cb.ax.tick_params(labelsize=6)
    cb.locator = MaxNLocator(6)
    cb.update_ticks()
    _save(fig, out, stem, written)


def _fig_refinement(out, ref, written):
    plt = _mpl()
    from matplotlib.lines import Line2D
    fig, axs = plt.subplots(1, 2, figsize=(COLUMN_WIDTH, 2.15), sharex=True)
    colours = ("#9467bd", _C["moba"], "#ff7f0e")
    for ax, key, lab in ((axs[0], "eta_J", r"$\eta_J$"), (axs[1], "eta_M", r"$\eta_M$")):
        R = ref["reference"][key]
        for i, (p, col) in enumerate(zip(ref["points"], colours)):
            dn = (ref["nodes"][key][:, i] / R[i] - 1) * 100
            dc = (ref["cells"][key][:, i] / R[i] - 1) * 100
            ax.plot(ref["nodes"]["n"], dn, "o-", color=col, ms=2.4, lw=0.8)
            ax.plot(ref["cells"]["n"], dc, "s--", color=col, ms=2.2, lw=0.7, mfc="none")
            if i == 1:
                j3 = ref["nodes"]["n"].index(3)
                ax.annotate("paper", (3, dn[j3]), xytext=(10, -12), textcoords="offset points", fontsize=6,
                            arrowprops=dict(arrowstyle="-", lw=0.5, color="0.3"))
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_xscale("log")
        ax.set_xticks([1, 3, 10, 30])
        ax.set_xticklabels(["1", "3", "10", "30"])
        ax.set_xlabel("points per axis n")
        ax.set_ylabel(f"{lab} − converged [%]")
    handles = [Line2D([], [], color=c, lw=0.8, label=f"Table 2 pt {p}") for p, c in zip(ref["points"], colours)]
    handles += [Line2D([], [], color="0.3", marker="o", ms=2.4, lw=0.8, label="n³ nodes"),
                Line2D([], [], color="0.3", marker="s", mfc="none", ms=2.2, lw=0.7, ls="--",
                       label="n³ cell centres")]
    fig.tight_layout(w_pad=0.6, rect=(0, 0.16, 1, 1))
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=6, columnspacing=1.0,
               bbox_to_anchor=(0.5, 0.0), title=f"converged integral: {ref['reference_grid']} Gauss rule",
               title_fontsize=6)
    _save(fig, out, "fig14_grid_refinement", written)


def _fig_realistic(out, moba, eps, real, real_eps, written):
    plt = _mpl()
    from matplotlib.ticker import MaxNLocator
    fig, axs = plt.subplots(1, 2, figsize=(COLUMN_WIDTH, 2.0))
    ax = axs[0]
    for r, e, col, ecol, lab in ((moba, eps, _C["moba"], _C["eps"], "paper mode"),
                                  (real, real_eps, _C["real"], _C["real_eps"], "realistic")):
        if e is not None and len(e.F):
            o = np.argsort(e.F[:, 0])
            ax.plot(e.F[o, 0], e.F[o, 1], "-D", color=ecol, lw=0.7, ms=1.6, label=f"{lab}, ε-IPOPT")
        if r is not None and len(r.F):
            ax.plot(r.F[:, 0], r.F[:, 1], "o", color=col, ms=2.0, mew=0, alpha=0.85, label=f"{lab}, MOBA")
    ax.set_xlabel(r"$\eta_J$ [–]")
    ax.set_ylabel(r"$\eta_M$ [–]")
    ax.xaxis.set_major_locator(MaxNLocator(3))
    handles, labels = ax.get_legend_handles_labels()
    ax = axs[1]
    for r, e, col, ecol in ((moba, eps, _C["moba"], _C["eps"]), (real, real_eps, _C["real"], _C["real_eps"])):
        if e is not None and len(e.F):
            o = np.argsort(e.F[:, 0])
            ax.plot(e.F[o, 0], e.X[o, 2], "-D", color=ecol, lw=0.7, ms=1.6)
        if r is not None and len(r.F):
            ax.plot(r.F[:, 0], r.X[:, 2], "o", color=col, ms=2.0, mew=0, alpha=0.85)
    # the realistic mode's platform-joint spacing limit s: 2 r_P sin((120° − θ_P)/2) ≥ s, at r_P's upper bound
    s_min = ConstraintLimits().min_joint_spacing
    th_max = 120.0 - 2 * math.degrees(math.asin(s_min / (2 * BOUNDS_UPPER[1])))
    ax.axhline(th_max, color="0.4", lw=0.6, ls=":")
    ax.text(0.03, (th_max - 107.0) / 14.5 + 0.05, f"joint spacing {s_min * 1e3:.0f} mm\nat $r_P$ = "
            f"{BOUNDS_UPPER[1]:g} m", transform=ax.transAxes, fontsize=5.5, va="bottom", color="0.25")
    ax.set_ylim(107.0, 121.5)
    ax.set_xlabel(r"$\eta_J$ [–]")
    ax.set_ylabel(r"$\theta_P$ [°]")
    ax.xaxis.set_major_locator(MaxNLocator(3))
    fig.tight_layout(w_pad=1.5, rect=(0, 0.12, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=6, bbox_to_anchor=(0.5, 0.0))
    _save(fig, out, "fig15_realistic_front", written)


# ============================================================================================ tables
def _table2_rows(moba, t2) -> tuple[list[dict], list[dict]]:
    pos = _front_positions(len(moba.F))
    ours = []
    for o, p in pos:
        i = o - 1
        row = TABLE2[TABLE2[:, 0] == p][0]
        ours.append({"table": "our_front", "point": o, "paper_point": p,
                     "eta_J": moba.F[i, 0], "eta_M": moba.F[i, 1],
                     **{n: moba.X[i, j] for j, n in enumerate(("r_B", "r_P", "theta_P_deg", "l1", "l2"))},
                     "eta_J_printed": row[1], "eta_M_printed": row[2],
                     "dev_eta_J_pct": (moba.F[i, 0] / row[1] - 1) * 100,
                     "dev_eta_M_pct": (moba.F[i, 1] / row[2] - 1) * 100})
    paper = []
    for k, p in enumerate(t2["point"]):
        paper.append({"table": "paper_reevaluated", "point": int(p), "paper_point": int(p),
                      "eta_J": t2["eta_J"][k], "eta_M": t2["eta_M"][k],
                      **{n: t2["X"][k, j] for j, n in enumerate(("r_B", "r_P", "theta_P_deg", "l1", "l2"))},
                      "eta_J_printed": t2["eta_J_printed"][k], "eta_M_printed": t2["eta_M_printed"][k],
                      "dev_eta_J_pct": t2["dev_J_pct"][k], "dev_eta_M_pct": t2["dev_M_pct"][k]})
    return ours, paper


_CSV_COLS = ("table", "point", "paper_point", "eta_J", "eta_M", "r_B", "r_P", "theta_P_deg", "l1", "l2",
             "eta_J_printed", "eta_M_printed", "dev_eta_J_pct", "dev_eta_M_pct")


def _write_tables(out: Path, ours: list[dict], paper: list[dict], n_front: int, written: list[Path]):
    p = out / "table2.csv"
    with p.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=_CSV_COLS)
        w.writeheader()
        for r in ours + paper:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], (float, np.floating)) else r[k]) for k in _CSV_COLS})
    written.append(p)
    lines = [
        "# Table 2 — selected points of the Pareto front",
        "",
        f"## (a) This work: first, middle and last points of our MOBA front ({n_front} points, numbered by "
        "decreasing η_M as in the paper)",
        "",
        "| pt | η_J | η_M | r_B (m) | r_P (m) | θ_P (°) | l1 (m) | l2 (m) | paper pt | paper η_J | paper η_M |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in ours:
        lines.append(f"| {r['point']} | {r['eta_J']:.4f} | {r['eta_M']:.4f} | {r['r_B']:.4f} | {r['r_P']:.4f} | "
                     f"{r['theta_P_deg']:.4f} | {r['l1']:.4f} | {r['l2']:.4f} | {r['paper_point']} | "
                     f"{r['eta_J_printed']:.4f} | {r['eta_M_printed']:.4f} |")
    lines += [
        "",
        "## (b) The paper's nine designs re-evaluated by hexa_sym (3×3×3-node grid, paper mode)",
        "",
        "| pt | r_B (m) | r_P (m) | θ_P (°) | l1 (m) | l2 (m) | η_J printed | η_J ours | Δ (%) | η_M printed | "
        "η_M ours | Δ (%) |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in paper:
        lines.append(f"| {r['point']} | {r['r_B']:.4f} | {r['r_P']:.4f} | {r['theta_P_deg']:.4f} | {r['l1']:.4f} | "
                     f"{r['l2']:.4f} | {r['eta_J_printed']:.4f} | {r['eta_J']:.5f} | {r['dev_eta_J_pct']:+.3f} | "
                     f"{r['eta_M_printed']:.4f} | {r['eta_M']:.5f} | {r['dev_eta_M_pct']:+.3f} |")
    lines.append("")
    p = out / "table2.md"
    p.write_text("\n".join(lines), encoding="utf-8")
    written.append(p)


# ============================================================================================ claims
def _claims(cfg, moba, eps, t2, stats, stats_ours, ref) -> list[dict]:
    C = []
    k = len(moba.F)
    C.append(_claim("fig6-size", "paper §8", "MOBA ends with a Pareto front of 120 non-dominated designs",
                    f"{k} non-dominated designs after {moba.n_evals} evaluations (cap {cfg.budget})",
                    k >= 120, "≥ 120 designs within the evaluation cap", k))
    dom = _dominated_by(eps.F, np.column_stack([t2["eta_J"], t2["eta_M"]])) if eps is not None and len(eps.F) \
        else np.zeros(len(t2["point"]), bool)
    gap = _gap_to_front(eps.F, np.column_stack([t2["eta_J"], t2["eta_M"]])) if eps is not None and len(eps.F) \
        else np.full(len(t2["point"]), np.nan)
    C.append(_claim("fig6-optimal", "paper §8 (implied)", "the Table 2 designs are Pareto-optimal",
                    f"{int(dom.sum())} of 9 re-evaluated Table 2 designs are dominated by the ε-IPOPT front; "
                    f"η_J shortfall at equal η_M up to {np.nanmax(gap) if np.isfinite(gap).any() else float('nan'):.4f}",
                    not dom.any(), "no Table 2 design (re-evaluated) dominated by the reference front",
                    int(dom.sum())))
    dJ, dM = t2["dev_J_pct"], t2["dev_M_pct"]
    C.append(_claim("table2-eta_J", "docs/paper-study.md#table-2",
                    "η_J within 0.02 % of Table 2 for rows 2–9, row 1 about 0.15 % low",
                    f"rows 2–9 max |Δ| {np.max(np.abs(dJ[1:])):.3f} %, row 1 {dJ[0]:+.3f} %",
                    bool(np.max(np.abs(dJ[1:])) <= 0.02 and abs(dJ[0]) <= 0.2),
                    "|Δ| ≤ 0.02 % rows 2–9, ≤ 0.2 % row 1", dJ))
    C.append(_claim("table2-eta_M", "docs/paper-study.md#table-2",
                    "η_M within 0.8 % of Table 2, trend +0.5 % (pt 1) to −0.8 % (pt 120)",
                    f"max |Δ| {np.max(np.abs(dM)):.3f} %, pt 1 {dM[0]:+.3f} %, pt 120 {dM[-1]:+.3f} %",
                    bool(np.max(np.abs(dM)) <= 0.8 and dM[0] > 0 > dM[-1]),
                    "|Δ| ≤ 0.8 % and Δ(pt 1) > 0 > Δ(pt 120)", dM))
    # Figs. 7–11, on our MOBA front and on the ε-IPOPT reference front
    fronts = [("", moba, "MOBA front")]
    if eps is not None and len(eps.F) >= 3:
        fronts.append(("-eps", eps, "ε-IPOPT front"))
    for sid, fr, who in fronts:
        FM, X = fr.F[:, 1], fr.X
        for j, name, text_rng in ((0, "r_B", "0.1698 … 0.2152"), (4, "l2", "0.3727 … 0.4492")):
            rho = _spearman(X[:, j], FM)
            C.append(_claim(f"fig{7 if j == 0 else 11}-{name}{sid}", "paper §8",
                            f"{name} trades the indices: rises ({text_rng} m) as η_M rises and η_J falls",
                            f"{who}: {name} {X[:, j].min():.4f} … {X[:, j].max():.4f} m, Spearman "
                            f"ρ({name}, η_M) = {rho:+.3f}",
                            bool(rho > 0.8), "Spearman ρ(parameter, η_M) > 0.8 along the front", rho))
        for j, fig, name, unit in ((1, 8, "r_P", "m"), (2, 9, "theta_P", "°"), (3, 10, "l1", "m")):
            tol = 0.05 * (BOUNDS_UPPER[j] - BOUNDS_LOWER[j])
            lo = float(X[:, j].min())
            C.append(_claim(f"fig{fig}-{name}{sid}", "paper §8", f"{name} stays near its upper bound "
                            f"{BOUNDS_UPPER[j]:g} {unit} along the whole front",
                            f"{who}: {name} {lo:.4f} … {X[:, j].max():.4f} {unit}",
                            bool(lo >= BOUNDS_UPPER[j] - tol), f"every front design within 5 % of the range "
                            f"({tol:g} {unit}) of the upper bound", lo))
    # Figs. 12–13
    for sid, st, who in (("", stats, "Table 2 pt 60"), ("-ours", stats_ours, "our mid-front design")):
        J, M = st["inv_kJ"], st["inv_kM"]
        pj, pm = J["planes"], M["planes"]
        C.append(_claim(f"fig12-centre-max{sid}", "paper §8", "1/k_J is highest at the centre of each plane",
                        f"{who}: argmax (x, y) [mm] per plane " + ", ".join(
                            f"({p['argmax_xy'][0] * 1e3:.0f}, {p['argmax_xy'][1] * 1e3:.0f})" for p in pj),
                        all(p["max_at_centre"] for p in pj), "argmax is the centre node of the map"))
        C.append(_claim(f"fig12-global-max{sid}", "paper §8",
                        "the overall maximum of 1/k_J is at the centre of the lowest plane z = 0.25 m",
                        f"{who}: plane maxima " + ", ".join(f"{p['max']:.4f}" for p in pj) + " (z = 0.25, 0.30, 0.35)",
                        bool(J["global_max_plane_z"] == 0.25 and pj[0]["max_at_centre"]),
                        "largest plane maximum on z = 0.25 at its centre", J["global_max"]))
        if not sid:
            C.append(_claim("fig12-max-value", "paper §8 (OCR garbled: '20.51')",
                            "1/k_J at the centre of z = 0.25 m is 0.51",
                            f"{pj[0]['centre']:.4f}", abs(pj[0]["centre"] - 0.51) <= 0.005,
                            "within ±0.005 (the two printed digits)", pj[0]["centre"]))
        means = [p["mean"] for p in pj]
        C.append(_claim(f"fig12-means{sid}", "paper §8", "plane means of 1/k_J rise with height",
                        f"{who}: " + ", ".join(f"{m:.4f}" for m in means), bool(means[0] < means[1] < means[2]),
                        "mean(0.25) < mean(0.30) < mean(0.35)", means))
        C.append(_claim(f"fig12-min{sid}", "paper §8", "the minimum of 1/k_J is at a far corner of z = 0.25 m",
                        f"{who}: minimum {J['global_min']:.4f} on z = {J['global_min_plane_z']:.2f} at (x, y) = "
                        f"({pj[0]['argmin_xy'][0] * 1e3:.0f}, {pj[0]['argmin_xy'][1] * 1e3:.0f}) mm on z = 0.25",
                        bool(J["global_min_plane_z"] == 0.25 and pj[0]["min_at_corner"]),
                        "smallest plane minimum on z = 0.25, at a corner", J["global_min"]))
        C.append(_claim(f"fig13-centre-max{sid}", "paper §8", "1/k_M is highest at the centre of each plane",
                        f"{who}: argmax (x, y) [mm] per plane " + ", ".join(
                            f"({p['argmax_xy'][0] * 1e3:.0f}, {p['argmax_xy'][1] * 1e3:.0f})" for p in pm),
                        all(p["max_at_centre"] for p in pm), "argmax is the centre node of the map"))
        means = [p["mean"] for p in pm]
        C.append(_claim(f"fig13-means{sid}", "paper §8", "plane means of 1/k_M fall with height",
                        f"{who}: " + ", ".join(f"{m:.4f}" for m in means), bool(means[0] > means[1] > means[2]),
                        "mean(0.25) > mean(0.30) > mean(0.35)", means))
        C.append(_claim(f"fig12-13-nonsingular{sid}", "paper §8",
                        "no workspace pose is near a singularity (1/k_J ≥ 0.2, 1/k_M ≥ 0.04)",
                        f"{who}: min 1/k_J {J['global_min']:.4f}, min 1/k_M {M['global_min']:.4f} on the "
                        f"{st['n_per_axis']}² maps, {J['n_unreachable']} unreachable",
                        bool(J["global_min"] >= 0.2 and M["global_min"] >= 0.04 and J["n_unreachable"] == 0),
                        "on the fine maps"))
    # grid convergence (docs/robots/hexa.md#quadrature), Table 2 point 60
    i60 = ref["points"].index(60)
    nodes = ref["nodes"]
    j3 = nodes["n"].index(3)
    eJ3 = nodes["eta_J"][j3, i60]
    if 11 in nodes["n"]:
        eJ11 = nodes["eta_J"][nodes["n"].index(11), i60]
        d11 = (eJ11 / eJ3 - 1) * 100
        C.append(_claim("grid-11", "docs/robots/hexa.md#quadrature", "η_J rises about 5 % from 3³ to 11³ nodes",
                        f"pt 60: {eJ3:.4f} → {eJ11:.4f} ({d11:+.2f} %)", 3.5 <= d11 <= 6.5,
                        "+3.5 … +6.5 %", d11))
    dconv = (ref["reference"]["eta_J"][i60] / eJ3 - 1) * 100
    C.append(_claim("grid-converged", "docs/robots/hexa.md#quadrature",
                    "η_J rises about 6–7 % from 3³ nodes to the continuous average",
                    f"pt 60: {eJ3:.4f} → {ref['reference']['eta_J'][i60]:.4f} ({dconv:+.2f} %, "
                    f"{ref['reference_grid']})", 5.0 <= dconv <= 7.5, "+5 … +7.5 %", dconv))
    # realistic joints
    x60 = table2_point(60).params()[None, :]
    sp = float(joint_spacing(x60)[0])
    C.append(_claim("theta120-coincident", "docs/robots/hexa.md#constraints",
                    "at θ_P ≈ 120° the paper's optimum puts two platform joints "
                    "in one place", f"Table 2 pt 60: nearest platform/base joints {sp * 1e3:.3f} mm apart",
                    sp < 1e-3, "< 1 mm", sp))
    return C


def _vs_front(eps, t2) -> dict:
    """The re-evaluated Table 2 designs against the ε-IPOPT reference front."""
    P = np.column_stack([t2["eta_J"], t2["eta_M"]])
    if eps is None or len(eps.F) == 0:
        return {"point": t2["point"], "dominated": None, "eta_J_gap": None}
    f = eps.F[np.argsort(eps.F[:, 1])]
    return {"point": t2["point"], "dominated": _dominated_by(eps.F, P),
            "eta_J_front_at_eta_M": [float(np.interp(em, f[:, 1], f[:, 0])) if f[0, 1] <= em <= f[-1, 1]
                                     else None for em in P[:, 1]],
            "eta_J_gap": _gap_to_front(eps.F, P)}


# ============================================================================================ entry point
def run_paper_study(out, quick: bool = False, seed: int = 0, n_threads: int = 2, progress: bool = False,
                    backend: str = "compiled", executor=None, **overrides) -> dict:
    """Run the paper study and write every figure, the tables and ``summary.json`` into ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created).
    quick : bool
        :data:`QUICK` sizes instead of :data:`FULL`.
    seed : int
        Seed of the MOBA runs (paper and realistic mode).
    n_threads : int
        Threads of the compiled evaluator.
    progress : bool
        Progress bars of the optimiser runs (tqdm on stderr, from :func:`hexa_sym.optim.optimize`).
    backend : {"compiled", "casadi"}
        Evaluator backend of every computation.
    executor : distributed.Client, optional
        Run the four optimiser runs (MOBA and ε-IPOPT, paper and realistic mode) as Dask tasks on this
        client's workers (:mod:`hexa_sym.distributed`); the results are those of local runs.
    **overrides
        Any field of :class:`StudyConfig` (e.g. ``budget=5000, map_n=11``), for tests and experiments.

    Returns
    -------
    dict
        The key numbers also written to ``summary.json``: ``table2`` (re-evaluation), ``front``
        (MOBA, endpoints, hypervolume), ``eps_front``, ``realistic``, ``maps``, ``grid_refinement``,
        ``claims`` (list of {id, source, stated, measured, criterion, holds}), ``files``, ``timings_s``.

    Raises
    ------
    InvalidOptionError
        For an unknown override or an invalid size.
    """
    base = QUICK if quick else FULL
    names = {f.name for f in dataclasses.fields(StudyConfig)}
    bad = sorted(set(overrides) - names)
    if bad:
        raise InvalidOptionError(f"unknown study option(s) {', '.join(bad)}; known: {', '.join(sorted(names))}")
    cfg = dataclasses.replace(base, **overrides)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    timings: dict[str, float] = {}
    written: list[Path] = []

    def stage(name):
        timings[name] = round(time.perf_counter() - stage.t0, 3)
        stage.t0 = time.perf_counter()
        log.info("study: %s done in %.1f s", name, timings[name])
    stage.t0 = time.perf_counter()

    log.info("study: %s mode into %s (seed %d, %d threads)", "quick" if quick else "full", out, seed, n_threads)
    t2 = _table2_reevaluated(n_threads, backend)
    stage("table2")
    bars = progress and executor is None      # a worker's bars would go to its own stderr
    runs = {"moba_paper": ("moba", dict(budget=cfg.budget, seed=seed, mode="paper")),
            "eps_paper": ("eps", dict(n_levels=cfg.eps_levels, mode="paper", sweep=cfg.eps_sweep)),
            "moba_realistic": ("moba", dict(budget=cfg.realistic_budget, seed=seed, mode="realistic")),
            "eps_realistic": ("eps", dict(n_levels=cfg.realistic_eps_levels, mode="realistic", sweep="eta_M"))}
    jobs = [dict(kind=kind, cfg=cfg, kw=dict(kw, progress=bars, backend=backend,
                                             **({"n_threads": n_threads} if kind == "moba" else {})))
            for kind, kw in runs.values()]
    if executor is None:
        done = []
        for name, job in zip(runs, jobs):
            done.append(study_run(**job))
            stage(name)
    else:
        done = run_tasks(executor, study_run, jobs, list(runs), progress=progress, desc="study", logger=log)
        stage("optimiser_runs")
    moba, eps, real, real_eps = done
    if len(moba.F) == 0:
        raise RuntimeError(f"the MOBA run found no feasible design in {moba.n_evals} evaluations; raise the budget")
    d60 = table2_point(60)
    mid = (len(moba.F) + 1) // 2 - 1
    d_mid = Design.from_array(moba.X[mid])
    maps = _plane_maps(d60, cfg.map_n, backend)
    stats = _map_stats(maps)
    stats_ours = _map_stats(_plane_maps(d_mid, cfg.map_n, backend))
    stage("maps")
    ref = _grid_refinement(cfg, n_threads, backend)
    stage("grid_refinement")

    plt = _mpl()
    with plt.rc_context(STYLE):
        _fig_front(out, moba, eps, t2, written)
        _fig_params(out, moba, eps, t2, written)
        _fig_maps(out, maps, "inv_kJ", "fig12_inv_kJ_planes", r"$1/k_J$ [–]", "Table 2 pt 60", written)
        _fig_maps(out, maps, "inv_kM", "fig13_inv_kM_planes", r"$1/k_M$ [–]", "Table 2 pt 60", written)
        _fig_refinement(out, ref, written)
        _fig_realistic(out, moba, eps, real, real_eps, written)
    ours_rows, paper_rows = _table2_rows(moba, t2)
    _write_tables(out, ours_rows, paper_rows, len(moba.F), written)
    stage("figures_tables")

    claims = _claims(cfg, moba, eps, t2, stats, stats_ours, ref)

    def front_summary(r):
        if r is None or len(r.F) == 0:
            return {"n_points": 0}
        return {"n_points": len(r.F), "n_evals": int(r.n_evals), "wall_time_s": float(r.wall_time),
                "stop_reason": r.info.get("stop_reason"), "options": r.info.get("options"),
                "first": {"eta_J": r.F[0, 0], "eta_M": r.F[0, 1], "X": r.X[0]},
                "last": {"eta_J": r.F[-1, 0], "eta_M": r.F[-1, 1], "X": r.X[-1]},
                "eta_J_range": [float(r.F[:, 0].min()), float(r.F[:, 0].max())],
                "eta_M_range": [float(r.F[:, 1].min()), float(r.F[:, 1].max())],
                "theta_P_range": [float(r.X[:, 2].min()), float(r.X[:, 2].max())],
                "hypervolume_ref_0.40_0.060": _hypervolume(r.F)}

    real_sp = joint_spacing(np.column_stack([real.X[:, 0], real.X[:, 1], np.radians(real.X[:, 2])])) \
        if len(real.F) else np.array([])
    summary = {
        "paper": "Mirshekari, Ghanbarzadeh, Heidari Shirazi, Modares Mech. Eng. 16(8) 365-374, 2016",
        "mode": "quick" if quick else "full",
        "seed": seed,
        "n_threads": n_threads,
        "config": dataclasses.asdict(cfg),
        "versions": package_versions(),
        "table2": {k: t2[k] for k in ("point", "eta_J_printed", "eta_J", "dev_J_pct", "eta_M_printed", "eta_M",
                                      "dev_M_pct", "min_inv_kJ", "min_inv_kM")},
        "table2_ours": ours_rows,
        "table2_vs_eps_front": _vs_front(eps, t2),
        "front": front_summary(moba),
        "front_history_tail": moba.history[-3:] if moba.history else [],
        "eps_front": {**front_summary(eps), "n_failed": eps.info.get("n_failed")},
        "realistic": {"moba": front_summary(real), "eps": front_summary(real_eps),
                      "min_joint_spacing_m": float(real_sp.min()) if len(real_sp) else None},
        "maps": {"design": "Table 2 point 60", "X": d60.as_array(), **stats},
        "maps_our_mid": {"design": f"our front point {mid + 1}", "X": moba.X[mid], **stats_ours},
        "grid_refinement": ref,
        "claims": claims,
        "files": sorted(p.name for p in written) + ["summary.json"],
    }
    timings["total"] = round(time.perf_counter() - t_all, 3)
    summary["timings_s"] = timings
    summary = jsonable(summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, ensure_ascii=False), encoding="utf-8")
    n_hold = sum(c["holds"] for c in claims)
    log.info("study: %d files in %s, %d/%d claims hold, %.1f s", len(summary["files"]), out, n_hold, len(claims),
             timings["total"])
    return summary
