"""Symbolic Hexa model in CasADi SX (docs/robots/hexa.md).

Every function takes the pose ``q = [x, y, z, rx, ry, rz]`` (m, rad; R = Rz(rz) Ry(ry) Rx(rx)) and the
design parameter vector ``p`` (:data:`hexa_sym.robots.hexa.design.PARAM_NAMES`: r_B, r_P, θ_P [rad], l1, l2, density,
link radius, platform thickness) as *inputs*, so one compiled library serves every design.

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

import functools
import math
from dataclasses import dataclass

import casadi as ca

from hexa_sym.robots.hexa.design import N_PARAMS
from hexa_sym.robots.hexa.options import ModelOptions, as_options

PAIR_DIRECTIONS_DEG = (0.0, 0.0, 120.0, 120.0, -120.0, -120.0)

#: Legs i, j (0-based) whose platform joints coincide at θ_P = 120° (pairs (2,3), (4,5), (6,1) 1-based).
COINCIDENT_PAIRS = ((1, 2), (3, 4), (5, 0))


def rotation_matrix(rx, ry, rz):
    """R = Rz(rz) Ry(ry) Rx(rx) (fixed-axis x, then y, then z) for CasADi or float inputs."""
    cx, sx, cy, sy, cz, sz = ca.cos(rx), ca.sin(rx), ca.cos(ry), ca.sin(ry), ca.cos(rz), ca.sin(rz)
    return ca.vertcat(
        ca.horzcat(cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx),
        ca.horzcat(sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx),
        ca.horzcat(-sy, cy * sx, cy * cx),
    )


def joint_angle_pattern(t):
    """t_i = [−t/2, t/2, 120°−t/2, 120°+t/2, −120°−t/2, −120°+t/2] (eqs. 7, 9), rad."""
    c = 2.0 * math.pi / 3.0
    return [-t / 2, t / 2, c - t / 2, c + t / 2, -c - t / 2, -c + t / 2]


def _skew(v):
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


@dataclass
class Expressions:
    """Symbolic expressions of one pose for one design (all CasADi SX)."""

    theta: ca.SX          # (6,) joint angles [rad]
    reach: ca.SX          # (6,) 1 − c²/(a²+b²): ≥ 0 where the leg reaches
    B: list               # base joints, each (3,)
    U: list               # universal joints
    P: list               # spherical (platform) joints
    dU: list              # ∂U_i/∂θ_i
    R: ca.SX
    rp: list              # R p_i
    J_X: ca.SX
    J_q: ca.SX            # (6,) diagonal
    J: ca.SX
    J_d: ca.SX
    cos_alpha1: ca.SX     # (6,) cos of the angle between rod U→P and the platform normal
    cos_alpha2: ca.SX     # (6,) cos of the angle between arm B→U and rod U→P
    mass: dict


#: Length of the precomputed design vector D of :func:`design_vector` (see :func:`unpack_design`).
N_DESIGN_VECTOR = 18 * 3 + 9


def design_geometry(p, options: ModelOptions) -> dict:
    """Everything that depends on the design only: joints, arm directions, masses (docs/robots/hexa.md).

    Returns a dict with lists ``B``, ``pp`` (platform joints in the platform frame), ``e`` (arm
    in-plane directions) of six (3,) expressions and scalars ``l1``, ``l2``, ``r_P``, ``m_P``,
    ``I_Pa`` (platform inertia about an in-plane axis), ``I_Pc`` (about its normal), ``IM``, ``m_r``,
    ``I_perp`` (rod, about a perpendicular axis).
    """
    r_B, r_P, th_P, l1, l2, rho, r_link, t_plat = (p[k] for k in range(N_PARAMS))
    ratio = r_P * ca.sin(th_P / 2) / r_B
    th_B = 2 * ca.asin(ca.fmin(ca.fmax(ratio, -1), 1))
    B, pp, e = [], [], []
    for tb, tp, psi_deg in zip(joint_angle_pattern(th_B), joint_angle_pattern(th_P), PAIR_DIRECTIONS_DEG):
        B.append(ca.vertcat(r_B * ca.cos(tb), r_B * ca.sin(tb), 0))
        pp.append(ca.vertcat(r_P * ca.cos(tp), r_P * ca.sin(tp), 0))
        if options.arm_planes == "pair":
            psi = math.radians(psi_deg)
            e.append(ca.vertcat(math.cos(psi), math.sin(psi), 0.0))
        else:
            e.append(ca.vertcat(ca.cos(tb), ca.sin(tb), 0))
    m_P = rho * math.pi * r_P ** 2 * t_plat
    m_a = rho * math.pi * r_link ** 2 * l1
    m_r = rho * math.pi * r_link ** 2 * l2
    return dict(B=B, pp=pp, e=e, l1=l1, l2=l2, r_P=r_P, m_P=m_P,
                I_Pa=m_P * (3 * r_P ** 2 + t_plat ** 2) / 12, I_Pc=m_P * r_P ** 2 / 2,
                IM=m_a * (3 * r_link ** 2 + l1 ** 2) / 12 + m_a * l1 ** 2 / 4,
                m_r=m_r, I_perp=m_r * (3 * r_link ** 2 + l2 ** 2) / 12, I_ax=m_r * r_link ** 2 / 2)


_SCALARS = ("l1", "l2", "r_P", "m_P", "I_Pa", "I_Pc", "IM", "m_r", "I_perp")
#: Index of l1 in D (the C loops read the base joints B_i = D[3i:3i+3] and l1 from D).
D_INDEX_L1 = 54 + _SCALARS.index("l1")


def design_vector(g: dict) -> ca.SX:
    """Pack :func:`design_geometry` into the vector D (length :data:`N_DESIGN_VECTOR`)."""
    return ca.vertcat(*g["B"], *g["pp"], *g["e"], *[g[k] for k in _SCALARS])


def unpack_design(D) -> dict:
    """Inverse of :func:`design_vector` (I_ax is not stored: it never enters M, see mass_matrix_fast)."""
    g = {"B": [D[3 * i:3 * i + 3] for i in range(6)], "pp": [D[18 + 3 * i:21 + 3 * i] for i in range(6)],
         "e": [D[36 + 3 * i:39 + 3 * i] for i in range(6)]}
    for k, name in enumerate(_SCALARS):
        g[name] = D[54 + k]
    return g


def pose_vector(q) -> ca.SX:
    """[x (3), R (9, column-major)] of the pose q = [x, y, z, rx, ry, rz]."""
    return ca.vertcat(q[0:3], ca.reshape(rotation_matrix(q[3], q[4], q[5]), 9, 1))


def kinematics_from(x, R, g: dict, options: ModelOptions) -> Expressions:
    """IK, Jacobians and joint-angle cosines (docs/robots/hexa.md) from pose (x, R) and design geometry g.

    cos θ_i and sin θ_i are formed algebraically from θ = φ + s·ψ with cos φ = a/ρ, sin φ = b/ρ,
    cos ψ = c/ρ, sin ψ = √(ρ² − c²)/ρ (ρ² = a² + b²), so no trigonometric function is evaluated for
    the Jacobians and the mass matrix; θ itself (atan2 + acos) is computed only where it is an output.
    """
    ez = ca.DM([0, 0, 1])
    s = options.sign
    l1, l2 = g["l1"], g["l2"]
    thetas, reach, U, P, dU, rp, rows_X, jq, cos1, cos2 = ([] for _ in range(10))
    Rz = R[:, 2]
    for i in range(6):
        Bi, e = g["B"][i], g["e"][i]
        Rp = R @ g["pp"][i]
        Pi = x + Rp
        d = Pi - Bi
        a = ca.dot(d, e)
        b = d[2]
        c = (ca.dot(d, d) + l1 ** 2 - l2 ** 2) / (2 * l1)
        rr = a ** 2 + b ** 2
        reach.append(1 - c ** 2 / rr)
        root = ca.sqrt(ca.fmax(rr - c ** 2, 0))
        cth = (a * c - s * b * root) / rr
        sth = (b * c + s * a * root) / rr
        thetas.append(ca.atan2(b, a) + s * ca.acos(ca.fmin(ca.fmax(c / ca.sqrt(rr), -1), 1)))
        Ui = Bi + l1 * (cth * e + sth * ez)
        dUi = l1 * (-sth * e + cth * ez)
        lam = Pi - Ui
        rows_X.append(ca.horzcat(lam.T, ca.cross(Rp, lam).T))
        jq.append(ca.dot(lam, dUi))
        nrod = lam / ca.norm_2(lam)
        cos1.append(ca.dot(nrod, Rz))
        cos2.append(ca.dot(Ui - Bi, nrod) / l1)
        U.append(Ui); P.append(Pi); dU.append(dUi); rp.append(Rp)
    J_X = ca.vertcat(*rows_X)
    J_q = ca.vertcat(*jq)
    J = ca.vertcat(*[rows_X[i] / jq[i] for i in range(6)])
    J_d = ca.horzcat(J[:, 0:3], J[:, 3:6] / g["r_P"])
    # platform inertia diag(a, a, c) in the world frame: R I Rᵀ = a I + (c − a) (R e_z)(R e_z)ᵀ
    nz = Rz if options.inertia_frame == "RIRt" else R[2, :].T    # Rᵀ I R uses the third row of R
    I_world = g["I_Pa"] * ca.SX.eye(3) + (g["I_Pc"] - g["I_Pa"]) * (nz @ nz.T)
    mass = dict(m_P=g["m_P"], I_world=I_world, IM=g["IM"], m_r=g["m_r"], I_perp=g["I_perp"],
                I_ax=g.get("I_ax", 0), l1=l1, l2=l2, r_P=g["r_P"])
    return Expressions(ca.vertcat(*thetas), ca.vertcat(*reach), g["B"], U, P, dU, R, rp, J_X, J_q, J,
                       J_d, ca.vertcat(*cos1), ca.vertcat(*cos2), mass)


def _kinematics_core(x, R, g: dict, options: ModelOptions) -> Expressions:
    """:func:`kinematics_from` with fewer operations, for the batch core (same quantities).

    Uses what the design geometry guarantees: B_i, p_i and the arm directions e_i lie in their planes
    (z components structurally 0, so D's z entries are not read) and |e_i| = 1. Then
    L_i·∂U_i = l1 (cos θ_i b − sin θ_i a) = −s l1 √(a² + b² − c²) exactly (the IK root), one
    reciprocal square root per rod serves both cosines, and (U_i − B_i)·L_i / l1 =
    cos θ_i (e_i·L_i) + sin θ_i L_iz.
    """
    s = options.sign
    l1, l2 = g["l1"], g["l2"]
    k1 = l1 * l1 - l2 * l2
    i2l1 = _recip(2 * l1)
    il1 = 2 * i2l1
    isl1 = _recip(-s * l1)               # 1/(−s l1)
    irP = _recip(g["r_P"])
    thetas, reach, U, P, dU, rp, rows_X, rows_J, rows_Jd, jq, cos1, cos2 = ([] for _ in range(12))
    Rz = R[:, 2]
    for i in range(6):
        Bx, By = g["B"][i][0], g["B"][i][1]
        ex, ey = g["e"][i][0], g["e"][i][1]
        Rp = R[:, 0] * g["pp"][i][0] + R[:, 1] * g["pp"][i][1]
        Pi = x + Rp
        dx, dy, b = Pi[0] - Bx, Pi[1] - By, Pi[2]
        a = dx * ex + dy * ey
        c = (dx * dx + dy * dy + b * b + k1) * i2l1
        rr = a * a + b * b
        q = l1 / rr
        c2 = c * c
        disc = rr - c2
        reach.append(disc * (q * il1))   # (a² + b² − c²)/(a² + b²) = 1 − c²/(a² + b²)
        root = ca.sqrt(ca.fmax(disc, 0))
        ac, bc, ar, br = a * c, b * c, a * root, b * root
        # l1 cos θ, l1 sin θ with cos θ = (a c − s b root)/rr, sin θ = (b c + s a root)/rr
        l1c = ((ac + br) if s < 0 else (ac - br)) * q
        l1s = ((bc - ar) if s < 0 else (bc + ar)) * q
        thetas.append(ca.atan2(b, a) + s * ca.acos(ca.fmin(ca.fmax(c / ca.sqrt(rr), -1), 1)))
        Ui = ca.vertcat(Bx + l1c * ex, By + l1c * ey, l1s)
        dUi = ca.vertcat(-l1s * ex, -l1s * ey, l1c)
        lam = Pi - Ui
        rxl = ca.cross(Rp, lam)
        ij = isl1 / root                 # 1/J_q, J_q = L·∂U = −s l1 root
        lj = lam * ij
        rows_X.append(ca.horzcat(lam.T, rxl.T))
        rows_J.append(ca.horzcat(lj.T, (rxl * ij).T))
        rows_Jd.append(ca.horzcat(lj.T, (rxl * (ij * irP)).T))
        jq.append(-s * l1 * root)
        iL = _recip(ca.sqrt(ca.dot(lam, lam)))
        cos1.append(ca.dot(lam, Rz) * iL)
        cos2.append((l1c * (ex * lam[0] + ey * lam[1]) + l1s * lam[2]) * (iL * il1))
        U.append(Ui); P.append(Pi); dU.append(dUi); rp.append(Rp)
    nz = Rz if options.inertia_frame == "RIRt" else R[2, :].T
    I_world = g["I_Pa"] * ca.SX.eye(3) + (g["I_Pc"] - g["I_Pa"]) * (nz @ nz.T)
    mass = dict(m_P=g["m_P"], I_world=I_world, IM=g["IM"], m_r=g["m_r"], I_perp=g["I_perp"],
                I_ax=g.get("I_ax", 0), l1=l1, l2=l2, r_P=g["r_P"])
    return Expressions(ca.vertcat(*thetas), ca.vertcat(*reach), g["B"], U, P, dU, R, rp, ca.vertcat(*rows_X),
                       ca.vertcat(*jq), ca.vertcat(*rows_J), ca.vertcat(*rows_Jd), ca.vertcat(*cos1),
                       ca.vertcat(*cos2), mass)


def kinematics(q, p, options: ModelOptions) -> Expressions:
    """IK, Jacobians and joint-angle cosines (docs/robots/hexa.md) as SX expressions of ``q`` and ``p``."""
    R = rotation_matrix(q[3], q[4], q[5])
    return kinematics_from(q[0:3], R, design_geometry(p, options), options)


def mass_matrix_direct(e: Expressions) -> ca.SX:
    """M = M_P + M_a + Σ M_ri body by body as docs/robots/hexa.md#mass-model writes it (6×6 SX)."""
    m = e.mass
    G = ca.solve(e.J_X, ca.diag(e.J_q))  # J⁻¹ = J_X⁻¹ diag(J_q)
    Gv, Gw = G[0:3, :], G[3:6, :]
    M = m["m_P"] * Gv.T @ Gv + Gw.T @ m["I_world"] @ Gw + m["IM"] * ca.SX.eye(6)
    for i in range(6):
        GU = ca.SX(3, 6)
        GU[:, i] = e.dU[i]
        GP = Gv - _skew(e.rp[i]) @ Gw
        L = e.P[i] - e.U[i]
        LL = ca.dot(L, L)
        n = L / ca.sqrt(LL)
        Gvr = (GU + GP) / 2
        Gwr = _skew(L) @ (GP - GU) / LL
        Ir = m["I_perp"] * (ca.SX.eye(3) - n @ n.T) + m["I_ax"] * (n @ n.T)
        M = M + m["m_r"] * Gvr.T @ Gvr + Gwr.T @ Ir @ Gwr
    return M


def _sym_from_upper(up: dict, n: int) -> ca.SX:
    """Dense symmetric n×n SX from its upper-triangle entries ``up[(r, c)]`` (r ≤ c; missing = 0)."""
    rows = [[up.get((min(r, c), max(r, c)), 0) for c in range(n)] for r in range(n)]
    return ca.vertcat(*[ca.horzcat(*row) for row in rows])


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
    return _sym_from_upper(up, 6), ca.vertcat(*rows_C), ca.vertcat(*D)


def _recip(y):
    """1/y as a node that products keep as a product (CasADi rewrites x·(1/y) into the slower x/y)."""
    return 0.5 * (2 / y)


def _qr_solve(A: ca.SX, B: ca.SX) -> ca.SX:
    """A⁻¹ B for a square dense A by Householder QR without pivoting (backward stable, no branches).

    Reflector k maps column k of the active block to R_kk e_k with R_kk = −sign(a_kk)‖·‖ (``copysign``
    picks the sign that avoids cancellation). It is applied as x ← x + τ' (v̂ᵀx) v̂ with v̂ = −v,
    v = [1, tail/v_0] (v_0 = a_kk − R_kk), τ' = −τ = v_0/R_kk. Then back-substitution with R; each
    1/R_kk is formed once and multiplied.
    """
    n, nb = A.shape[0], B.shape[1]
    a = [[A[r, c] for c in range(n)] for r in range(n)]
    b = [[B[r, c] for c in range(nb)] for r in range(n)]
    iR = []
    for k in range(n - 1):
        x0 = a[k][k]
        tail = [a[r][k] for r in range(k + 1, n)]
        sig = tail[0] * tail[0]
        for t in tail[1:]:
            sig = sig + t * t
        cs = ca.copysign(ca.sqrt(x0 * x0 + sig), x0)     # R_kk = −cs
        v0 = x0 + cs                                      # |v0| = |x0| + ‖x‖: no cancellation
        iR.append(-1 / cs)                                # 1/R_kk
        niv0 = -1 / v0
        vh = [t * niv0 for t in tail]                     # v̂ = −v, v̂_0 = −1
        taup = v0 * iR[k]                                 # τ' = −(‖x‖ + |x0|)/‖x‖
        for mat, cols in ((a, range(k + 1, n)), (b, range(nb))):
            for c in cols:
                s = vh[0] * mat[k + 1][c]
                for r in range(k + 2, n):
                    s = s + vh[r - k - 1] * mat[r][c]
                s = (s - mat[k][c]) * taup
                mat[k][c] = mat[k][c] - s
                for r in range(k + 1, n):
                    mat[r][c] = mat[r][c] + s * vh[r - k - 1]
    iR.append(_recip(a[n - 1][n - 1]))
    X = [[None] * nb for _ in range(n)]
    for c in range(nb):
        for k in reversed(range(n)):
            s = b[k][c]
            for j in range(k + 1, n):
                s = s - a[k][j] * X[j][c]
            X[k][c] = s * iR[k]
    return ca.vertcat(*[ca.horzcat(*row) for row in X])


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
    M0[3:6, 3:6] = _sym_from_upper({(k, c): m["I_world"][k, c] + c3 * (n[k] * n[c] + (1 if k == c else 0))
                                    for k in range(3) for c in range(k, 3)}, 3)
    # γ W + κ J = V + (κ/2) J with V = γ W + (κ/2) J, and J⁻ᵀ (κ/2) Jᵀ J = (κ/2) J, so
    # M J = J⁻ᵀ (M_0 + Vᵀ J) + V; row i of V is [v_i; r_i × v_i], v_i = γ ∂U_i + (κ/2) L_i / J_qi.
    hk = kappa / 2
    V = []
    for i in range(6):
        v = gamma * e.dU[i] + hk * e.J[i, 0:3].T
        V.append(ca.horzcat(v.T, ca.cross(e.rp[i], v).T))
    V = ca.vertcat(*V)
    MJ = _qr_solve(e.J.T, M0 + V.T @ e.J) + V
    if not with_M:
        return None, MJ
    G = ca.solve(e.J_X, ca.diag(e.J_q))
    M = MJ @ G
    return M, MJ


LOCAL_OUTPUTS = ("theta", "reach", "J_X_T", "J_T", "J_q", "J_d_T", "M", "MJ_T", "cos_alpha1", "cos_alpha2")


def local_function(e: Expressions, X: ca.SX, D: ca.SX) -> ca.Function:
    """``hexa_local`` (X[12], D[63]): the full-matrix local outputs of one pose, for the batch C loop.

    Outputs :data:`LOCAL_OUTPUTS`: theta, reach (6); J_Xᵀ, Jᵀ (6×6); J_q (6); J_dᵀ, M, (M J)ᵀ (6×6);
    cos_alpha1, cos_alpha2 (6). The 6×6 outputs are transposed so that CasADi's column-major layout
    is the row-major (C / numpy) layout of J_X, J, J_d, M J: ``hexa_eval_local`` hands CasADi pointers
    straight into the caller's arrays. M follows from M J = MJ as Mᵀ = J⁻ᵀ (M J)ᵀ, one more solve with
    Jᵀ whose Householder factorisation CSE shares with the solve inside M J; M is symmetric, and the
    result is symmetrised, (M + Mᵀ)/2, so that it is exactly.
    """
    _, MJ = mass_matrix_fast(e, with_M=False)
    Mt = _qr_solve(e.J.T, MJ.T)              # Jᵀ Mᵀ = (M J)ᵀ, so this is Mᵀ = M
    M = _sym_from_upper({(r, c): 0.5 * (Mt[r, c] + Mt[c, r]) if r != c else Mt[r, r]
                         for r in range(6) for c in range(r, 6)}, 6)
    outs = [e.theta, e.reach, e.J_X.T, e.J.T, e.J_q, e.J_d.T, M, MJ.T, e.cos_alpha1, e.cos_alpha2]
    return ca.Function("hexa_local", [X, D], outs, ["X", "D"], list(LOCAL_OUTPUTS), {"cse": True})


@functools.lru_cache(maxsize=None)
def functions(options: ModelOptions | None = None) -> dict[str, ca.Function]:
    """Build (once per options) the CasADi functions of the model.

    Returns
    -------
    dict of casadi.Function. ``full`` and ``full_fast`` take ``(q[6], p[8])``:

    ``full``
        theta (6), reach (6), J_X, J (6×6), J_q (6), J_d, M, MJ (6×6), cos_alpha1, cos_alpha2 (6),
        U, P (3×6, columns are legs). M by the direct construction.
    ``full_fast``
        the same with M, MJ from the Cartesian-first construction.
    ``design`` (p[8] → D[63]) and ``pose`` (q[6] → X[12] = [x; vec(R)])
        the design-only and pose-only geometry, evaluated once per design and once per pose;
    ``core`` (X[12], D[63])
        what the batch evaluator needs per (design, pose): J_d, MJ (6×6), reach, cos_alpha1,
        cos_alpha2 (6), U, P (3×6). No trigonometric function is left in it.
    ``local`` (X[12], D[63])
        every matrix of :func:`hexa_sym.local_indices` from the same reduced-operation expressions as
        ``core`` (see :func:`local_function`).
    """
    options = as_options(options)
    q = ca.SX.sym("q", 6)
    p = ca.SX.sym("p", N_PARAMS)
    e = kinematics(q, p, options)
    U = ca.horzcat(*e.U)
    P = ca.horzcat(*e.P)
    M_direct = mass_matrix_direct(e)
    M_fast, MJ_fast = mass_matrix_fast(e)
    names_in = ["q", "p"]
    common = [e.theta, e.reach, e.J_X, e.J, e.J_q, e.J_d]
    names = ["theta", "reach", "J_X", "J", "J_q", "J_d", "M", "MJ", "cos_alpha1", "cos_alpha2", "U", "P"]
    full = ca.Function("hexa_full", [q, p], common + [M_direct, M_direct @ e.J, e.cos_alpha1, e.cos_alpha2, U, P],
                       names_in, names, {"cse": True})
    full_fast = ca.Function("hexa_full_fast", [q, p], common + [M_fast, MJ_fast, e.cos_alpha1, e.cos_alpha2, U, P],
                            names_in, names, {"cse": True})
    # the batch evaluator's split: design and pose geometry once, then a trig-free core per (design, pose)
    D = ca.SX.sym("D", N_DESIGN_VECTOR)
    X = ca.SX.sym("X", 12)
    eD = _kinematics_core(X[0:3], ca.reshape(X[3:12], 3, 3), unpack_design(D), options)
    _, MJ_D = mass_matrix_fast(eD, with_M=False)
    core = ca.Function("hexa_core", [X, D], [eD.J_d, MJ_D, eD.reach, eD.cos_alpha1, eD.cos_alpha2,
                                             ca.horzcat(*eD.U), ca.horzcat(*eD.P)],
                       ["X", "D"], ["J_d", "MJ", "reach", "cos_alpha1", "cos_alpha2", "U", "P"], {"cse": True})
    local = local_function(eD, X, D)
    design = ca.Function("hexa_design", [p], [design_vector(design_geometry(p, options))], ["p"], ["D"],
                         {"cse": True})
    pose = ca.Function("hexa_pose", [q], [pose_vector(q)], ["q"], ["X"], {"cse": True})
    return {"full": full, "full_fast": full_fast, "core": core, "local": local, "design": design, "pose": pose}
