"""The Delta robot through the robot contract: proofs by independent paths (finite differences of the IK,
kinetic energy from differenced body motion, forward kinematics by trilateration, the numpy twin
tests/oracles/delta_numpy.py) and compiled C == CasADi VM == numpy twin."""
import math

import numpy as np
import pytest

import hexa_sym as hx
from hexa_sym.compiled.generic import RobotEvaluator
from hexa_sym.robots import DELTA, get_robot

from oracles import delta_numpy as tw

EXAMPLE = get_robot("delta").example


@pytest.fixture(scope="module")
def design():
    return hx.Delta.parse(EXAMPLE)


def task_positions(rng, n):
    return np.column_stack([rng.uniform(-0.05, 0.05, (n, 2)), rng.uniform(-0.35, -0.25, n)])


def random_designs(rng, n):
    """Designs uniform in the box that reach a few task poses (so every comparison has something to compare)."""
    lo, hi = DELTA.bounds
    X = rng.uniform(lo, hi, (40 * n, 4))
    g = hx.global_indices(X, grid="paper@z=-0.3", robot="delta")
    X = X[g.frac_reachable == 1.0]
    assert len(X) >= n
    return X[:n]


def test_forward_check_and_elbow_out(rng):
    for X in random_designs(rng, 5):
        p = DELTA.params(X)[0]
        x = task_positions(rng, 6)
        r = hx.local_indices(X, x, robot="delta")
        assert r.reachable.all()
        E, _ = tw.elbows(p, r.theta)
        np.testing.assert_allclose(np.linalg.norm(tw.platform_joints(p, x) - E, axis=-1), p[3], rtol=1e-12)
        err = np.linalg.norm(tw.forward(p, r.theta) - x[:, None, :], axis=-1).min(axis=1)
        assert err.max() < 1e-10                                  # x is an assembly of these angles
        both = tw.ik_both(p, x)                                   # the other root has the smaller l_A cos θ
        other = np.where(np.isclose(np.cos(both[..., 0]), np.cos(r.theta), atol=1e-12), both[..., 1], both[..., 0])
        assert (np.cos(r.theta) > np.cos(other)).all()


def test_jacobian_against_finite_differences_of_the_ik(rng):
    for X in random_designs(rng, 4):
        x = task_positions(rng, 5)
        r = hx.local_indices(X, x, robot="delta")
        h = 1e-6
        for k in range(3):
            dx = np.zeros(3); dx[k] = h
            fd = (hx.local_indices(X, x + dx, robot="delta").theta
                  - hx.local_indices(X, x - dx, robot="delta").theta) / (2 * h)
            np.testing.assert_allclose(r.J[:, :, k], fd, rtol=1e-6, atol=1e-6 * np.abs(r.J).max())
        np.testing.assert_array_equal(r.J_d, r.J)


def fd_kinetic_energy(p, x0, v, h=1e-6):
    """T from central differences of body positions along x(t) = x0 + t v (IK of the numpy twin), and θ̇."""
    r_P, l_A, l_B, rho, r, t_p = p[1:7]
    m_P = rho * math.pi * r_P ** 2 * t_p
    m_A, m_B = rho * math.pi * r ** 2 * l_A, rho * math.pi * r ** 2 * l_B
    Ic_A, Ic_B = m_A * (3 * r ** 2 + l_A ** 2) / 12, m_B * (3 * r ** 2 + l_B ** 2) / 12
    offset = 0.03                                                 # the rods sit ± offset along t_i

    def bodies(t):
        x = (x0 + t * v)[None]
        th = tw.ik(p, x)
        E, _ = tw.elbows(p, th)
        C = tw.platform_joints(p, x)
        arm_c = p[0] * tw.U + 0.5 * (E[0] - p[0] * tw.U)
        rods = [(E[0] + C[0]) / 2 + s * offset * tw.T for s in (1, -1)]
        n = (C[0] - E[0]) / l_B
        return x[0], th[0], arm_c, rods, n

    (xa, tha, aa, ra, na), (xb, thb, ab, rb, nb) = bodies(h), bodies(-h)
    _, _, _, _, n0 = bodies(0.0)
    thd = (tha - thb) / (2 * h)
    T = 0.5 * m_P * v @ v
    for i in range(3):
        va = (aa[i] - ab[i]) / (2 * h)
        T += 0.5 * m_A * va @ va + 0.5 * Ic_A * thd[i] ** 2      # arm turns at θ̇_i about t_i
        w = np.cross(n0[i], (na[i] - nb[i]) / (2 * h))             # no spin about the rod axis
        for s in range(2):
            vr = (ra[s][i] - rb[s][i]) / (2 * h)
            T += 0.5 * m_B * vr @ vr + 0.5 * Ic_B * w @ w
    return T, thd


