"""Tests of the plain NumPy model (tests/oracles/hexa_numpy.py) against docs/robots/hexa.md and against finite differences."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from body_energy import kinetic_energy_fd, model_energy, moved_pose  # noqa: E402

from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER, Design  # noqa: E402
from hexa_sym.errors import InvalidOptionError, InvalidPoseError  # noqa: E402
from oracles.hexa_numpy import numpy_geometry, numpy_ik, numpy_local  # noqa: E402
from hexa_sym.robots.hexa.paper import TABLE2, table2_designs  # noqa: E402


# ------------------------------------------------------------------------------------------ fixtures
def paper_grid() -> np.ndarray:
    """3×3×3 node grid of docs/robots/hexa.md#quadrature, R = I, (27, 6)."""
    g = np.array([-0.05, 0.0, 0.05])
    X, Y, Z = np.meshgrid(g, g, np.array([0.25, 0.30, 0.35]), indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel(), np.zeros((27, 3))])


def random_designs(rng, n: int) -> list[Design]:
    """Designs uniform within the paper's bounds that exist and reach the whole paper grid."""
    out = []
    grid = paper_grid()
    while len(out) < n:
        x = BOUNDS_LOWER + (BOUNDS_UPPER - BOUNDS_LOWER) * rng.random(5)
        if x[1] * np.sin(np.radians(x[2]) / 2) > x[0]:
            continue
        d = Design.from_array(x)
        if numpy_local(d.params(), grid)["reachable"].all():
            out.append(d)
    return out


def random_pose(rng, max_rot_deg: float = 10.0) -> np.ndarray:
    xy = rng.uniform(-0.05, 0.05, 2)
    z = rng.uniform(0.25, 0.35)
    rot = np.radians(rng.uniform(-max_rot_deg, max_rot_deg, 3))
    return np.r_[xy, z, rot]


@pytest.fixture(scope="module")
def designs():
    return random_designs(np.random.default_rng(20160801), 5)


# ------------------------------------------------------------------------------------------ kinematics
def test_ik_forward_residual(designs):
    rng = np.random.default_rng(1)
    poses = np.array([random_pose(rng) for _ in range(50)])
    params = np.array([d.params() for d in designs])
    g = numpy_geometry(params, poses)
    assert g["reachable"].all()
    resid = np.abs(np.linalg.norm(g["P"] - g["U"], axis=-1) - params[:, None, None, 4])
    assert resid.max() < 1e-12


def test_ik_forward_residual_other_options(designs):
    rng = np.random.default_rng(2)
    poses = np.array([random_pose(rng) for _ in range(20)])
    p = designs[0].params()
    for branch in (-1, 1):
        for planes in ("pair", "radial"):
            g = numpy_geometry(p, poses, branch=branch, arm_planes=planes)
            r = g["reachable"][0]
            resid = np.abs(np.linalg.norm(g["P"] - g["U"], axis=-1) - p[4])[0][r]
            assert r.any() and resid.max() < 1e-12


def _jacobian_fd(p, pose, h=1e-6, **kw) -> np.ndarray:
    """Central differences of the IK; rotation perturbed on the left, R(ε) = expm([δω×]) R."""
    J = np.empty((6, 6))
    for j in range(6):
        tw = np.zeros(6)
        tw[j] = 1.0
        th_p = numpy_ik(p, moved_pose(pose, tw, h), **kw)
        th_m = numpy_ik(p, moved_pose(pose, tw, -h), **kw)
        J[:, j] = (th_p - th_m) / (2 * h)
    return J


@pytest.mark.parametrize("planes", ["pair", "radial"])
def test_jacobian_matches_finite_differences(designs, planes):
    rng = np.random.default_rng(3)
    for d in designs[:3]:
        for _ in range(3):
            pose = random_pose(rng)
            out = numpy_local(d.params(), pose, arm_planes=planes)
            if not out["reachable"]:
                continue
            J_fd = _jacobian_fd(d.params(), pose, arm_planes=planes)
            np.testing.assert_allclose(out["J"], J_fd, rtol=0, atol=1e-7 * np.abs(J_fd).max())
            # J = J_q⁻¹ J_X and the homogenised form
            np.testing.assert_allclose(out["J"], out["J_X"] / out["J_q"][:, None], rtol=1e-14)
            np.testing.assert_allclose(out["J_d"][:, 3:] * d.r_P, out["J"][:, 3:], rtol=1e-14)


