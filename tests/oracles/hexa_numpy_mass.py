"""The Hexa's joint-space mass matrix in plain numpy, body by body and regrouped in Cartesian space.

Part of the independent numpy path of :mod:`oracles.hexa_numpy` (no CasADi): the masses
and inertias of the platform, arms and rods (docs/robots/hexa.md#mass-model) and the two assemblies of
M that :func:`~oracles.hexa_numpy.numpy_local` chooses between.
"""
from __future__ import annotations

import numpy as np

_EYE6 = np.eye(6)

__all__ = ["cross", "mass_properties", "platform_inertia_world", "mass_direct", "mass_cartesian"]


def cross(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """Cross product along ``axis`` with broadcasting (faster than ``np.cross`` on small stacks)."""
    a = np.moveaxis(a, axis, 0)
    b = np.moveaxis(b, axis, 0)
    c = np.stack([a[1] * b[2] - a[2] * b[1],
                  a[2] * b[0] - a[0] * b[2],
                  a[0] * b[1] - a[1] * b[0]])
    return np.moveaxis(c, 0, axis)


def mass_properties(Pm: np.ndarray) -> dict:
    """Masses [kg] and inertias [kg m²] of docs/robots/hexa.md#mass-model, each of shape (n,)."""
    r_P, l1, l2, rho, r_link, t_pl = (Pm[:, k] for k in (1, 3, 4, 5, 6, 7))
    area = np.pi * r_link ** 2
    m_P = rho * np.pi * r_P ** 2 * t_pl
    m_a = rho * area * l1
    m_r = rho * area * l2
    return {"m_P": m_P, "I_P_perp": m_P * (3.0 * r_P ** 2 + t_pl ** 2) / 12.0, "I_P_ax": m_P * r_P ** 2 / 2.0,
            "IM": m_a * (3.0 * r_link ** 2 + l1 ** 2) / 12.0 + m_a * l1 ** 2 / 4.0,   # eq. 32
            "m_r": m_r, "I_r_perp": m_r * (3.0 * r_link ** 2 + l2 ** 2) / 12.0}


def platform_inertia_world(mass: dict, R: np.ndarray, inertia_frame: str) -> np.ndarray:
    """R I Rᵀ (or the literal Rᵀ I R), shape (n, N, 3, 3)."""
    I_b = np.stack([mass["I_P_perp"], mass["I_P_perp"], mass["I_P_ax"]], axis=-1)[:, None, None, :]  # (n,1,1,3)
    Rt = np.swapaxes(R, -1, -2)
    if inertia_frame == "RIRt":
        return (R * I_b) @ Rt
    return (Rt * I_b) @ R


def mass_direct(mass: dict, g: dict, lam: np.ndarray, J_inv: np.ndarray, inertia_frame: str) -> np.ndarray:
    """M assembled body by body exactly as docs/robots/hexa.md#mass-model writes it, (n, N, 6, 6).

    Stacks per pose the weighted velocity maps of the platform and the six rods into Q (42 × 6) so that
    M = Qᵀ Q + IM·I₆ reproduces Σ m G_vᵀ G_v + G_ωᵀ I G_ω term by term. The eq.-39 rod angular velocity
    is perpendicular to the rod, so the axial rod inertia drops out: G_ωrᵀ I_r G_ωr = I_⊥ G_ωrᵀ G_ωr.
    """
    n, N = lam.shape[:2]
    G_v = J_inv[..., :3, :]                                        # v = G_v θ̇, (n, N, 3, 6)
    G_w = J_inv[..., 3:, :]                                        # ω = G_ω θ̇
    col = (slice(None), None, None, None)
    sqrt_I_P = np.sqrt(np.stack([mass["I_P_perp"], mass["I_P_perp"], mass["I_P_ax"]], axis=-1))[:, None, :, None]
    R = g["R"]
    # G_ωᵀ R I Rᵀ G_ω = ‖√I Rᵀ G_ω‖²  (literal form Rᵀ I R: ‖√I R G_ω‖²)
    frame = np.swapaxes(R, -1, -2) if inertia_frame == "RIRt" else R
    Q_Pw = sqrt_I_P * (frame @ G_w)
    Q_Pv = np.sqrt(mass["m_P"])[col] * G_v
    # Rods: v_Pi = v + ω × (R p_i) = G_v θ̇ − (R p_i) × (G_ω θ̇);  v_Ui = ∂U_i/∂θ_i θ̇_i.
    G_vP = G_v[..., None, :, :] - cross(g["Rp"][..., :, :, None], G_w[..., None, :, :], axis=-2)  # (n,N,6,3,6)
    G_vU = g["dU"][..., :, :, None] * _EYE6[:, None, :]            # only column i of leg i
    G_vr = 0.5 * (G_vP + G_vU)                                     # eq. 34
    L2 = np.einsum("...k,...k->...", lam, lam)[..., None, None]    # |L_i|², (n, N, 6, 1, 1)
    G_wr = cross(lam[..., :, :, None], G_vP - G_vU, axis=-2) / L2  # eq. 39
    Q_rv = np.sqrt(mass["m_r"])[col + (None,)] * G_vr
    Q_rw = np.sqrt(mass["I_r_perp"])[col + (None,)] * G_wr
    Q = np.concatenate([Q_Pv, Q_Pw, Q_rv.reshape(n, N, 18, 6), Q_rw.reshape(n, N, 18, 6)], axis=-2)
    M = np.swapaxes(Q, -1, -2) @ Q
    M += mass["IM"][col] * _EYE6
    return M


def mass_cartesian(mass: dict, g: dict, lam: np.ndarray, J_q: np.ndarray, J_X_inv: np.ndarray, inertia_frame: str) -> np.ndarray:
    """The same M as :func:`mass_direct`, regrouped in Cartesian space (algebraically identical).

    Per rod, with r = R p_i, L = λ_i, v_P = A Ẋ, A = [I, −[r×]], k = I_⊥/|L|⁴ and using
    (L×a)·(L×b) = |L|² a·b − (L·a)(L·b), twice the rod energy is
    vₚᵀ(β I − k L Lᵀ)vₚ + 2θ̇ g·vₚ + D θ̇² with β = m_r/4 + k|L|². The L Lᵀ part sums to
    −J_Xᵀ diag(k) J_X, which J⁻¹ = J_X⁻¹ J_q turns into the diagonal −k J_q², and likewise for the cross
    term, leaving

        M = J_q J_X⁻ᵀ M_X J_X⁻¹ J_q + diag(IM + β |∂U/∂θ|²) + S + Sᵀ,   S = diag(γ) A_U J_X⁻¹ J_q,

    with M_X = blockdiag(m_P I, I_world) + Σ β A_iᵀ A_i (closed form), γ = m_r/4 − k|L|² and the rows of
    A_U being [∂U_i/∂θ_iᵀ, (r_i × ∂U_i/∂θ_i)ᵀ].
    """
    col = (slice(None), None, None)
    r = g["Rp"]                                                    # (n, N, 6, 3)
    dU = g["dU"]
    L2 = np.einsum("...k,...k->...", lam, lam)                     # (n, N, 6)
    kL2 = mass["I_r_perp"][col] / L2                               # k |L|²
    beta = 0.25 * mass["m_r"][col] + kL2
    gamma = 0.25 * mass["m_r"][col] - kL2
    # M_X: platform + Σ β A_iᵀ A_i, with A_iᵀ A_i = [[I, −[r×]], [[r×], |r|² I − r rᵀ]]
    sb = beta.sum(axis=-1)
    s = np.einsum("...i,...ik->...k", beta, r)
    rr = np.einsum("...i,...ij,...ik->...jk", beta, r, r)
    br2 = np.einsum("...i,...ik,...ik->...", beta, r, r)
    MX = np.zeros(lam.shape[:2] + (6, 6))
    d3 = np.arange(3)
    MX[..., d3, d3] = (mass["m_P"][:, None] + sb)[..., None]
    MX[..., 3:, 3:] = platform_inertia_world(mass, g["R"], inertia_frame) - rr
    MX[..., d3 + 3, d3 + 3] += br2[..., None]
    sx = np.zeros(lam.shape[:2] + (3, 3))
    sx[..., 0, 1], sx[..., 0, 2], sx[..., 1, 2] = -s[..., 2], s[..., 1], -s[..., 0]
    sx[..., 1, 0], sx[..., 2, 0], sx[..., 2, 1] = s[..., 2], -s[..., 1], s[..., 0]
    MX[..., :3, 3:] = -sx
    MX[..., 3:, :3] = sx
    Jinv = J_X_inv * J_q[..., None, :]                             # J⁻¹ = J_X⁻¹ J_q
    A_U = np.concatenate([dU, cross(r, dU)], axis=-1)             # (n, N, 6, 6)
    S = gamma[..., :, None] * (A_U @ Jinv)
    M = np.swapaxes(Jinv, -1, -2) @ MX @ Jinv + S + np.swapaxes(S, -1, -2)
    M[..., np.arange(6), np.arange(6)] += mass["IM"][:, None, None] + beta * np.einsum("...k,...k->...", dU, dU)
    return M
