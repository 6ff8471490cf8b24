"""Tests of the ε-constraint IPOPT reference front (hexa_sym.optim.eps_ipopt)."""
from __future__ import annotations

import casadi as ca
import moocore
import numpy as np
import pytest

from hexa_sym.constraints import ConstraintLimits
from hexa_sym.errors import InvalidOptionError
from hexa_sym.optim.eps_ipopt import (
    SUCCESS_STATUSES,
    IndexEngine,
    _EngineCallback,
    _nondominated,
    _to_scaled,
    eps_constraint_front,
)
from hexa_sym.optim.result import OptimizeResult
from hexa_sym.paper import TABLE2
from hexa_sym.problem import HexaProblem
from hexa_sym.workspace import make_grid

#: minimised objectives (−η_J, −η_M) are compared against this point
HV_REF = np.array([-0.40, -0.060])

#: Table 2 point 60, a mid-box design and a θ_P = 108.5° design of the realistic front (there the pairs on
#: the mirror plane y = 0 nearly cross)
GRADIENT_DESIGNS = [TABLE2[4, 3:], np.array([0.22, 0.12, 70.0, 0.20, 0.33]),
                    np.array([0.19, 0.15, 108.52, 0.25, 0.399])]


def _central_differences(f, u, h):
    cols = []
    for j in range(len(u)):
        e = np.zeros_like(u)
        e[j] = h
        cols.append((f(u + e) - f(u - e)) / (2 * h))
    return np.column_stack(cols)


@pytest.fixture(scope="module")
def grid():
    return make_grid("paper")


@pytest.fixture(scope="module")
def small_sweep():
    """5 levels of the η_M sweep on the paper problem (a few seconds)."""
    return eps_constraint_front(n_levels=5)


@pytest.fixture(scope="module")
def table2_F():
    F, G, _ = HexaProblem(backend="casadi").evaluate_designs(TABLE2[:, 3:])
    assert (G <= 0).all(), "the Table 2 designs are feasible in the paper mode"
    return -F


# ----------------------------------------------------------------------------- derivatives
@pytest.mark.parametrize("smoothing", [0.0, 1e-3])
def test_callback_jacobian_matches_central_differences(grid, smoothing):
    """The Callback's Jacobian, as CasADi uses it, equals central differences of the Callback (rel. 1e-5)."""
    engine = IndexEngine(grid.poses, smoothing=smoothing)
    cb = _EngineCallback("test_spectra", engine)
    u = ca.MX.sym("u", 5)
    jac = ca.Function("spectra_jacobian", [u], [ca.jacobian(cb(u), u)])
    val = ca.Function("spectra", [u], [cb(u)])
    for x in GRADIENT_DESIGNS:
        u0 = np.clip(_to_scaled(x), 0.01, 0.99)
        J = np.asarray(jac(u0))
        fd = _central_differences(lambda v: np.asarray(val(v)).ravel(), u0, 1e-6)
        assert J.shape == (4 * grid.n, 5)
        np.testing.assert_allclose(J, fd, rtol=1e-5, atol=1e-5 * np.abs(J).max())
    assert engine.n_jac == len(GRADIENT_DESIGNS)       # CasADi used the Callback's own Jacobian


@pytest.mark.parametrize("smoothing", [0.0, 1e-3])
def test_eta_gradient_matches_central_differences(grid, smoothing):
    """∇η_J and ∇η_M assembled by CasADi from the Callback (what IPOPT gets) against central differences."""
    engine = IndexEngine(grid.poses, smoothing=smoothing)
    cb = _EngineCallback("test_spectra_eta", engine)
    N, w = grid.n, ca.DM(grid.weights)
    u = ca.MX.sym("u", 5)
    out = cb(u)
    eta = ca.vertcat(ca.dot(w, out[N:2 * N] / out[0:N]), ca.dot(w, out[3 * N:4 * N] / out[2 * N:3 * N]))
    f = ca.Function("eta", [u], [eta, ca.jacobian(eta, u)])
    for x in GRADIENT_DESIGNS:
        u0 = np.clip(_to_scaled(x), 0.01, 0.99)
        G = np.asarray(f(u0)[1])
        fd = _central_differences(lambda v: np.asarray(f(v)[0]).ravel(), u0, 1e-6)
        np.testing.assert_allclose(G, fd, rtol=1e-5, atol=1e-5 * np.abs(G).max())


def test_engine_reproduces_exact_indices(grid):
    """With smoothing 0 the engine's η equal the exact evaluator's; smoothing only lowers them, a little."""
    X = TABLE2[[0, 4, 8], 3:]
    _, _, ix = HexaProblem(backend="casadi").evaluate_designs(X)
    exact_eng, smooth_eng = IndexEngine(grid.poses), IndexEngine(grid.poses, smoothing=1e-3)
    for i, x in enumerate(X):
        r = exact_eng.inv_cond(_to_scaled(x))
        np.testing.assert_allclose(grid.weights @ r.T, [ix.eta_J[i], ix.eta_M[i]], rtol=1e-12)
        rs = smooth_eng.inv_cond(_to_scaled(x))
        assert np.all(rs <= r * (1 + 1e-12))
        np.testing.assert_allclose(grid.weights @ rs.T, grid.weights @ r.T, rtol=1e-3)