# ------------------------------------------------------------------------------------------ mass matrix
def test_mass_matrix_symmetric_positive_definite(designs):
    rng = np.random.default_rng(4)
    poses = np.array([random_pose(rng) for _ in range(30)])
    params = np.array([d.params() for d in designs])
    out = numpy_local(params, poses)
    M = out["M"][out["reachable"]]
    np.testing.assert_allclose(M, np.swapaxes(M, -1, -2), rtol=0, atol=1e-14 * np.abs(M).max())
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(out["MJ"], out["M"] @ out["J"], rtol=1e-13, atol=0)


def test_kinetic_energy_matches_body_sum(designs):
    """½ θ̇ᵀ M θ̇ equals the finite-difference sum over all 13 bodies (uses neither J nor M)."""
    rng = np.random.default_rng(5)
    worst = 0.0
    for d in designs:
        for _ in range(3):
            pose = random_pose(rng)
            twist = np.r_[rng.normal(0, 0.2, 3), rng.normal(0, 1.0, 3)]
            M = numpy_local(d.params(), pose)["M"]
            T_bodies, theta_dot = kinetic_energy_fd(d.params(), pose, twist)
            worst = max(worst, abs(model_energy(M, theta_dot) / T_bodies - 1))
    assert worst < 1e-6


@pytest.mark.parametrize("frame", ["RIRt", "RtIR"])
def test_cartesian_assembly_equals_direct(designs, frame):
    """The regrouped M (mass_assembly="cartesian") is the body-by-body M to round-off."""
    rng = np.random.default_rng(10)
    poses = np.array([random_pose(rng) for _ in range(40)])
    params = np.array([d.params() for d in designs])
    for planes in ("pair", "radial"):
        a = numpy_local(params, poses, inertia_frame=frame, arm_planes=planes)
        b = numpy_local(params, poses, inertia_frame=frame, arm_planes=planes, mass_assembly="cartesian")
        r = a["reachable"]
        assert r.sum() > 100
        np.testing.assert_array_equal(r, b["reachable"])
        np.testing.assert_allclose(b["M"][r], a["M"][r], rtol=0, atol=1e-13 * np.abs(a["M"][r]).max())
        np.testing.assert_allclose(b["inv_kM"][r], a["inv_kM"][r], rtol=1e-9)
        np.testing.assert_array_equal(b["inv_kJ"][r], a["inv_kJ"][r])


def test_kinetic_energy_cartesian_assembly(designs):
    rng = np.random.default_rng(11)
    d = designs[2]
    pose = random_pose(rng)
    twist = rng.normal(size=6)
    M = numpy_local(d.params(), pose, mass_assembly="cartesian")["M"]
    T_bodies, theta_dot = kinetic_energy_fd(d.params(), pose, twist)
    assert abs(model_energy(M, theta_dot) / T_bodies - 1) < 1e-6


def test_kinetic_energy_radial_planes(designs):
    rng = np.random.default_rng(6)
    d = designs[1]
    pose = random_pose(rng)
    twist = rng.normal(size=6)
    M = numpy_local(d.params(), pose, arm_planes="radial")["M"]
    T_bodies, theta_dot = kinetic_energy_fd(d.params(), pose, twist, arm_planes="radial")
    assert abs(model_energy(M, theta_dot) / T_bodies - 1) < 1e-6


def test_literal_RtIR_fails_energy_check_when_rotated(designs):
    """The paper's printed Rᵀ I R (docs/robots/hexa.md#mass-model) is wrong: the independent check catches it."""
    rng = np.random.default_rng(7)
    d = designs[0]
    pose = np.array([0.01, -0.02, 0.30, np.radians(8), np.radians(-6), np.radians(10)])
    errs = {"RIRt": [], "RtIR": []}
    for _ in range(8):
        twist = np.r_[np.zeros(3), rng.normal(size=3)]      # rotations exercise the platform inertia
        T_bodies, theta_dot = kinetic_energy_fd(d.params(), pose, twist)
        for frame in errs:
            M = numpy_local(d.params(), pose, inertia_frame=frame)["M"]
            errs[frame].append(abs(model_energy(M, theta_dot) / T_bodies - 1))
    assert max(errs["RIRt"]) < 1e-6
    assert max(errs["RtIR"]) > 1e-2
    # at R = I the two conventions coincide
    pose0 = np.array([0.01, -0.02, 0.30, 0, 0, 0])
    a = numpy_local(d.params(), pose0, inertia_frame="RIRt")["M"]
    b = numpy_local(d.params(), pose0, inertia_frame="RtIR")["M"]
    np.testing.assert_array_equal(a, b)


