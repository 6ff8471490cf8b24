"""Symbolic Hexa model in CasADi SX (docs/robots/hexa.md).

Every function takes the pose ``q = [x, y, z, rx, ry, rz]`` (m, rad; R = Rz(rz) Ry(ry) Rx(rx)) and the
design parameter vector ``p`` (:data:`hexa_sym.robots.hexa.design.PARAM_NAMES`: r_B, r_P, θ_P [rad], l1, l2, density,
link radius, platform thickness) as *inputs*, so one compiled library serves every design.

The joint-space mass matrix is built in :mod:`hexa_sym.robots.hexa.mass`.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca

from hexa_sym.robots.hexa.design import N_PARAMS
from hexa_sym.robots.hexa.mass import mass_matrix_direct, mass_matrix_fast
from hexa_sym.robots.hexa.options import ModelOptions, as_options
from hexa_sym.robots.hexa.sx_ops import qr_solve, recip, sym_from_upper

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
    ``I_Pa`` (platform inertia about an in-plane axis), ``I_Pc`` (about its normal), ``m_a`` (arm mass),
    ``IM`` (arm, about its revolute axis), ``m_r``, ``I_perp`` (rod, about a perpendicular axis through its
    centre), ``I_ax`` (rod, about its own axis).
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
    return dict(B=B, pp=pp, e=e, l1=l1, l2=l2, r_P=r_P, m_P=m_P, m_a=m_a,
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
    i2l1 = recip(2 * l1)
    il1 = 2 * i2l1
    isl1 = recip(-s * l1)               # 1/(−s l1)
    irP = recip(g["r_P"])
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
        iL = recip(ca.sqrt(ca.dot(lam, lam)))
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
    Mt = qr_solve(e.J.T, MJ.T)              # Jᵀ Mᵀ = (M J)ᵀ, so this is Mᵀ = M
    M = sym_from_upper({(r, c): 0.5 * (Mt[r, c] + Mt[c, r]) if r != c else Mt[r, r]
                         for r in range(6) for c in range(r, 6)}, 6)
    outs = [e.theta, e.reach, e.J_X.T, e.J.T, e.J_q, e.J_d.T, M, MJ.T, e.cos_alpha1, e.cos_alpha2]
    return ca.Function("hexa_local", [X, D], outs, ["X", "D"], list(LOCAL_OUTPUTS), {"cse": True})


@functools.lru_cache(maxsize=None)
def functions(options: ModelOptions | None = None) -> dict[str, ca.Function]:
    """Build (once per options) the CasADi functions of the model.

    Returns
    -------
    dict of casadi.Function
        Keyed by name; ``full`` and ``full_fast`` take ``(q[6], p[8])``.

        - ``full``: theta (6), reach (6), J_X, J (6×6), J_q (6), J_d, M, MJ (6×6), cos_alpha1,
          cos_alpha2 (6), U, P (3×6, columns are legs). M by the direct construction.
        - ``full_fast``: the same with M, MJ from the Cartesian-first construction.
        - ``design`` (p[8] → D[63]) and ``pose`` (q[6] → X[12] = [x; vec(R)]): the design-only and
          pose-only geometry, evaluated once per design and once per pose.
        - ``core`` (X[12], D[63]): what the batch evaluator needs per (design, pose): J_d, MJ (6×6),
          reach, cos_alpha1, cos_alpha2 (6), U, P (3×6). No trigonometric function is left in it.
        - ``local`` (X[12], D[63]): every matrix of :func:`hexa_sym.local_indices` from the same
          reduced-operation expressions as ``core`` (see :func:`local_function`).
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
