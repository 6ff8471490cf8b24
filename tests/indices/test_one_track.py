"""One track for every robot: one result type, the fast evaluator chosen by the registry entry (not by
name), one problem class, and the rules stated once (segment distance, joint spacing) with derived twins."""
import dataclasses
import math
import pickle

import casadi as ca
import numpy as np
import pytest

import hexa_sym as hx
from hexa_sym.compiled.generic import RobotEvaluator
from hexa_sym.indices import GlobalIndices, LocalIndices, RobotGlobalIndices, RobotLocalIndices
from hexa_sym.problems import get
from hexa_sym.problems.hexa_problem import HexaProblem
from hexa_sym.problems.robot_problem import RobotProblem
from hexa_sym.robots import ROBOTS
from hexa_sym.robots.hexa import paper
from hexa_sym.robots.hexa.constraints import joint_spacing
from hexa_sym.robots.segments import segment_distance, segment_distance_sx
from hexa_sym.robots.sx_numpy import numpy_function

GS = "r_B=0.27,r_P=0.28,theta_B=85,theta_P=12,l_min=0.26,l_max=0.44"


def test_one_result_type_for_every_robot():
    assert RobotLocalIndices is LocalIndices and RobotGlobalIndices is GlobalIndices
    T = paper.table2_designs()[:2]
    h = hx.global_indices(T)
    g = hx.global_indices(hx.GoughStewart.parse(GS))
    assert type(h) is type(g) is GlobalIndices and (h.robot, g.robot) == ("hexa", "gough-stewart")
    # the Hexa's former fields: attributes, items and keys, from its quantities
    assert set(h.quantities) == {"alpha1_max_deg", "alpha2_min_deg", "dist_paper_min", "dist_all_min", "dist_arms_min"}
    assert h.alpha1_max_deg is h.quantities["alpha1_max_deg"] is h["alpha1_max_deg"]
    assert "dist_all_min" in h.keys() and h.keys()[-2:] == ["valid", "grid"]
    assert set(g.quantities) == {q.name for q in ROBOTS["gough-stewart"].model().quantities}
    with pytest.raises(AttributeError):
        h.eta_J = 0
    with pytest.raises(AttributeError, match="no field or quantity"):
        h.base_joint_cos                                                    # noqa: B018
    loc = hx.local_indices(T[0], [[0, 0, 0.3, 0, 0, 0]])
    assert type(loc) is LocalIndices and loc.alpha1_deg.shape == (1, 6) and loc.MJ.shape == (1, 6, 6)


def test_results_pickle_and_old_pickles_load():
    h = hx.global_indices(paper.table2_designs()[:2])
    back = pickle.loads(pickle.dumps(h))
    np.testing.assert_array_equal(back.dist_all_min, h.dist_all_min)
    # a result pickled before the one type had every quantity as a field of its own
    old = GlobalIndices.__new__(GlobalIndices)
    state = {k: getattr(h, k) for k in h.keys()}
    old.__setstate__(dict(state))
    assert set(old.quantities) == set(h.quantities) and old.robot is None
    np.testing.assert_array_equal(old.alpha2_min_deg, h.alpha2_min_deg)


class _Counting(RobotEvaluator):
    calls = 0

    def global_quantities(self, *a, **k):
        type(self).calls += 1
        return super().global_quantities(*a, **k)


def test_the_fast_evaluator_is_the_entrys_offer_not_a_name(monkeypatch):
    entry = ROBOTS["gough-stewart"]
    d = hx.GoughStewart.parse(GS)
    ref = hx.global_indices(d)
    monkeypatch.setitem(ROBOTS, "gough-stewart",
                        dataclasses.replace(entry, fast_evaluator=lambda model, backend: _Counting(model, backend)))
    got = hx.global_indices(d)
    assert _Counting.calls == 1
    np.testing.assert_array_equal(got.eta_J, ref.eta_J)
    assert ROBOTS["hexa"].fast_evaluator is not None and ROBOTS["hexa"].hand_tuned     # the compatibility flag


def test_hexa_problem_is_the_robot_problem_of_the_hexa():
    X = np.array([d.as_array() for d in paper.table2_designs()])
    for mode in ("paper", "realistic"):
        a = HexaProblem(mode=mode)
        b = get(f"hexa-{mode}")                                  # the suite builds the one problem class
        assert isinstance(a, RobotProblem) and a.constraint_names == b.constraint_names
        for x, y in zip(a.evaluate_designs(X)[:2], b.evaluate_designs(X)[:2]):
            np.testing.assert_array_equal(x, y)