def test_energy_check_mass_properties_agree_with_design(designs):
    """The energy checker's own mass properties (from params) are Design's, in absolute terms."""
    from body_energy import _mass_properties
    for d in designs[:2]:
        mp = _mass_properties(d.params())
        assert mp["m_P"] == pytest.approx(d.platform_mass, rel=1e-14)
        np.testing.assert_allclose(mp["I_P"], d.platform_inertia_body, rtol=1e-14)
        assert mp["m_a"] == pytest.approx(d.arm_mass, rel=1e-14)
        # eq. 32: IM = arm inertia about its centre + m l1²/4 (parallel axis)
        assert mp["I_a"][0] + mp["m_a"] * d.l1 ** 2 / 4 == pytest.approx(d.arm_inertia_about_axis, rel=1e-14)
        assert mp["m_r"] == pytest.approx(d.rod_mass, rel=1e-14)
        np.testing.assert_allclose(mp["I_r"], d.rod_inertia, rtol=1e-14)


# ------------------------------------------------------------------------------------------ indices
def test_table2_reproduced():
    params = np.array([d.params() for d in table2_designs()])
    out = numpy_local(params, paper_grid())
    assert out["reachable"].all()
    # working branch: elbow out, θ within about −31°…35° over the paper's workspace
    th = np.degrees(out["theta"])
    assert -32 < th.min() < -30 and 34 < th.max() < 36
    eta_J = out["inv_kJ"].mean(axis=1)
    eta_M = out["inv_kM"].mean(axis=1)
    dev_J = 100 * (eta_J / TABLE2[:, 1] - 1)
    dev_M = 100 * (eta_M / TABLE2[:, 2] - 1)
    assert np.all(np.abs(dev_J[1:]) <= 0.02), dev_J
    assert abs(dev_J[0]) <= 0.2, dev_J
    assert np.all(np.abs(dev_M) <= 1.0), dev_M
    # docs/robots/hexa.md#constraints: no printed singularity constraint is active at the Table 2 designs
    assert out["inv_kJ"].min() > 0.2 and out["inv_kM"].min() > 0.04


def test_radial_reading_gives_spec_values():
    """The literal radial-plane reading gives η_J ≈ 0.23 / 0.19 / 0.12 for points 1 / 60 / 120."""
    ds = table2_designs()
    params = np.array([ds[0].params(), ds[4].params(), ds[8].params()])
    eta_J = numpy_local(params, paper_grid(), arm_planes="radial")["inv_kJ"].mean(axis=1)
    np.testing.assert_allclose(eta_J, [0.23, 0.19, 0.12], atol=0.006)


