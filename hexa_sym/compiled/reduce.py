"""Per-pose and per-design reductions in numpy, mirroring ``codegen/hexa_batch.c``.

The CasADi virtual-machine backend uses these; the compiled backend does the same in C. Keeping both
lets the tests compare two independent implementations of the reductions too.
"""
from __future__ import annotations

import numpy as np

from hexa_sym.robots.hexa.model import COINCIDENT_PAIRS
from hexa_sym.robots.poses import nonsingular
from hexa_sym.robots.segments import segment_distance  # noqa: F401  (the numpy twin; imported from here too)

POSE_FIELDS = ("inv_kJ", "inv_kM", "reachable", "reach_min", "cos_a1_min", "cos_a2_max",
               "dist_paper", "dist_all", "dist_arms")
GLOBAL_FIELDS = ("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable", "reach_min",
                 "alpha1_max_deg", "alpha2_min_deg", "dist_paper_min", "dist_all_min", "dist_arms_min")


_PAIRS = [(i, j) for i in range(6) for j in range(i + 1, 6)]
_PAPER_MASK = np.array([not ({i, j} in [set(c) for c in COINCIDENT_PAIRS]) for i, j in _PAIRS])


def inv_cond(A: np.ndarray) -> np.ndarray:
    """σ_min/σ_max of a stack of matrices (..., n, n) by numpy's SVD; NaN where not finite."""
    A = np.asarray(A, float)
    out = np.full(A.shape[:-2], np.nan)
    ok = np.isfinite(A).all(axis=(-2, -1))
    if ok.any():
        s = np.linalg.svd(A[ok], compute_uv=False)
        with np.errstate(invalid="ignore", divide="ignore"):
            out[ok] = np.where(s[..., 0] > 0, s[..., -1] / s[..., 0], np.nan)
    return out


def pose_reduce(J_d, MJ, reach, cos1, cos2, U, P, design_ok, B=None) -> dict[str, np.ndarray]:
    """Per-pose quantities from the core outputs.

    Parameters
    ----------
    J_d, MJ : (..., 6, 6)
    reach, cos1, cos2 : (..., 6)
    U, P : (..., 6, 3) joint positions, leg-major [m]
    design_ok : (...) bool
    B : (..., 6, 3), optional
        Base joints [m], for the arm–arm distances (segments B_i → U_i); ``dist_arms`` is NaN without.

    Returns
    -------
    dict
        (...) arrays named :data:`POSE_FIELDS`. ``reachable`` is False where a leg does not reach
        or the pose is singular (:func:`nonsingular`); the indices and distances are NaN there.
    """
    kj, km = inv_cond(J_d), inv_cond(MJ)
    rmin = reach.min(axis=-1)
    with np.errstate(invalid="ignore"):
        ok = design_ok & (rmin >= 0) & nonsingular(kj, km)
    i, j = np.array(_PAIRS).T
    d = segment_distance(U[..., i, :], P[..., i, :], U[..., j, :], P[..., j, :])
    if B is None:
        d_arms = np.full(d.shape[:-1], np.nan)
    else:
        B = np.broadcast_to(B, U.shape)
        d_arms = segment_distance(B[..., i, :], U[..., i, :], B[..., j, :], U[..., j, :]).min(axis=-1)
    out = {
        "inv_kJ": np.where(ok, kj, np.nan), "inv_kM": np.where(ok, km, np.nan), "reachable": ok,
        "reach_min": rmin, "cos_a1_min": cos1.min(axis=-1), "cos_a2_max": cos2.max(axis=-1),
        "dist_paper": d[..., _PAPER_MASK].min(axis=-1), "dist_all": d.min(axis=-1), "dist_arms": d_arms,
    }
    for k in ("reach_min", "cos_a1_min", "cos_a2_max"):
        out[k] = np.where(design_ok, out[k], np.nan)
    for k in ("dist_paper", "dist_all", "dist_arms"):   # links exist (|P − U| = l2) only where reachable
        out[k] = np.where(ok, out[k], np.nan)
    return out


def global_reduce(pose: dict[str, np.ndarray], weights: np.ndarray,
                  counts: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Per-design reduction of :func:`pose_reduce` output of shape (n, N) with grid weights (N,).

    ``counts`` (N,): how many poses of the full grid each pose stands for (default 1 each).
    """
    ok = pose["reachable"]
    counts = np.ones(ok.shape[1]) if counts is None else np.asarray(counts, float)
    n_ok = (ok * counts).sum(axis=1)
    full = n_ok == counts.sum()
    anyok = n_ok > 0

    def masked(key, fn, fill):
        v = np.where(ok, pose[key], fill)
        return fn(v, axis=1)

    with np.errstate(invalid="ignore"):
        eta_J = np.where(full, np.nansum(np.where(ok, pose["inv_kJ"], 0.0) * weights, axis=1), np.nan)
        eta_M = np.where(full, np.nansum(np.where(ok, pose["inv_kM"], 0.0) * weights, axis=1), np.nan)
        out = {
            "eta_J": eta_J, "eta_M": eta_M,
            "min_inv_kJ": np.where(full, masked("inv_kJ", np.min, np.inf), np.nan),
            "min_inv_kM": np.where(full, masked("inv_kM", np.min, np.inf), np.nan),
            "frac_reachable": n_ok / counts.sum(),
            "reach_min": np.min(pose["reach_min"], axis=1),
            "alpha1_max_deg": np.where(anyok, np.degrees(np.arccos(np.clip(
                masked("cos_a1_min", np.min, np.inf), -1, 1))), np.nan),
            "alpha2_min_deg": np.where(anyok, np.degrees(np.arccos(np.clip(
                masked("cos_a2_max", np.max, -np.inf), -1, 1))), np.nan),
            "dist_paper_min": np.where(anyok, masked("dist_paper", np.min, np.inf), np.nan),
            "dist_all_min": np.where(anyok, masked("dist_all", np.min, np.inf), np.nan),
            "dist_arms_min": np.where(anyok, masked("dist_arms", np.min, np.inf), np.nan),
        }
    return out