# ----------------------------------------------------------------------------- the sweep
def test_small_sweep_front(small_sweep, table2_F):
    res = small_sweep
    assert isinstance(res, OptimizeResult)
    assert res.algo == "eps-ipopt" and res.seed is None
    assert len(res.X) >= 5
    # F is the exact re-evaluation and the front is feasible
    F, G, _ = HexaProblem().evaluate_designs(res.X)
    np.testing.assert_array_equal(-F, res.F)
    assert (G <= 0).all() and (res.G <= 0).all()
    # mutually non-dominated
    assert moocore.is_nondominated(-res.F, keep_weakly=False).all()
    # no front point is dominated by a Table 2 design (re-evaluated by our model) ...
    for f in res.F:
        assert not np.any(np.all(table2_F >= f, axis=1) & np.any(table2_F > f, axis=1))
    # ... and the front covers more than they do, even with 5 levels
    assert moocore.hypervolume(-res.F, ref=HV_REF) > moocore.hypervolume(-table2_F, ref=HV_REF)
    # the extremes span at least the paper's range
    assert res.F[:, 0].max() >= table2_F[:, 0].max() and res.F[:, 1].max() >= table2_F[:, 1].max()
    # sorted by decreasing η_M
    assert np.all(np.diff(res.F[:, 1]) <= 0)


def test_statuses_and_evaluation_count(small_sweep):
    res = small_sweep
    pts = res.info["points"]
    kinds = [p["sweep"] for p in pts]
    assert kinds.count("eta_M") == 5 and kinds.count("extreme_J") == 3 and kinds.count("extreme_M") == 3
    assert res.info["statuses"] == [p["status"] for p in pts]
    for p in pts:
        assert isinstance(p["status"], str) and p["iterations"] >= 0 and p["time"] >= 0
        assert p["success"] == (p["status"] in SUCCESS_STATUSES)
        assert p["attempts"] and p["n_jac_evals"] > 0
    on_front = [p for p in pts if p["on_front"]]
    assert len(on_front) == len(res.X)
    assert all(p["success"] and p["feasible"] for p in on_front)
    assert res.n_evals == res.info["n_fun_evals"] + res.info["n_jac_evals"] + res.info["n_exact_evals"]
    # one exact evaluation per solve plus the screened starts
    assert res.info["n_exact_evals"] == len(pts) + 64
    n_hist = [h["n_evals"] for h in res.history]
    assert len(n_hist) == len(pts) and np.all(np.diff(n_hist) > 0) and n_hist[-1] <= res.n_evals


def test_deterministic(small_sweep):
    again = eps_constraint_front(n_levels=5)
    np.testing.assert_array_equal(again.X, small_sweep.X)
    np.testing.assert_array_equal(again.F, small_sweep.F)
    assert again.n_evals == small_sweep.n_evals
    assert again.info["statuses"] == small_sweep.info["statuses"]


def test_realistic_mode_and_mirror_sweep():
    """All 15 rod pairs and the joint spacing: θ_P is pushed off 120° and the front is exactly feasible."""
    res = eps_constraint_front(n_levels=3, mode="realistic", sweep="both", n_extreme_starts=1)
    assert {p["sweep"] for p in res.info["points"]} >= {"eta_M", "eta_J"}
    assert len(res.X) >= 3 and res.info["n_failed"] == 0
    F, G, _ = HexaProblem(mode="realistic").evaluate_designs(res.X)
    np.testing.assert_array_equal(-F, res.F)
    assert (G <= 0).all()
    assert np.all(res.X[:, 2] < 115.0)
    assert moocore.is_nondominated(-res.F, keep_weakly=False).all()


def test_failures_are_flagged_not_dropped():
    """Impossible rod clearance: every solve succeeds in IPOPT but fails the exact check and is reported."""
    res = eps_constraint_front(n_levels=2, limits=ConstraintLimits(rod_clearance=0.5), n_extreme_starts=1,
                               n_starts=8)
    pts = res.info["points"]
    assert len(pts) == 4                      # two extremes and two levels (no lexicographic step)
    assert all(not p["feasible"] and "rod_distance" in p["violated"] for p in pts)
    assert len(res.X) == 0 and res.F.shape == (0, 2) and res.G is None
    assert res.info["n_failed"] == len(pts)


def test_solver_failures_are_flagged():
    res = eps_constraint_front(n_levels=2, ipopt_options={"max_iter": 1}, retries=0, n_extreme_starts=1,
                               n_starts=8)
    pts = res.info["points"]
    assert all(p["status"] == "Maximum_Iterations_Exceeded" and not p["success"] for p in pts)
    assert len(res.X) == 0 and res.info["n_failed"] == len(pts)


def test_nondominated_filter_ties():
    F = np.array([[0.45, 0.068], [0.45 * (1 + 1e-12), 0.066], [0.43, 0.08], [0.43, 0.08], [0.44, 0.07],
                  [0.42, 0.079]])
    keep = _nondominated(F)
    np.testing.assert_array_equal(keep, [True, False, True, False, True, False])


@pytest.mark.parametrize("kwargs", [dict(sweep="eta_J"), dict(mode="loose"), dict(n_levels=1),
                                    dict(smoothing=-1.0), dict(x0=[0.2, 0.15, 120.0])])
def test_invalid_options(kwargs):
    with pytest.raises(InvalidOptionError):
        eps_constraint_front(**kwargs)
