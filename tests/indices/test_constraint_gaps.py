"""Arm–arm clearance and the reach margin, against independent numpy computations."""
import numpy as np
import pytest

from hexa_sym.robots.hexa import paper
from hexa_sym.indices.constraints import constraint_names, constraint_values, reach_margin
from hexa_sym.robots.hexa.design import Design
from hexa_sym.compiled.evaluator import get_evaluator
from oracles.hexa_numpy import numpy_geometry, numpy_local
from hexa_sym.workspace import make_grid

from conftest import random_designs, random_poses


def brute_segment_distance(p1, q1, p2, q2, n=41, rounds=6):
    """min over s, t in [0, 1] of |p1 + s (q1 − p1) − p2 − t (q2 − p2)|, for stacks (M, 3) of segment pairs.

    Knows nothing of the closed form: a grid of n × n parameter pairs, then a finer grid around the
    best pair, ``rounds`` times (the squared distance is a convex quadratic, so zooming cannot miss).
    """
    M = len(p1)
    lo = np.zeros((M, 2))
    width = 1.0
    best = np.full(M, np.inf)
    lin = np.linspace(0, 1, n)
    for _ in range(rounds):
        s = np.clip(lo[:, :1] + width * lin, 0, 1)                       # (M, n)
        t = np.clip(lo[:, 1:] + width * lin, 0, 1)
        a = p1[:, None, :] + s[..., None] * (q1 - p1)[:, None, :]          # (M, n, 3)
        b = p2[:, None, :] + t[..., None] * (q2 - p2)[:, None, :]
        d = np.linalg.norm(a[:, :, None, :] - b[:, None, :, :], axis=-1)   # (M, n, n)
        flat = d.reshape(M, -1).argmin(axis=1)
        i, j = np.unravel_index(flat, (n, n))
        best = np.minimum(best, d[np.arange(M), i, j])
        step = width / (n - 1)
        width = 4 * step
        lo = np.column_stack([s[np.arange(M), i], t[np.arange(M), j]]) - 2 * step
    return best


PAIRS = np.array([(i, j) for i in range(6) for j in range(i + 1, 6)])


def brute_arm_distance(B, U):
    """(K, 6, 3) base and universal joints of K poses -> (K,) min distance between arm segments B_i U_i."""
    B, U = np.broadcast_arrays(B, U)
    i, j = PAIRS.T
    K = len(U)
    d = brute_segment_distance(B[:, i].reshape(-1, 3), U[:, i].reshape(-1, 3),
                               B[:, j].reshape(-1, 3), U[:, j].reshape(-1, 3))
    return d.reshape(K, len(PAIRS)).min(axis=1)


@pytest.mark.parametrize("backend", ["compiled", "casadi"])
def test_arm_distances_per_pose_match_brute_force(rng, backend):
    designs = random_designs(rng, 3)
    q = random_poses(rng, 6, max_rot_deg=20)
    P = np.array([d.params() for d in designs])
    pq = get_evaluator(backend=backend).pose_quantities(P, q)
    g = numpy_geometry(P, q)
    ok = pq["reachable"]
    assert ok.sum() >= 10
    assert np.isnan(pq["dist_arms"][~ok]).all()
    ref = brute_arm_distance(np.broadcast_to(g["B"], g["U"].shape)[ok], g["U"][ok])
    np.testing.assert_allclose(pq["dist_arms"][ok], ref, rtol=0, atol=1e-9)


def test_arm_distance_minimum_over_the_grid(rng):
    X = np.array([d.as_array() for d in random_designs(rng, 4)])
    g = make_grid("paper")
    cv = constraint_values(X, mode="realistic")
    P = np.array([Design.from_array(x).params() for x in X])
    geo = numpy_geometry(P, g.poses)
    ok = numpy_local(P, g.poses)["reachable"]
    for i in range(len(X)):
        if not ok[i].any():
            continue
        ref = brute_arm_distance(geo["B"][i], geo["U"][i][ok[i]]).min()
        assert abs(cv.indices.dist_arms_min[i] - ref) < 1e-9
        col = cv.as_dict()["arm_distance"][i]
        np.testing.assert_allclose(col, (0.02 - ref) / 0.02, atol=1e-7)


def test_arm_distance_is_a_realistic_mode_constraint_only():
    assert "arm_distance" in constraint_names("realistic")
    assert "arm_distance" not in constraint_names("paper")


