"""The Hexa's joint-space mass matrix from the kinetic energy, as CasADi SX expressions.

Two mass-matrix constructions are built:

* ``direct``: body by body exactly as docs/robots/hexa.md#mass-model writes it (platform, arms, rods,
  through G = J⁻¹);
* ``fast``: the same kinetic energy collected in Cartesian coordinates first,
  ``M = Gᵀ M_X G + C G + Gᵀ Cᵀ + D`` with M_X the Cartesian block (platform plus every rod's
  Cartesian part), D diagonal (arms plus the joint part of each rod) and C one row per rod (the rod's
  cross term); and ``M J = Gᵀ (M_X + Cᵀ J) + C + D J`` needs a single solve with Jᵀ. In that product
  the rods' stretching terms cancel, which leaves the short form of :func:`mass_matrix_fast`.
  Derivation: with A_i = [I₃, −[R p_i ×]] (so v_Pi = A_i Ẋ), v_ri = ½ (A_i Ẋ + ∂U_i θ̇_i) and
  ω_ri = [L_i ×] (A_i Ẋ − ∂U_i θ̇_i)/|L_i|², and because [L×]ᵀ I_r [L×] = I_⊥ (|L|² I − L Lᵀ),
  2 T_ri = ẊᵀA_iᵀ S_i A_i Ẋ + 2 θ̇_i ∂U_iᵀ K⁻_i A_i Ẋ + θ̇_i² ∂U_iᵀ S_i ∂U_i with
  S_i = m_r/4 I + K_i, K⁻_i = m_r/4 I − K_i, K_i = I_⊥ (I − n_i n_iᵀ)/|L_i|².
  Tests prove both constructions equal each other and the kinetic energy computed body by body.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from hexa_sym.robots.hexa.sx_ops import qr_solve, skew, sym_from_upper

if TYPE_CHECKING:
    from hexa_sym.robots.hexa.model import Expressions


def mass_matrix_direct(e: Expressions) -> ca.SX:
    """M = M_P + M_a + Σ M_ri body by body as docs/robots/hexa.md#mass-model writes it (6×6 SX)."""
    m = e.mass
    G = ca.solve(e.J_X, ca.diag(e.J_q))  # J⁻¹ = J_X⁻¹ diag(J_q)
    Gv, Gw = G[0:3, :], G[3:6, :]
    M = m["m_P"] * Gv.T @ Gv + Gw.T @ m["I_world"] @ Gw + m["IM"] * ca.SX.eye(6)
    for i in range(6):
        GU = ca.SX(3, 6)
        GU[:, i] = e.dU[i]
        GP = Gv - skew(e.rp[i]) @ Gw
        L = e.P[i] - e.U[i]
        LL = ca.dot(L, L)
        n = L / ca.sqrt(LL)
        Gvr = (GU + GP) / 2
        Gwr = skew(L) @ (GP - GU) / LL
        Ir = m["I_perp"] * (ca.SX.eye(3) - n @ n.T) + m["I_ax"] * (n @ n.T)
        M = M + m["m_r"] * Gvr.T @ Gvr + Gwr.T @ Ir @ Gwr
    return M


def cartesian_split(e: Expressions):
    """(M_X, C, D) of the Cartesian-first construction (see module docstring).

    Built from the rank structure of each rod: with α_i = m_r/4 + I_⊥/|L_i|², β_i = I_⊥/|L_i|⁴,
    S_i = α_i I − β_i L_i L_iᵀ, and A_iᵀ L_i = h_i (row i of J_X), so
    Σ A_iᵀ S_i A_i = Σ α_i A_iᵀ A_i − J_Xᵀ diag(β) J_X (symmetric, upper triangle built once);
    c_i = [v_i; r_i × v_i] with v_i = (m_r/4 − I_⊥/|L_i|²) ∂U_i + β_i (L_i·∂U_i) L_i;
    D_i = IM + α_i |∂U_i|² − β_i (L_i·∂U_i)².
    """
    m = e.mass
    q4 = m["m_r"] / 4
    up = {}

    def add(r, c, v):
        up[(r, c)] = up[(r, c)] + v if (r, c) in up else v

    for k in range(3):
        add(k, k, m["m_P"])
    for r in range(3):
        for c in range(r, 3):
            add(3 + r, 3 + c, m["I_world"][r, c])
    rows_C, D = [], []
    for i in range(6):
        L = e.J_X[i, 0:3].T
        h = [e.J_X[i, k] for k in range(6)]
        r_, u = e.rp[i], e.dU[i]
        LL = ca.dot(L, L)
        iLL = 1 / LL
        a_i = q4 + m["I_perp"] * iLL
        b_i = m["I_perp"] * iLL * iLL
        ar = a_i * r_
        # α A_iᵀ A_i = α [[I, −[r×]], [[r×], |r|² I − r rᵀ]]
        for k in range(3):
            add(k, k, a_i)
        add(0, 4, -ar[2]); add(0, 5, ar[1]); add(1, 5, -ar[0])
        add(1, 3, ar[2]); add(2, 3, -ar[1]); add(2, 4, ar[0])
        arr = ca.dot(ar, r_)
        for k in range(3):
            for c in range(k, 3):
                add(3 + k, 3 + c, (arr - ar[k] * r_[k]) if c == k else -ar[k] * r_[c])
        bh = [b_i * hk for hk in h]
        for k in range(6):
            for c in range(k, 6):
                add(k, c, -bh[k] * h[c])
        jq = e.J_q[i]
        v = (q4 - m["I_perp"] * iLL) * u + (b_i * jq) * L
        rows_C.append(ca.vertcat(v, ca.cross(r_, v)).T)
        D.append(m["IM"] + a_i * ca.dot(u, u) - b_i * jq * jq)
    return sym_from_upper(up, 6), ca.vertcat(*rows_C), ca.vertcat(*D)


