"""numpy twin of the Delta model (test oracle, not a test module).

Written from the geometry of docs/robots/delta.md without CasADi and by other routes than the
contract model where one exists:

* inverse kinematics by the tangent half-angle substitution (a quadratic in tan(θ/2)), both roots,
  the elbow-out one chosen by comparing l_A cos θ;
* forward kinematics by trilateration of the three spheres |x + r_P u_i − E_i| = l_B;
* M_X assembled body by body as matrices (no Hessian): Ė_i = b_i j_iᵀ ẋ = B_i ẋ, so a rod centre moves
  with (I + B_i)/2 ẋ and turns with [n̂_i×](I − B_i)/l_B ẋ.
"""
from __future__ import annotations

import math

import numpy as np

PHI = np.array([0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0])
U = np.column_stack([np.cos(PHI), np.sin(PHI), np.zeros(3)])      # (3 legs, 3)
T = np.column_stack([-np.sin(PHI), np.cos(PHI), np.zeros(3)])
EZ = np.array([0.0, 0.0, 1.0])


def ik_both(p, x):
    """Both IK roots θ (N, 3, 2) at positions x (N, 3) (NaN where a leg does not reach)."""
    r_B, r_P, l_A, l_B = p[:4]
    x = np.atleast_2d(x)
    D = x[:, None, :] + (r_P - r_B) * U[None]                   # (N, 3, 3)
    du, dz = np.einsum("nij,ij->ni", D, U), D[..., 2]
    K = (np.einsum("nij,nij->ni", D, D) + l_A ** 2 - l_B ** 2) / (2 * l_A)
    # du (1 - t²) - 2 dz t = K (1 + t²)  ->  (K + du) t² + 2 dz t + (K - du) = 0
    with np.errstate(invalid="ignore"):
        s = np.sqrt(dz ** 2 + du ** 2 - K ** 2)
    return np.stack([2 * np.arctan((-dz + s) / (K + du)), 2 * np.arctan((-dz - s) / (K + du))], axis=-1)


def ik(p, x):
    """Elbow-out θ (N, 3): of the two roots, the one with the larger l_A cos θ."""
    th = ik_both(p, x)
    pick = np.cos(th[..., 0]) >= np.cos(th[..., 1])
    return np.where(pick, th[..., 0], th[..., 1])


def elbows(p, theta):
    """E_i (N, 3, 3) and b_i = ∂E_i/∂θ_i (N, 3, 3) for θ (N, 3)."""
    r_B, l_A = p[0], p[2]
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    E = r_B * U[None] + l_A * (c * U[None] - s * EZ)
    b = l_A * (-s * U[None] - c * EZ)
    return E, b


def platform_joints(p, x):
    """C_i = x + r_P u_i, (N, 3, 3)."""
    return np.atleast_2d(x)[:, None, :] + p[1] * U[None]


def forward(p, theta):
    """Both platform positions (N, 2, 3) for θ (N, 3), by trilateration (the two assembly modes,
    mirror images in the plane of the three sphere centres)."""
    E, _ = elbows(p, theta)
    S = E - p[1] * U[None]                                       # sphere centres, radius l_B
    r = p[3]
    out = []
    for P1, P2, P3 in S:
        d = np.linalg.norm(P2 - P1)
        ex = (P2 - P1) / d
        i = ex @ (P3 - P1)
        ey = P3 - P1 - i * ex
        ey /= np.linalg.norm(ey)
        ez = np.cross(ex, ey)
        j = ey @ (P3 - P1)
        a = d / 2
        bb = (i ** 2 + j ** 2) / (2 * j) - i / j * a
        c = math.sqrt(max(r ** 2 - a ** 2 - bb ** 2, 0.0))
        out.append([P1 + a * ex + bb * ey + sgn * c * ez for sgn in (1, -1)])
    return np.array(out)


def jacobian(p, x):
    """J (N, 3, 3), row i = n_iᵀ / (n_i · b_i)."""
    theta = ik(p, x)
    E, b = elbows(p, theta)
    n = platform_joints(p, x) - E
    return n / np.einsum("nij,nij->ni", n, b)[..., None]


def skew(v):
    """[v×] of vectors v (..., 3), (..., 3, 3)."""
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1), np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def mass_matrices(p, x):
    """(M (N, 3, 3), M J (N, 3, 3)) with T = ½ θ̇ᵀ M θ̇."""
    r_P, l_A, l_B, rho, r, t_p = p[1:7]
    m_P = rho * math.pi * r_P ** 2 * t_p
    m_A = rho * math.pi * r ** 2 * l_A
    I_A = m_A * (3 * r ** 2 + l_A ** 2) / 12 + m_A * (l_A / 2) ** 2   # parallel-axis theorem
    m_B = rho * math.pi * r ** 2 * l_B
    I_B = m_B * (3 * r ** 2 + l_B ** 2) / 12
    x = np.atleast_2d(x)
    theta = ik(p, x)
    E, b = elbows(p, theta)
    n = platform_joints(p, x) - E                               # (N, legs, 3)
    J = jacobian(p, x)
    I3 = np.eye(3)
    B = b[..., :, None] * J[..., None, :]                       # Ė_i = B_i ẋ, (N, legs, 3, 3)
    W = skew(n / l_B) @ (I3 - B) / l_B                          # rod angular velocity = W_i ẋ
    IpB = I3 + B
    MX = m_P * I3 + np.sum(I_A * J[..., :, None] * J[..., None, :]
                           + 2 * (m_B / 4 * np.swapaxes(IpB, -1, -2) @ IpB + I_B * np.swapaxes(W, -1, -2) @ W),
                           axis=1)
    Jinv = np.linalg.inv(J)
    MJ = np.swapaxes(Jinv, -1, -2) @ MX
    return MJ @ Jinv, MJ


def inv_cond(A):
    """σ_min/σ_max of (N, 3, 3) matrices by numpy's SVD, NaN where A is not finite."""
    out = np.full(len(A), np.nan)
    ok = np.isfinite(A).all(axis=(1, 2))
    s = np.linalg.svd(A[ok], compute_uv=False)
    out[ok] = s[:, -1] / s[:, 0]
    return out


def local(p, x):
    """dict theta, J, M, inv_kJ, inv_kM, reachable at positions x (N, 3) (NaN where a leg does not reach)."""
    J = jacobian(p, x)
    M, MJ = mass_matrices(p, x)
    theta = ik(p, x)
    return {"theta": theta, "J": J, "M": M, "inv_kJ": inv_cond(J), "inv_kM": inv_cond(MJ),
            "reachable": np.isfinite(theta).all(axis=1)}