def test_a_hexa_problem_pickled_before_the_one_problem_class_resumes():
    p = HexaProblem(mode="realistic", assembly="numpy")
    X = np.array([d.as_array() for d in paper.table2_designs()])
    state = p.__getstate__()
    for k in ("robot", "model", "index_floors", "_consts"):       # what a 0.2 HexaProblem did not hold
        state.pop(k)
    q = HexaProblem.__new__(HexaProblem)
    q.__setstate__(state)
    assert q.robot == "hexa" and q.evaluator is p.evaluator
    for x, y in zip(p.evaluate_designs(X)[:2], q.evaluate_designs(X)[:2]):
        np.testing.assert_array_equal(x, y)


def test_robots_without_options_or_modes_refuse_them():
    d = hx.GoughStewart.parse(GS)
    with pytest.raises(hx.InvalidOptionError, match="has no model options"):
        hx.global_indices(d, branch="in")
    with pytest.raises(hx.InvalidOptionError, match="one set of constraints"):
        RobotProblem("gough-stewart", mode="realistic")


def test_segment_distance_twin_is_its_sx_statement(rng=np.random.default_rng(5)):
    P = rng.normal(size=(4, 500, 3))
    P[2, :50], P[3, :50] = P[0, :50] + 0.1, P[1, :50] + 0.1               # parallel pairs
    x = ca.SX.sym("x", 12)
    vm = ca.Function("d", [x], [segment_distance_sx(x[0:3], x[3:6], x[6:9], x[9:12])])
    want = np.asarray(vm(np.concatenate(P, axis=-1).T)).ravel()              # CasADi's own VM
    np.testing.assert_array_equal(segment_distance(*P), want)


def test_sx_numpy_follows_c_on_the_new_operations():
    x = ca.SX.sym("x", 2)
    f = ca.Function("f", [x], [ca.vertcat(ca.fmin(x[0], x[1]), ca.fmax(x[0], x[1]), ca.if_else(x[0] < x[1], x[0], -x[1]),
                                          ca.fabs(x[0]), ca.asin(ca.fmin(ca.fmax(x[1], -1), 1)), x[0] <= x[1])])
    P = np.array([[1.0, 2.0], [2.0, 1.0], [-0.5, -0.5], [3.0, 0.25]])
    np.testing.assert_array_equal(numpy_function(f)(P), np.asarray(f(P.T)))


def test_joint_spacing_is_the_smallest_neighbour_chord():
    # independent: the joints' positions on the two circles, neighbours measured directly
    for r_B, r_P, th_P in ((0.19, 0.15, 2.094), (0.2, 0.1, 0.5), (0.25, 0.2, 1.2)):
        th_B = 2 * math.asin(r_P * math.sin(th_P / 2) / r_B)

        def ring(r, th):
            ang = np.concatenate([[k * 2 * np.pi / 3 - th / 2, k * 2 * np.pi / 3 + th / 2] for k in range(3)])
            pts = r * np.column_stack([np.cos(ang), np.sin(ang)])
            return min(np.linalg.norm(pts[i] - pts[(i + 1) % 6]) for i in range(6))

        got = joint_spacing(np.array([[r_B, r_P, th_P, 0.25, 0.4, 2700, 0.01, 0.01]]))[0]
        assert got == pytest.approx(min(ring(r_B, th_B), ring(r_P, th_P)), rel=1e-12)


@pytest.mark.parametrize("robot", ["gough-stewart", "delta"])
def test_pose_constraints_of_any_robot_are_one_pose_grids(robot):
    from hexa_sym.indices.capability import pose_constraints
    from hexa_sym.workspace import Grid
    entry = ROBOTS[robot]
    d, m = entry.design.parse(entry.example), entry.model()
    c = np.asarray(m.workspace_centre, float)
    rot = (0.0, 0.0, 0.0) if m.translational else (0.1, -0.05, 0.2)
    q = np.array([[*c, 0, 0, 0], [c[0] + 0.04, c[1] - 0.03, c[2] + 0.02, *rot], [c[0], c[1], c[2] + 3 * m.domain_side, 0, 0, 0]])
    G = pose_constraints(d, q)
    assert G.shape == (3, len(hx.constraint_values(d, grid=m.task_grid).names))
    for k in range(3):                     # the grid path on a grid of that one pose
        one = hx.constraint_values(d, grid=Grid("one", q[k:k + 1], np.ones(1), side=m.domain_side)).G[0]
        np.testing.assert_array_equal(G[k], one)
    assert (G[2] > 0).any()                # far out of reach
