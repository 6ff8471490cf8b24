"""The Gough–Stewart model proved by independent paths: finite differences of the IK for J, a kinetic
energy computed body by body from finite-difference body velocities for M, a forward check of the IK,
the plain numpy model, the mirror symmetry, and the design validation."""
import math

import numpy as np
import pytest

from hexa_sym.errors import InvalidDesignError
from oracles.hexa_numpy import rotation_matrix
from hexa_sym.robots import GOUGH_STEWART as GS, MIRROR_Y, GoughStewart
from oracles.gough_stewart_numpy import gs_local

from body_energy import moved_pose, pose_from_xR, rodrigues, vee
from conftest import random_poses


def random_gs(rng, n):
    """n random Gough–Stewart designs inside the optimisation box."""
    lo, hi = GS.bounds
    out = []
    while len(out) < n:
        x = rng.uniform(lo, hi)
        if x[4] < x[5] <= 2 * x[4]:
            out.append(GoughStewart.from_array(x))
    return out


def plain_joints(d: GoughStewart):
    """Joints straight from the definition (degrees), not through the package's pattern helper."""
    def pattern(t):
        return [-t / 2, t / 2, 120 - t / 2, 120 + t / 2, -120 - t / 2, -120 + t / 2]
    B = [d.r_B * np.array([math.cos(math.radians(a)), math.sin(math.radians(a)), 0]) for a in pattern(d.theta_B_deg)]
    p = [d.r_P * np.array([math.cos(math.radians(a)), math.sin(math.radians(a)), 0]) for a in pattern(d.theta_P_deg)]
    return np.array(B), np.array(p)


def plain_lengths(d, x, R):
    B, p = plain_joints(d)
    return np.linalg.norm(x + p @ R.T - B, axis=1)


def full(d, q):
    r = GS.functions()["full"](q=q, p=d.params())
    return {k: np.asarray(v.full()).squeeze() for k, v in r.items()}


@pytest.fixture
def cases(rng):
    designs = random_gs(rng, 10)
    poses = random_poses(rng, 3, max_rot_deg=8.0)
    return [(d, q) for d in designs for q in poses
            if np.all(full(d, q)["reach"] >= 0)] or pytest.skip("no reachable random case")


def test_ik_is_the_plain_leg_length(cases):
    for d, q in cases:
        R = rotation_matrix(*q[3:])
        np.testing.assert_allclose(full(d, q)["theta"], plain_lengths(d, q[:3], R), rtol=1e-14)


