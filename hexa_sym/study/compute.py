"""The study's computations: optimiser runs, Table 2 re-evaluated, workspace maps, grid refinement and front
metrics."""
from __future__ import annotations

import math

import numpy as np

from hexa_sym import global_indices, local_indices
from hexa_sym.robots.hexa.design import Design
from hexa_sym.robots.hexa.paper import TABLE2, table2_designs, table2_point
from hexa_sym.study.config import HALF, PLANES, StudyConfig


def make_claim(cid: str, source: str, stated: str, measured: str, holds: bool, criterion: str,
           value=None) -> dict:
    return {"id": cid, "source": source, "stated": stated, "measured": measured, "criterion": criterion,
            "holds": bool(holds), "value": value}


def front_positions(k: int) -> list[tuple[int, int]]:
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


def front_hypervolume(F: np.ndarray) -> float:
    """Hypervolume of a maximised (η_J, η_M) front above the package's reference point (η_J 0.40, η_M 0.060)."""
    from moocore import hypervolume

    from hexa_sym.optim import REF_POINT
    ref = -np.asarray(REF_POINT, float)
    F = np.asarray(F, float).reshape(-1, 2)
    F = F[np.all(F > ref, axis=1)]
    if len(F) == 0:
        return 0.0
    return float(hypervolume(F, ref=ref, maximise=True))


def dominated_by(front: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """For each point (η_J, η_M), whether some member of ``front`` dominates it (maximisation)."""
    front = np.asarray(front, float).reshape(-1, 2)
    out = []
    for p in np.asarray(pts, float).reshape(-1, 2):
        ge = np.all(front >= p, axis=1) & np.any(front > p, axis=1)
        out.append(bool(ge.any()))
    return np.array(out, dtype=bool)


def gap_to_front(front: np.ndarray, pts: np.ndarray) -> np.ndarray:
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


def spearman(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 3:
        return float("nan")
    ra, rb = np.argsort(np.argsort(a)), np.argsort(np.argsort(b))
    return float(np.corrcoef(ra, rb)[0, 1])


# ============================================================================================ computations
def run_moba(cfg: "StudyConfig", *, budget: int, seed: int, mode: str, n_threads: int, progress, backend):
    from hexa_sym.optim import optimize
    return optimize("moba-paper", budget=budget, seed=seed, grid="paper", mode=mode, progress=progress,
                    n_threads=n_threads, backend=backend, n_nondominated=cfg.n_nondominated,
                    **cfg.moba).sorted()


def run_eps(n_levels: int, mode: str, sweep: str, *, progress, backend):
    from hexa_sym.optim import optimize
    return optimize("eps-ipopt", grid="paper", mode=mode, progress=progress, backend=backend,
                    n_levels=n_levels, sweep=sweep).sorted()


def study_run(kind: str, cfg: StudyConfig, kw: dict):
    """One optimiser run of the study, ``kind`` "moba" (:func:`run_moba`) or "eps" (:func:`run_eps`).

    The unit of work of a Dask task when the study has an executor.
    """
    return run_moba(cfg, **kw) if kind == "moba" else run_eps(**kw)


def table2_reevaluated(n_threads: int, backend: str) -> dict:
    g = global_indices(table2_designs(), grid="paper", n_threads=n_threads, backend=backend)
    pts = TABLE2[:, 0].astype(int)
    return {"point": pts, "X": TABLE2[:, 3:], "eta_J_printed": TABLE2[:, 1], "eta_M_printed": TABLE2[:, 2],
            "eta_J": np.asarray(g.eta_J), "eta_M": np.asarray(g.eta_M),
            "dev_J_pct": (np.asarray(g.eta_J) / TABLE2[:, 1] - 1) * 100,
            "dev_M_pct": (np.asarray(g.eta_M) / TABLE2[:, 2] - 1) * 100,
            "min_inv_kJ": np.asarray(g.min_inv_kJ), "min_inv_kM": np.asarray(g.min_inv_kM)}


def plane_maps(design: Design, n: int, backend: str) -> dict:
    t = np.linspace(-HALF, HALF, n)
    X, Y = np.meshgrid(t, t, indexing="ij")
    q = np.zeros((len(PLANES), n * n, 6))
    for k, z in enumerate(PLANES):
        q[k, :, 0], q[k, :, 1], q[k, :, 2] = X.ravel(), Y.ravel(), z
    r = local_indices(design, q.reshape(-1, 6), backend=backend)
    return {"t": t, "inv_kJ": np.asarray(r.inv_kJ).reshape(len(PLANES), n, n),
            "inv_kM": np.asarray(r.inv_kM).reshape(len(PLANES), n, n),
            "reachable": np.asarray(r.reachable).reshape(len(PLANES), n, n)}


def map_stats(maps: dict) -> dict:
    t = maps["t"]
    n = len(t)
    c = n // 2
    step = t[1] - t[0]
    out = {}
    for key in ("inv_kJ", "inv_kM"):
        V = maps[key]
        planes = []
        for k, z in enumerate(PLANES):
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
        out[key] = {"planes": planes, "global_max_plane_z": PLANES[kmax], "global_min_plane_z": PLANES[kmin],
                    "global_max": planes[kmax]["max"], "global_min": planes[kmin]["min"],
                    "n_unreachable": int((~maps["reachable"]).sum())}
    out["n_per_axis"] = n
    return out


def grid_refinement(cfg: StudyConfig, n_threads: int, backend: str) -> dict:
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


