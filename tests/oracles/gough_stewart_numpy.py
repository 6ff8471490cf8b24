"""Plain numpy model of the Gough–Stewart platform, a second implementation beside the CasADi one
(baseline, tests).

Vectorised over designs and poses. The mass matrix is built in closed form (the CasADi model's M comes
from the Hessian of the kinetic energy; its fast M·J uses the same closed form as here): with v_Pi = A_i Ẋ, A_i = [I₃, −[R p_i ×]], s_i = l_min / (2 l_i) and P⊥ = I − n_i n_iᵀ, the
two cylinders of leg i contribute ½ v_Piᵀ S_i v_Pi with

    S_i = m_c I + (2 m_c (s_i² − s_i) + 2 I⊥ / l_i²) P⊥

(housing centre velocity s_i l_i ṅ_i, piston centre velocity v_Pi − s_i l_i ṅ_i, both turning with
|ω_i| = |P⊥ v_Pi| / l_i), so M_X = diag(m_P I, R I_P Rᵀ) + Σ A_iᵀ S_i A_i, M J = J⁻ᵀ M_X and
M = J⁻ᵀ M_X J⁻¹.
"""
from __future__ import annotations

import math

import numpy as np

from oracles.hexa_numpy import rotation_matrix
from hexa_sym.compiled.reduce import inv_cond, segment_distance

_PATTERN = np.array([[-0.5, 0.0], [0.5, 0.0], [-0.5, 1.0], [0.5, 1.0], [-0.5, -1.0], [0.5, -1.0]])
_PAIRS = [(i, j) for i in range(6) for j in range(i + 1, 6)]


def gs_joints(P) -> tuple[np.ndarray, np.ndarray]:
    """Base joints B (n, 6, 3) and platform-frame joints p (n, 6, 3) of parameter rows P (n, 9)."""
    P = np.atleast_2d(np.asarray(P, float))
    out = []
    for r, t in ((P[:, 0], P[:, 2]), (P[:, 1], P[:, 3])):
        ang = t[:, None] * _PATTERN[:, 0] + (2 * math.pi / 3) * _PATTERN[:, 1]
        out.append(np.stack([r[:, None] * np.cos(ang), r[:, None] * np.sin(ang), np.zeros_like(ang)], -1))
    return out[0], out[1]


