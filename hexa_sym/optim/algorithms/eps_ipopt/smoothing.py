"""Smooth bounds of the extreme singular values of m×m matrices (m = 6, or 3 for a translational robot;
the formulas name the 6×6 case: σ₅, σ₆ are the two smallest), with derivatives (the kinks' treatment).

At symmetric poses two singular values can cross exactly, so σ_max (σ_min) is the max (min) of two smooth
branches, kinked where they cross. With a = (σ₁+σ₂)/2, b = (σ₁−σ₂)/2, c = (σ₅+σ₆)/2, e = (σ₅−σ₆)/2,

    σ̃_max = a + δ L(b/δ) ≥ σ₁,   σ̃_min = c − δ' L(e/δ') ≤ σ₆,   L(t) = log(2 cosh t),   δ = κ a,  δ' = κ σ₅σ₆/c,

smooth in b² and e² (symmetric functions of each pair), within δ log 2 of σ₁ (σ₆) at a crossing and
≈ δ e^{−2|b|/δ} away from one. A pair that symmetry keeps exactly double has no kink and is not smoothed.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["smooth_extremes", "DOUBLE_TOL"]

#: (σ₁ − σ₂)/2 relative to (σ₁ + σ₂)/2 below which a pair counts as exactly double (round-off).
DOUBLE_TOL = 1e-12


def smooth_extremes(A: np.ndarray, dA: np.ndarray | None, kappa: float):
    """Smooth bounds of σ_max and σ_min of a stack of 6×6 matrices and their derivatives.

    Parameters
    ----------
    A : ndarray (N, m, m)
    dA : ndarray (N, n, m, m) or None
        Derivatives of A w.r.t. n variables.
    kappa : float
        Smoothing κ (0: the exact σ_max, σ_min).

    Returns
    -------
    values : ndarray (N, 2)
        [σ̃_max, σ̃_min] (NaN where A is not finite).
    grad : ndarray (N, 2, n) or None
    kink : float
        The smallest |half-gap|/δ of a smoothed pair (b/δ, e/δ'), ∞ if none or κ = 0: where it is large
        (≳ 18) the smoothing changes nothing at double precision, and a smaller κ would give the same.
    """
    N = len(A)
    val = np.full((N, 2), np.nan)
    grad = np.full((N, 2, dA.shape[1]), np.nan) if dA is not None else None
    ok = np.isfinite(A).all(axis=(1, 2))
    if dA is not None:
        ok &= np.isfinite(dA).all(axis=(1, 2, 3))
    kink = math.inf
    if not ok.any():
        return val, grad, kink
    if dA is None:
        s, ds = np.linalg.svd(A[ok], compute_uv=False), None
    else:
        Uu, s, Vh = np.linalg.svd(A[ok])
        m = A.shape[-1]
        idx = [0, 1, m - 2, m - 1]
        # dσ_i = u_iᵀ dA v_i for the two largest and the two smallest: (N_ok, n, 4)
        ds = np.einsum("nia,njik,nak->nja", Uu[:, :, idx], dA[ok], Vh[:, idx, :])
    s0, s1, s4, s5 = s[:, 0], s[:, 1], s[:, -2], s[:, -1]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        if kappa > 0:
            a, b, c, e = (s0 + s1) / 2, (s0 - s1) / 2, (s4 + s5) / 2, (s4 - s5) / 2
            # soft |·|: δ L(b/δ) with L(t) = log(2 cosh t) = |t| + log(1 + exp(−2|t|)), even in b (so
            # smooth in b²); a pair that symmetry keeps exactly double has no kink and is not smoothed
            on_t, on_b = b > DOUBLE_TOL * a, e > DOUBLE_TOL * c
            dt = np.where(on_t, kappa * a, 1.0)
            db_ = np.where(on_b, kappa * s4 * s5 / c, 1.0)
            xt, xb = np.where(on_t, b / dt, 0.0), np.where(on_b, e / db_, 0.0)
            lt = np.where(on_t, xt + np.log1p(np.exp(-2 * xt)), 0.0)
            lb = np.where(on_b, xb + np.log1p(np.exp(-2 * xb)), 0.0)
            smax, smin = a + dt * lt, c - db_ * lb
            xs = np.concatenate([xt[on_t], xb[on_b]])
            kink = float(xs.min()) if xs.size else math.inf
        else:
            smax, smin = s0, s5
        val[ok] = np.column_stack([smax, smin])
        if ds is None:
            return val, grad, kink
        d0, d1, d4, d5 = (ds[:, :, k] for k in range(4))
        if kappa > 0:
            # at an exact double value only the (basis-invariant) sum d0 + d1 enters
            da, dbb = (d0 + d1) / 2, (d0 - d1) / 2
            dc, de = (d4 + d5) / 2, (d4 - d5) / 2
            ddt = kappa * da * on_t[:, None]
            ddb = kappa * ((d4 * s5[:, None] + s4[:, None] * d5) / c[:, None]
                           - (s4 * s5 / c ** 2)[:, None] * dc) * on_b[:, None]
            # d[δ L(b/δ)] = L'(x) db + (L − x L'(x)) dδ with L' = tanh
            tt, tb = np.tanh(xt), np.tanh(xb)
            dsmax = da + tt[:, None] * dbb + (lt - xt * tt)[:, None] * ddt
            dsmin = dc - tb[:, None] * de - (lb - xb * tb)[:, None] * ddb
        else:
            dsmax, dsmin = d0, d5
        grad[ok] = np.stack([dsmax, dsmin], axis=1)
    return val, grad, kink