def test_mass_matrix_against_kinetic_energy_of_differenced_body_motion(rng):
    for X in random_designs(rng, 3):
        p = DELTA.params(X)[0]
        x = task_positions(rng, 4)
        r = hx.local_indices(X, x, robot="delta")
        for k in range(len(x)):
            for v in rng.normal(size=(3, 3)):
                T, thd = fd_kinetic_energy(p, x[k], v)
                np.testing.assert_allclose(0.5 * thd @ r.M[k] @ thd, T, rtol=1e-7)
        np.testing.assert_allclose(np.einsum("nij,njk->nik", r.M, r.J), r.MJ, rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("backend", ["compiled", "casadi"])
def test_contract_paths_agree_with_the_numpy_twin(rng, backend):
    for X in random_designs(rng, 4):
        p = DELTA.params(X)[0]
        x = task_positions(rng, 8)
        r = hx.local_indices(X, x, robot="delta", backend=backend)
        t = tw.local(p, x)
        for k in ("theta", "J", "M", "inv_kJ", "inv_kM"):
            np.testing.assert_allclose(r[k], t[k], rtol=1e-10, atol=1e-13, err_msg=k)


def test_compiled_equals_vm_on_grids_and_designs(rng):
    lo, hi = DELTA.bounds
    P = DELTA.params(rng.uniform(lo, hi, (60, 4)))
    g = hx.make_grid("cells:4@z=-0.3")
    c = RobotEvaluator(DELTA, "compiled")
    assert c.backend == "compiled"
    a = c.global_quantities(P, g.poses, g.weights)
    b = RobotEvaluator(DELTA, "casadi").global_quantities(P, g.poses, g.weights)
    assert np.isfinite(a["eta_J"]).sum() >= 5
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=1e-11, atol=1e-14, err_msg=k)
    unfolded = c.global_quantities(P, g.poses, g.weights, fold=False)
    for k in a:
        np.testing.assert_allclose(a[k], unfolded[k], rtol=1e-12, atol=1e-15, err_msg=k)


def test_positions_and_zero_rotation_poses_agree(design):
    x = np.array([[0.0, 0.0, -0.3], [0.04, -0.03, -0.26]])
    a = hx.local_indices(design, x)
    b = hx.local_indices(design, np.hstack([x, np.zeros((2, 3))]))
    c = hx.local_indices(design, x[0])
    for k in ("theta", "J", "M", "inv_kJ", "inv_kM", "reachable", "singular"):
        np.testing.assert_array_equal(a[k], b[k])
        np.testing.assert_array_equal(a[k][:1], c[k])
    assert a.theta.shape == (2, 3) and a.J.shape == (2, 3, 3) and a.M.shape == (2, 3, 3)
    assert a.reachable.all() and not a.singular.any()


def test_rotation_is_refused(design):
    with pytest.raises(hx.InvalidPoseError, match=r"\[1\] have a rotation"):
        hx.local_indices(design, [[0, 0, -0.3, 0, 0, 0], [0, 0, -0.3, 0.01, 0, 0]])
    with pytest.raises(hx.InvalidPoseError, match="rotation"):
        hx.global_indices(design, grid="paper@z=-0.3|tilt=5,torsion=5")


def test_unreachable_pose_is_nan_and_not_reachable(design):
    r = hx.local_indices(design, [[0, 0, -0.3], [0, 0, -2.0]])
    assert r.reachable.tolist() == [True, False]
    assert np.isnan(r.theta[1]).all() and np.isnan(r.inv_kJ[1]) and r.reach_min[1] < 0


@pytest.mark.parametrize("kwargs, match", [
    ({"r_B": -0.1}, "r_B must be a positive length"),
    ({"l_B": 0.0}, "l_B must be a positive length"),
    ({"density": -1.0}, "density must be positive"),
    ({"l_A": float("nan")}, "l_A must be finite"),
    ({"r_P": "wide"}, "r_P must be a number"),
    ({"r_P": True}, "boolean"),
])
def test_existence_errors(kwargs, match):
    base = {"r_B": 0.2, "r_P": 0.05, "l_A": 0.2, "l_B": 0.45}
    with pytest.raises(hx.InvalidDesignError, match=match):
        hx.Delta(**{**base, **kwargs})


def test_design_strings_and_arrays(design):
    assert hx.Delta.from_array(design.as_array()) == design
    assert hx.Delta.from_mapping(dict(zip(["r_B", "r_P", "l_A", "l_B"], design.as_array()))) == design
    with pytest.raises(hx.InvalidDesignError, match="missing Delta design parameter"):
        hx.Delta.parse("r_B=0.2,r_P=0.05,l_A=0.2")
    with pytest.raises(hx.InvalidDesignError, match="unknown Delta design parameter 'theta_P'"):
        hx.Delta.parse("r_B=0.2,r_P=0.05,l_A=0.2,l_B=0.4,theta_P=3")
    with pytest.raises(hx.InvalidDesignError, match="4 values"):
        hx.Delta.from_array([0.2, 0.05, 0.2])
    bad = np.array([[0.2, -0.05, 0.2, 0.4]])
    g = hx.global_indices(bad, grid="paper@z=-0.3", robot="delta")
    assert not g.valid[0] and g.frac_reachable[0] == 0.0


def test_leg_points_are_the_chain(design):
    import casadi as ca
    p = design.params()
    x = np.array([0.02, -0.01, -0.3])
    pts = np.asarray(ca.Function("f", [], [DELTA.leg_points(ca.DM(x), ca.DM.eye(3), ca.DM(p))])()["o0"])
    assert pts.shape == (3, 3 * DELTA.chain_points)
    th = tw.ik(p, x)
    E, _ = tw.elbows(p, th)
    for i in range(3):
        np.testing.assert_allclose(pts[:, 3 * i], p[0] * tw.U[i], atol=1e-15)
        np.testing.assert_allclose(pts[:, 3 * i + 1], E[0, i], atol=1e-12)
        np.testing.assert_allclose(pts[:, 3 * i + 2], x + p[1] * tw.U[i], atol=1e-15)