def test_colliding_arms_make_a_design_infeasible_in_realistic_mode():
    """θ_B → 120° puts base joints 2 and 3 (of different pairs) together: their arms touch at the base."""
    r_P, th_P = 0.15, 119.99
    r_B = r_P * np.sin(np.radians(th_P / 2)) / np.sin(np.radians(60)) + 1e-9
    cv = constraint_values(np.array([[r_B, r_P, th_P, 0.25, 0.4]]), mode="realistic")
    assert cv.indices.dist_arms_min[0] < 1e-3
    assert cv.as_dict()["arm_distance"][0] > 0.9


def test_reach_margin_sign_and_value_against_numpy_ik(rng):
    X = np.array([d.as_array() for d in random_designs(rng, 60)])
    X[:20, 4] = rng.uniform(0.2, 0.26, 20)                 # short rods: many designs cannot reach
    g = make_grid("paper")
    cv = constraint_values(X)
    reach = cv.as_dict()["reach"]
    P = np.array([Design.from_array(x).params() for x in X])
    geo = numpy_geometry(P, g.poses)
    reach_all = geo["reachable"].all(axis=1)
    assert reach_all.any() and (~reach_all).any()
    np.testing.assert_array_equal(reach <= 0, reach_all)
    np.testing.assert_array_equal(reach > 0, ~reach_all)
    # the value: worst |c|/ρ − 1 from the IK quantities, computed here from the joint positions
    d = geo["P"] - geo["B"]
    a = np.einsum("...k,...k", d, geo["e"])
    b = d[..., 2]
    l1, l2 = P[:, 3][:, None, None], P[:, 4][:, None, None]
    c = (np.einsum("...k,...k", d, d) + l1 ** 2 - l2 ** 2) / (2 * l1)
    ref = (np.abs(c) / np.hypot(a, b)).max(axis=(1, 2)) - 1
    np.testing.assert_allclose(reach, ref, rtol=1e-9, atol=1e-12)
    assert np.all(reach >= -1)


def test_reach_margin_orders_designs_by_how_far_out_of_reach():
    base = paper.table2_point(60).as_array()
    X = np.tile(base, (5, 1))
    X[:, 4] = [0.42, 0.30, 0.26, 0.23, 0.20]              # shorter rods reach less and less
    reach = constraint_values(X).as_dict()["reach"]
    assert reach[0] < 0 and np.all(np.diff(reach) > 0)


def test_paper_mode_feasibility_unchanged_by_the_reach_margin(rng):
    """Feasible under the margin iff feasible under the former flat rule max(−reach_min, 1 − frac)."""
    X = np.array([d.as_array() for d in random_designs(rng, 300)])
    for mode in ("paper", "realistic"):
        cv = constraint_values(X, mode=mode)
        ix = cv.indices
        former = np.maximum(-ix.reach_min, 1.0 - ix.frac_reachable)
        G_former = cv.G.copy()
        G_former[:, cv.names.index("reach")] = np.where(np.isfinite(former), former, 1.0)
        np.testing.assert_array_equal(cv.feasible, np.all(G_former <= 0, axis=1))
        if mode == "realistic":                              # only the arm check is new there
            keep = [i for i, n in enumerate(cv.names) if n != "arm_distance"]
            assert cv.feasible.sum() <= np.all(G_former[:, keep] <= 0, axis=1).sum()


def test_table2_designs_keep_their_feasibility():
    cv = constraint_values(paper.table2_designs())
    assert np.all(np.isfinite(cv.G))
    np.testing.assert_array_equal(cv.as_dict()["reach"] < 0, np.ones(len(cv.G), bool))


def test_reach_margin_for_a_singular_only_design_is_positive():
    from hexa_sym.indices import GlobalIndices
    nan = np.array([np.nan])
    ix = GlobalIndices(eta_J=nan, eta_M=nan, min_inv_kJ=nan, min_inv_kM=nan, frac_reachable=np.array([0.75]),
                       reach_min=np.array([0.3]), alpha1_max_deg=nan, alpha2_min_deg=nan, dist_paper_min=nan,
                       dist_all_min=nan, valid=np.array([True]), grid="paper")
    assert reach_margin(ix)[0] == pytest.approx(0.25)