def test_z_mirror_invariance(designs):
    """z < 0 with s = +1 gives the same indices as the mirrored z > 0 pose with s = −1."""
    rng = np.random.default_rng(8)
    poses = np.array([random_pose(rng) for _ in range(20)])
    # mirror through the base plane, S = diag(1, 1, −1): S R S flips rx and ry, keeps rz
    mirrored = poses * np.array([1, 1, -1, -1, -1, 1])
    params = np.array([d.params() for d in designs])
    up = numpy_local(params, poses, branch=-1)
    down = numpy_local(params, mirrored, branch=+1)
    assert up["reachable"].all() and down["reachable"].all()
    np.testing.assert_allclose(down["theta"], -up["theta"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(down["inv_kJ"], up["inv_kJ"], rtol=1e-10)
    np.testing.assert_allclose(down["inv_kM"], up["inv_kM"], rtol=1e-10)
    # the wrong branch below the base is a different (elbow-in) configuration
    assert not np.allclose(numpy_local(params, mirrored, branch=-1)["inv_kJ"], up["inv_kJ"],
                           equal_nan=True)


def test_density_invariance(designs):
    rng = np.random.default_rng(9)
    poses = np.array([random_pose(rng) for _ in range(10)])
    p = np.array([d.params() for d in designs])
    q = p.copy()
    q[:, 5] = 7850.0
    a, b = numpy_local(p, poses), numpy_local(q, poses)
    np.testing.assert_allclose(b["inv_kJ"], a["inv_kJ"], rtol=1e-12)
    np.testing.assert_allclose(b["inv_kM"], a["inv_kM"], rtol=1e-10)
    np.testing.assert_allclose(b["M"], a["M"] * 7850.0 / 2700.0, rtol=1e-12)


def test_indices_in_unit_interval(designs):
    params = np.array([d.params() for d in designs])
    out = numpy_local(params, paper_grid())
    for k in ("inv_kJ", "inv_kM"):
        assert np.all((out[k] > 0) & (out[k] <= 1))


# ------------------------------------------------------------------------------------------ shapes, errors
def test_output_shapes(designs):
    params = np.array([d.params() for d in designs[:2]])
    poses = paper_grid()[:4]
    out = numpy_local(params, poses)
    assert out["theta"].shape == (2, 4, 6) and out["J_q"].shape == (2, 4, 6)
    for k in ("J_X", "J", "J_d", "M", "MJ"):
        assert out[k].shape == (2, 4, 6, 6)
    assert out["inv_kJ"].shape == out["reachable"].shape == (2, 4)
    assert out["reachable"].dtype == bool
    one = numpy_local(params[0], poses)
    assert one["M"].shape == (4, 6, 6) and one["inv_kM"].shape == (4,)
    np.testing.assert_array_equal(one["M"], out["M"][0])
    single = numpy_local(params[0], poses[0])
    assert single["M"].shape == (6, 6) and single["inv_kJ"].shape == ()


def test_unreachable_and_nonexistent_give_nan_without_warnings(designs):
    p = designs[0].params()
    bad_design = p.copy()
    bad_design[0] = 0.01                       # r_P sin(θ_P/2) > r_B: θ_B does not exist
    params = np.array([p, bad_design])
    poses = np.array([[0.0, 0.0, 0.30, 0, 0, 0],
                      [0.0, 0.0, 2.00, 0, 0, 0],   # far out of reach
                      [0.9, 0.0, 0.30, 0, 0, 0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = numpy_local(params, poses)
    np.testing.assert_array_equal(out["reachable"], [[True, False, False], [False, False, False]])
    assert np.isfinite(out["inv_kJ"][0, 0]) and np.isfinite(out["M"][0, 0]).all()
    for k in ("inv_kJ", "inv_kM"):
        assert np.isnan(out[k][~out["reachable"]]).all()
    for k in ("J", "J_d", "M", "MJ"):
        assert np.isnan(out[k][~out["reachable"]]).all()
    assert np.isnan(out["theta"][1]).all()
    assert not out["singular"].any()


def test_singular_stack_members_are_flagged_not_raised():
    from oracles.hexa_numpy import _stack_inv
    A = np.stack([2 * np.eye(6), np.zeros((6, 6)), np.diag([1.0, 1, 1, 1, 1, 0])])
    inv, ok = _stack_inv(A, np.ones(3, bool))
    np.testing.assert_array_equal(ok, [True, False, False])
    np.testing.assert_allclose(inv[0], 0.5 * np.eye(6))


def test_invalid_inputs_raise():
    p = table2_designs()[0].params()
    with pytest.raises(InvalidOptionError):
        numpy_local(p, paper_grid(), branch=0)
    with pytest.raises(InvalidOptionError):
        numpy_local(p, paper_grid(), arm_planes="diagonal")
    with pytest.raises(InvalidOptionError):
        numpy_local(p, paper_grid(), inertia_frame="IR")
    with pytest.raises(InvalidOptionError):
        numpy_local(p, paper_grid(), mass_assembly="fast")
    with pytest.raises(InvalidOptionError):
        numpy_local(p[:5], paper_grid())
    with pytest.raises(InvalidPoseError):
        numpy_local(p, paper_grid()[:, :3])
    with pytest.raises(InvalidPoseError):
        numpy_local(p, np.array([0, 0, np.nan, 0, 0, 0]))