def gs_local_xR(P, x, R) -> dict[str, np.ndarray]:
    """The model at positions x (N, 3) and rotations R (N, 3, 3) for parameter rows P (n, 9).

    Returns
    -------
    dict
        Arrays over (n, N): ``lengths``, ``reach`` (…, 6); ``J``, ``J_d``, ``M_X``, ``M``, ``MJ``
        (…, 6, 6); ``B``, ``Pj`` (…, 6, 3) leg end points; ``base_joint_cos``, ``platform_joint_cos``,
        ``leg_distance`` (…).
    """
    P = np.atleast_2d(np.asarray(P, float))
    x = np.asarray(x, float).reshape(-1, 3)
    R = np.asarray(R, float).reshape(-1, 3, 3)
    B, pp = gs_joints(P)
    Rp = np.einsum("Nab,nib->nNia", R, pp)                       # (n, N, 6, 3)
    Pj = x[None, :, None, :] + Rp
    Bb = np.broadcast_to(B[:, None], Pj.shape)
    L = Pj - Bb
    l = np.linalg.norm(L, axis=-1)
    n = L / l[..., None]
    l_min, l_max = P[:, 4][:, None, None], P[:, 5][:, None, None]
    reach = np.minimum(l - l_min, l_max - l) / (l_max - l_min)
    J = np.concatenate([n, np.cross(Rp, n)], axis=-1)
    J_d = J.copy()
    J_d[..., 3:] /= P[:, 1][:, None, None, None]
    # mass model
    rho, r_link, t_pl, r_P = P[:, 6], P[:, 7], P[:, 8], P[:, 1]
    m_P = rho * math.pi * r_P ** 2 * t_pl
    Ia, Ic = m_P * (3 * r_P ** 2 + t_pl ** 2) / 12, m_P * r_P ** 2 / 2
    m_c = rho * math.pi * r_link ** 2 * P[:, 4]
    I_perp = m_c * (3 * r_link ** 2 + P[:, 4] ** 2) / 12
    nz = R[:, :, 2]                                              # (N, 3) platform normal
    I_w = (Ia[:, None, None, None] * np.eye(3)
           + (Ic - Ia)[:, None, None, None] * np.einsum("Na,Nb->Nab", nz, nz)[None])
    nn, NN = len(P), len(x)
    M_X = np.zeros((nn, NN, 6, 6))
    M_X[..., 0:3, 0:3] = m_P[:, None, None, None] * np.eye(3)
    M_X[..., 3:6, 3:6] = I_w
    s = P[:, 4][:, None, None] / (2 * l)
    coef = 2 * m_c[:, None, None] * (s ** 2 - s) + 2 * I_perp[:, None, None] / l ** 2
    Pperp = np.eye(3) - n[..., :, None] * n[..., None, :]
    S = m_c[:, None, None, None, None] * np.eye(3) + coef[..., None, None] * Pperp      # (n, N, 6, 3, 3)
    A = np.zeros(Rp.shape[:-1] + (3, 6))
    A[..., 0:3] = np.eye(3)
    rx, ry, rz = Rp[..., 0], Rp[..., 1], Rp[..., 2]
    A[..., 0, 4], A[..., 0, 5] = rz, -ry                           # −[r×]
    A[..., 1, 3], A[..., 1, 5] = -rz, rx
    A[..., 2, 3], A[..., 2, 4] = ry, -rx
    M_X += np.einsum("...iak,...iab,...ibm->...km", A, S, A)
    Jt = np.swapaxes(J, -1, -2)
    MJ = np.linalg.solve(Jt, M_X)
    M = np.swapaxes(np.linalg.solve(Jt, np.swapaxes(MJ, -1, -2)), -1, -2)
    i, j = np.array(_PAIRS).T
    dist = segment_distance(Bb[..., i, :], Pj[..., i, :], Bb[..., j, :], Pj[..., j, :]).min(axis=-1)
    return {"lengths": l, "reach": reach, "J": J, "J_d": J_d, "M_X": M_X, "M": M, "MJ": MJ, "B": Bb, "Pj": Pj,
            "base_joint_cos": n[..., 2].min(axis=-1),
            "platform_joint_cos": np.einsum("nNia,Na->nNi", n, nz).min(axis=-1),
            "leg_distance": dist}


def gs_local(P, poses) -> dict[str, np.ndarray]:
    """:func:`gs_local_xR` at poses (N, 6) [x, y, z, rx, ry, rz] (R = Rz Ry Rx), plus the indices
    ``inv_kJ``, ``inv_kM`` (n, N) by numpy's SVD (NaN where a leg does not reach)."""
    poses = np.asarray(poses, float).reshape(-1, 6)
    out = gs_local_xR(P, poses[:, 0:3], rotation_matrix(poses[:, 3], poses[:, 4], poses[:, 5]))
    ok = out["reach"].min(axis=-1) >= 0
    out["inv_kJ"] = np.where(ok, inv_cond(out["J_d"]), np.nan)
    out["inv_kM"] = np.where(ok, inv_cond(out["MJ"]), np.nan)
    out["reachable"] = ok & np.isfinite(out["inv_kJ"]) & np.isfinite(out["inv_kM"])
    return out


def gs_global(P, poses, weights) -> dict[str, np.ndarray]:
    """Weighted means η_J, η_M (NaN unless every pose is reachable), the index minima, the fraction
    reached and the minima of the three quantities over reachable poses, each (n,)."""
    loc = gs_local(P, poses)
    ok = loc["reachable"]
    w = np.asarray(weights, float)
    full = ok.all(axis=1)
    anyok = ok.any(axis=1)
    res = {}
    with np.errstate(invalid="ignore"):
        for k, name in (("inv_kJ", "eta_J"), ("inv_kM", "eta_M")):
            res[name] = np.where(full, (np.where(ok, loc[k], 0.0) * w).sum(axis=1), np.nan)
            res["min_" + k] = np.where(full, np.where(ok, loc[k], np.inf).min(axis=1), np.nan)
        res["frac_reachable"] = ok.mean(axis=1)
        res["reach_min"] = loc["reach"].min(axis=(1, 2))
        for k in ("base_joint_cos", "platform_joint_cos", "leg_distance"):
            res[k] = np.where(anyok, np.where(ok, loc[k], np.inf).min(axis=1), np.nan)
    return res