def test_jacobian_against_finite_differences(cases, rng):
    """θ̇ = J Ẋ, Ẋ = [v; ω] world frame; rotations perturbed on the left, R' = exp([δω×]) R."""
    h = 1e-6
    for d, q in cases:
        J = full(d, q)["J"]
        x, R = q[:3], rotation_matrix(*q[3:])
        for k in range(6):
            e = np.zeros(6); e[k] = 1.0
            lp = plain_lengths(d, x + h * e[:3], rodrigues(h * e[3:]) @ R)
            lm = plain_lengths(d, x - h * e[:3], rodrigues(-h * e[3:]) @ R)
            np.testing.assert_allclose(J[:, k], (lp - lm) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(full(d, q)["J_d"][:, 3:], J[:, 3:] / d.r_P, rtol=1e-14)


def body_energy_fd(d: GoughStewart, q, twist, h=1e-6):
    """Kinetic energy of the 13 bodies from finite-difference body velocities (no J, no M), and l̇."""
    B, p = plain_joints(d)
    rho, r = d.density, d.link_radius
    m_P = rho * math.pi * d.r_P ** 2 * d.platform_thickness
    I_body = np.diag([m_P * (3 * d.r_P ** 2 + d.platform_thickness ** 2) / 12] * 2 + [m_P * d.r_P ** 2 / 2])
    m_c = rho * math.pi * r ** 2 * d.l_min
    I_perp = m_c * (3 * r ** 2 + d.l_min ** 2) / 12
    states = []
    for t in (-h, h):
        pose = moved_pose(q, twist, t)
        x, R = pose[:3], rotation_matrix(*pose[3:])
        P = x + p @ R.T
        n = (P - B) / np.linalg.norm(P - B, axis=1)[:, None]
        states.append(dict(x=x, R=R, n=n, housing=B + d.l_min / 2 * n, piston=P - d.l_min / 2 * n,
                           l=np.linalg.norm(P - B, axis=1)))
    a, b = states
    rate = lambda k: (b[k] - a[k]) / (2 * h)  # noqa: E731
    R0 = rotation_matrix(*q[3:])
    w = vee(rate("R") @ R0.T)
    w_b = R0.T @ w
    T = 0.5 * m_P * rate("x") @ rate("x") + 0.5 * w_b @ I_body @ w_b
    n0 = 0.5 * (a["n"] + b["n"])
    n0 /= np.linalg.norm(n0, axis=1)[:, None]
    w_leg = np.cross(n0, rate("n"))               # no spin about the leg axis
    for k in ("housing", "piston"):
        T += 0.5 * m_c * np.sum(rate(k) ** 2) + 0.5 * I_perp * np.sum(w_leg ** 2)
    return T, rate("l")


def test_mass_matrix_equals_body_by_body_kinetic_energy(cases, rng):
    for d, q in cases:
        M = full(d, q)["M"]
        np.testing.assert_allclose(M, M.T, atol=1e-12 * np.abs(M).max())
        for _ in range(2):
            twist = rng.normal(size=6) * [0.1, 0.1, 0.1, 0.5, 0.5, 0.5]
            T, ldot = body_energy_fd(d, q, twist)
            assert 0.5 * ldot @ M @ ldot == pytest.approx(T, rel=1e-7)


def test_mj_is_m_times_j(cases):
    for d, q in cases:
        f = full(d, q)
        np.testing.assert_allclose(f["MJ"], f["M"] @ f["J"], atol=1e-10 * np.abs(f["MJ"]).max())


def test_forward_kinematics_recovers_the_pose(cases, rng):
    """Newton on the leg lengths from a perturbed pose converges back to the IK's pose."""
    for d, q in cases:
        target = full(d, q)["theta"]
        x = q[:3] + rng.uniform(-0.01, 0.01, 3)
        R = rodrigues(rng.uniform(-0.03, 0.03, 3)) @ rotation_matrix(*q[3:])
        for _ in range(30):
            l = plain_lengths(d, x, R)
            J = _jac_xR(d, x, R)
            step = np.linalg.solve(J, target - l)
            x, R = x + step[:3], rodrigues(step[3:]) @ R
            if np.abs(step).max() < 1e-15:
                break
        np.testing.assert_allclose(x, q[:3], atol=1e-12)
        np.testing.assert_allclose(R, rotation_matrix(*q[3:]), atol=1e-12)


def _jac_xR(d, x, R):
    """J of the CasADi model at (x, R) (the pose as Euler angles of R)."""
    return full(d, pose_from_xR(x, R))["J"]


def test_numpy_model_agrees_with_casadi(rng):
    designs = random_gs(rng, 3)
    poses = random_poses(rng, 4, max_rot_deg=8.0)
    P = np.array([d.params() for d in designs])
    loc = gs_local(P, poses)
    for i, d in enumerate(designs):
        for k, q in enumerate(poses):
            f = full(d, q)
            for key, ref in (("lengths", "theta"), ("reach", "reach"), ("J", "J"), ("J_d", "J_d")):
                np.testing.assert_allclose(loc[key][i, k], f[ref], rtol=1e-13, atol=1e-15)
            for key in ("M", "MJ"):
                np.testing.assert_allclose(loc[key][i, k], f[key], rtol=1e-10, atol=1e-12 * np.abs(f[key]).max())
            np.testing.assert_allclose([loc["base_joint_cos"][i, k], loc["platform_joint_cos"][i, k],
                                        loc["leg_distance"][i, k]], f["quant"], rtol=1e-12)


def test_mirror_symmetry_leaves_indices_invariant(rng):
    d = random_gs(rng, 1)[0]
    q = random_poses(rng, 1, max_rot_deg=8.0)[0]
    qm = q * np.array(MIRROR_Y.pose_sign)
    a, b = gs_local(d.params(), q), gs_local(d.params(), qm)
    perm = list(MIRROR_Y.leg_permutation)
    np.testing.assert_allclose(b["lengths"][0, 0], a["lengths"][0, 0][perm], rtol=1e-13)
    for k in ("inv_kJ", "inv_kM", "base_joint_cos", "platform_joint_cos", "leg_distance"):
        np.testing.assert_allclose(b[k], a[k], rtol=1e-10)


def test_leg_distance_is_the_segment_distance():
    """At θ_P = 119.9° two legs nearly share a platform joint: their distance is almost 0."""
    d = GoughStewart(0.2, 0.1, 30.0, 119.9, 0.25, 0.45)
    f = full(d, [0, 0, 0.3, 0, 0, 0])
    gap = 2 * d.r_P * math.sin(math.radians(0.1) / 2)
    assert 0 < f["quant"][2] <= gap + 1e-15


def test_design_validation():
    ok = dict(r_B=0.2, r_P=0.1, theta_B_deg=30.0, theta_P_deg=90.0, l_min=0.25, l_max=0.4)
    GoughStewart(**ok)
    GoughStewart(**{**ok, "l_max": 0.5})                 # l_max = 2 l_min is allowed
    bad = [({"r_B": True}, "r_B must be a number in m"), ({"theta_P_deg": "x"}, "theta_P_deg must be a number in deg"),
           ({"l_min": float("nan")}, "l_min must be finite"), ({"r_P": -0.1}, "r_P must be a positive length"),
           ({"l_max": 0.25}, "l_max must exceed l_min"), ({"l_max": 0.51}, "2*l_min"),
           ({"theta_B_deg": 120.0}, "theta_B must be below 120"), ({"theta_P_deg": 0.0}, "theta_P must be above 0"),
           ({"density": 0.0}, "density must be positive")]
    for change, msg in bad:
        with pytest.raises(InvalidDesignError, match=msg.replace("*", r"\*")):
            GoughStewart(**{**ok, **change})
    d = GoughStewart.from_mapping({"r_B": 0.2, "r_P": 0.1, "theta_B": 30, "theta_P": 90, "l_min": 0.25, "l_max": 0.4})
    assert d == GoughStewart(**ok)
    with pytest.raises(InvalidDesignError, match="missing .*l_max"):
        GoughStewart.from_mapping({"r_B": 0.2, "r_P": 0.1, "theta_B": 30, "theta_P": 90, "l_min": 0.25})
    with pytest.raises(InvalidDesignError, match="6 values"):
        GoughStewart.from_array([0.2, 0.1])