def mass_matrix_fast(e: Expressions, with_M: bool = True) -> tuple[ca.SX | None, ca.SX]:
    """(M, M·J) by the Cartesian-first construction, one solve with Jᵀ (M only if ``with_M``).

    Substituting S_i = α I − β L Lᵀ, K⁻_i = γ I + β L Lᵀ (γ = m_r/4 − I_⊥/|L|²) and J = diag(1/J_q) J_X
    into M J = Gᵀ (M_X + Cᵀ J) + C + D J, every β term cancels (they are the rod's stretching rate
    L·(v_P − v_U) = 0), leaving

        M J = J⁻ᵀ (M_0 + γ Wᵀ J) + γ W + κ J,

    with W the rows w_i = [∂U_i; r_i × ∂U_i], κ = IM + α |∂U_i|², and
    M_0 = [[(m_P + Σα) I, −[Σ α r_i ×]], [[Σ α r_i ×], I_world + Σ α (|r_i|² I − r_i r_iᵀ)]].
    At an IK solution |L_i| = l2 and |∂U_i| = l1, so α, γ and κ are design constants (this holds at
    every reachable pose; elsewhere M is meaningless anyway), and the joint pattern makes M_0 block
    diagonal (below). Splitting κ J in halves gives the form used:
    M J = J⁻ᵀ (M_0 + Vᵀ J) + V, V = γ W + (κ/2) J. The solve is :func:`_qr_solve` on Jᵀ.
    ``with_M`` adds M = (M J) J⁻¹ (for ``full_fast``; the batch core never needs it).
    """
    m = e.mass
    q4 = m["m_r"] / 4
    iLL = 1 / (m["l2"] * m["l2"])
    alpha = q4 + m["I_perp"] * iLL
    gamma = q4 - m["I_perp"] * iLL
    kappa = m["IM"] + alpha * m["l1"] * m["l1"]
    # M_0: Σ α A_iᵀ A_i = α [[6 I, −[Σ r_i ×]], [[Σ r_i ×], Σ (|r_i|² I − r_i r_iᵀ)]]. The joint pattern
    # (eq. 9: angles ±θ_P/2, 120° ± θ_P/2, −120° ± θ_P/2 on the circle r_P) has Σ p_i = 0 and
    # Σ p_i p_iᵀ = 3 r_P² diag(1, 1, 0), so with n = R e_z: Σ (|r|² I − r rᵀ) = 3 r_P² (I + n nᵀ).
    n = e.R[:, 2]
    c3 = 3 * alpha * m["r_P"] * m["r_P"]
    M0 = ca.SX(6, 6)
    M0[0:3, 0:3] = (m["m_P"] + 6 * alpha) * ca.SX.eye(3)
    M0[3:6, 3:6] = sym_from_upper({(k, c): m["I_world"][k, c] + c3 * (n[k] * n[c] + (1 if k == c else 0))
                                    for k in range(3) for c in range(k, 3)}, 3)
    # γ W + κ J = V + (κ/2) J with V = γ W + (κ/2) J, and J⁻ᵀ (κ/2) Jᵀ J = (κ/2) J, so
    # M J = J⁻ᵀ (M_0 + Vᵀ J) + V; row i of V is [v_i; r_i × v_i], v_i = γ ∂U_i + (κ/2) L_i / J_qi.
    hk = kappa / 2
    V = []
    for i in range(6):
        v = gamma * e.dU[i] + hk * e.J[i, 0:3].T
        V.append(ca.horzcat(v.T, ca.cross(e.rp[i], v).T))
    V = ca.vertcat(*V)
    MJ = qr_solve(e.J.T, M0 + V.T @ e.J) + V
    if not with_M:
        return None, MJ
    G = ca.solve(e.J_X, ca.diag(e.J_q))
    M = MJ @ G
    return M, MJ
