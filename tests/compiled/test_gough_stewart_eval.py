"""The Gough–Stewart platform through the generic evaluator: one existence rule evaluated three ways
(numpy, generated C, IPOPT's constraint function), and compiled == CasADi VM == plain numpy model."""
import casadi as ca
import numpy as np
import pytest

from hexa_sym.robots import GOUGH_STEWART as GS, GoughStewart
from hexa_sym.compiled.generic import RobotEvaluator, compiled_robot_library, global_fields
from oracles.gough_stewart_numpy import gs_global, gs_local
from hexa_sym.workspace import make_grid

from conftest import random_poses


@pytest.fixture(scope="module")
def lib():
    return compiled_robot_library(GS)


def existence_rows(rng):
    """Random rows around the existence boundary, plus rows exactly on each boundary."""
    base = GoughStewart(0.2, 0.1, 30.0, 90.0, 0.25, 0.4).params()
    rows = [base]
    X = np.tile(base, (400, 1))
    X[:, :6] *= rng.uniform(0.3, 2.2, (400, 6))
    X[:, 2:4] = rng.uniform(-0.2, 2.3, (400, 2))                 # angles across 0 and 120 deg
    X[::7, 0] *= -1
    rows += list(X)
    for k, v in ((5, 2 * base[4]), (5, base[4]), (2, 2 * np.pi / 3), (3, 0.0), (0, 0.0), (7, 0.0),
                 (5, np.nextafter(2 * base[4], 1.0)), (2, np.nan), (6, np.inf)):
        r = base.copy(); r[k] = v; rows.append(r)
    return np.array(rows)


def test_existence_numpy_c_and_ipopt_agree(rng, lib):
    P = existence_rows(rng)
    numpy_ok = GS.params_valid(P)
    c_ok = lib.design_ok(P)
    p = ca.MX.sym("p", GS.n_params)
    g, lbg, ubg = GS.existence_constraints(p)
    solver = ca.nlpsol("exists", "ipopt", {"x": p, "f": ca.sumsqr(p), "g": g},
                       {"print_time": False, "ipopt": {"print_level": 0}})
    nlp_g = solver.get_function("nlp_g")
    G = np.asarray(nlp_g(P.T, np.zeros((0, len(P)))).full())      # what IPOPT sees as g(x, p)
    ipopt_ok = np.all((G <= ubg[:, None]) & (G >= lbg[:, None]), axis=0)
    np.testing.assert_array_equal(numpy_ok, c_ok)
    finite = np.isfinite(P).all(axis=1)            # IPOPT's iterates are finite; numpy and C also refuse NaN/inf
    np.testing.assert_array_equal(numpy_ok[finite], ipopt_ok[finite])
    assert not numpy_ok[~finite].any() and (~finite).sum() == 2
    assert 50 < numpy_ok.sum() < len(P) - 50                      # both sides of the boundary are tested
    tail = numpy_ok[-9:]
    np.testing.assert_array_equal(tail, [True, False, False, False, False, False, False, False, False])
    for row, ok in zip(P[:60], numpy_ok[:60]):                     # the design class applies the same rule
        if np.all(np.isfinite(row)):
            x = row[:6] * [1, 1, 180 / np.pi, 180 / np.pi, 1, 1]
            try:
                GoughStewart.from_array(x)
                made = True
            except ValueError:
                made = False
            assert made == ok


@pytest.fixture(scope="module")
def sample():
    rng = np.random.default_rng(7)
    lo, hi = GS.bounds
    X = rng.uniform(lo, hi, (12, 6))
    X[:, 5] = np.minimum(X[:, 5], 2 * X[:, 4])
    X[:, 5] = np.maximum(X[:, 5], 1.2 * X[:, 4])
    X[0] = [0.2, 0.1, 30.0, 90.0, 0.25, 0.4]                       # reaches the whole cube
    P = GS.params(X)
    P[3, 5] = 3 * P[3, 4]                                          # a design that does not exist
    return P


def test_compiled_equals_vm_equals_numpy_per_pose(lib, sample):
    poses = random_poses(np.random.default_rng(3), 40, max_rot_deg=8.0)
    a = RobotEvaluator(GS, "compiled").pose_quantities(sample, poses)
    b = RobotEvaluator(GS, "casadi").pose_quantities(sample, poses)
    c = gs_local(sample, poses)
    ok = GS.params_valid(sample)
    assert a["reachable"].any() and (~a["reachable"]).any()
    np.testing.assert_array_equal(a["reachable"], b["reachable"])
    np.testing.assert_array_equal(a["reachable"], c["reachable"] & ok[:, None])
    for k in ("inv_kJ", "inv_kM"):
        np.testing.assert_allclose(a[k], b[k], rtol=1e-11, equal_nan=True)
        np.testing.assert_allclose(a[k][ok], c[k][ok], rtol=1e-11, equal_nan=True)
    np.testing.assert_allclose(a["reach_min"][ok], c["reach"].min(axis=-1)[ok], rtol=1e-13)
    for k in ("base_joint_cos", "platform_joint_cos", "leg_distance"):
        np.testing.assert_allclose(a[k], b[k], rtol=1e-13, equal_nan=True)
        np.testing.assert_allclose(a[k][ok], c[k][ok], rtol=1e-12)
    assert np.isnan(a["inv_kJ"][3]).all() and not a["reachable"][3].any()


def test_compiled_equals_vm_equals_numpy_global(lib, sample):
    g = make_grid("cells:4")
    a = RobotEvaluator(GS, "compiled").global_quantities(sample, g.poses, g.weights)
    a_unfolded = RobotEvaluator(GS, "compiled").global_quantities(sample, g.poses, g.weights, fold=False)
    b = RobotEvaluator(GS, "casadi").global_quantities(sample, g.poses, g.weights)
    c = gs_global(sample, g.poses, g.weights)
    ok = GS.params_valid(sample)
    assert np.isfinite(a["eta_J"]).sum() >= 1
    for k in global_fields(GS):
        np.testing.assert_allclose(a[k], a_unfolded[k], rtol=1e-12, equal_nan=True)
        np.testing.assert_allclose(a[k], b[k], rtol=1e-11, equal_nan=True)
        np.testing.assert_allclose(a[k][ok], c[k][ok], rtol=1e-11, equal_nan=True)
    assert a["frac_reachable"][3] == 0 and np.isnan(a["eta_J"][3])
