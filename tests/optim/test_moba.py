"""Tests of the generic multi-objective Bees Algorithm (hexa_sym.optim.algorithms.moba)."""
from __future__ import annotations

import copy
import logging
import pickle

import moocore
import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.callback import Callback
from pymoo.core.problem import Problem
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from hexa_sym.optim.algorithms.moba import (
    MOBA,
    NonDominatedTermination,
    constrained_dominates,
    constrained_nondominated,
    constrained_sort,
    moba_termination,
)

log = logging.getLogger(__name__)

#: a small configuration: 50 initial evaluations, then 20*10 + 30 = 230 per iteration
SMALL = dict(n=50, m=20, nsp=10)
SMALL_PER_IT = 230


class EvalLog(Callback):
    """Record n_eval and archive size after every iteration."""

    def __init__(self):
        super().__init__()
        self.n_eval: list[int] = []
        self.n_nds: list[int] = []

    def notify(self, algorithm):
        self.n_eval.append(algorithm.evaluator.n_eval)
        self.n_nds.append(len(algorithm.pareto_archive))


def assert_mutually_nondominated(F):
    F = np.asarray(F, dtype=float)
    assert moocore.is_nondominated(F, keep_weakly=False).all()


@pytest.fixture(scope="module")
def zdt1():
    return get_problem("zdt1", n_var=5)


# ----------------------------------------------------------------------------- helpers


def test_constrained_domination_rules():
    F = np.array([[1.0, 1.0], [0.0, 0.0], [2.0, 2.0], [0.5, 2.0]])
    CV = np.array([0.0, 1.0, 0.5, 0.0])
    # feasible beats infeasible; smaller CV beats larger; Pareto among feasible
    assert constrained_dominates(F[[0]], CV[[0]], F[1], CV[1]).all()
    assert constrained_dominates(F[[2]], CV[[2]], F[1], CV[1]).all()
    assert not constrained_dominates(F[[1]], CV[[1]], F[0], CV[0]).any()
    assert not constrained_dominates(F[[3]], CV[[3]], F[0], CV[0]).any()
    assert constrained_nondominated(F, CV).tolist() == [True, False, False, True]
    assert constrained_nondominated(F[[1, 2]], CV[[1, 2]]).tolist() == [False, True]
    order, rank, _ = constrained_sort(F, CV, np.random.default_rng(0))
    assert set(order[:2]) == {0, 3} and order[2] == 2 and order[3] == 1
    assert rank.tolist() == [0, 2, 1, 0]


# ----------------------------------------------------------------------------- seeding


def test_seeded_determinism(zdt1):
    def run(seed):
        return minimize(zdt1, MOBA(**SMALL), ("n_eval", 2000), seed=seed)

    a, b, c = run(1), run(1), run(2)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    assert a.F.shape != c.F.shape or not np.array_equal(a.F, c.F)


# ----------------------------------------------------------------------------- budget


def test_evaluation_count_and_budget(zdt1):
    """n_eval = n + k (m nsp + n - m) exactly; ("n_eval", B) stops at B <= n_eval < B + one iteration."""
    budget = 3000
    cb = EvalLog()
    res = minimize(zdt1, MOBA(**SMALL), ("n_eval", budget), seed=3, callback=cb)
    n_eval = res.algorithm.evaluator.n_eval
    assert cb.n_eval[0] == SMALL["n"]
    assert np.all(np.diff(cb.n_eval) == SMALL_PER_IT)
    assert res.algorithm.n_evals_per_iteration == SMALL_PER_IT
    assert budget <= n_eval < budget + SMALL_PER_IT
    assert cb.n_eval[-2] < budget  # it stopped after the first iteration reaching the budget

    # budget-exact use: ask for B - per_iteration + 1 to never exceed B
    res = minimize(zdt1, MOBA(**SMALL), ("n_eval", budget - SMALL_PER_IT + 1), seed=3)
    assert res.algorithm.evaluator.n_eval <= budget

    res = minimize(zdt1, MOBA(**SMALL), ("n_gen", 5), seed=3)
    assert res.algorithm.evaluator.n_eval == SMALL["n"] + 4 * SMALL_PER_IT


def test_time_termination_and_callback(zdt1):
    cb = EvalLog()
    res = minimize(zdt1, MOBA(**SMALL), moba_termination(max_time=0.3), seed=1, callback=cb)
    assert len(cb.n_eval) == res.algorithm.n_iter - 1
    assert res.exec_time >= 0.3


# ----------------------------------------------------------------------------- ND termination


def test_nondominated_termination(zdt1):
    K = 150
    cb = EvalLog()
    res = minimize(zdt1, MOBA(**SMALL), moba_termination(n_nondominated=K, n_max_evals=50_000), seed=1, callback=cb)
    assert len(res.F) >= K
    assert cb.n_nds[-1] >= K and all(k < K for k in cb.n_nds[:-1])
    assert res.algorithm.evaluator.n_eval < 50_000
    assert_mutually_nondominated(res.F)

    # on its own, and the evaluation cap wins when K is out of reach
    res = minimize(zdt1, MOBA(**SMALL), NonDominatedTermination(60), seed=2)
    assert len(res.F) >= 60
    res = minimize(zdt1, MOBA(**SMALL), moba_termination(n_nondominated=10**6, n_max_evals=1000), seed=2)
    assert 1000 <= res.algorithm.evaluator.n_eval < 1000 + SMALL_PER_IT

    with pytest.raises(ValueError):
        minimize(zdt1, MOBA(**SMALL, archive_size=20), NonDominatedTermination(30), seed=2)


# ----------------------------------------------------------------------------- quality


@pytest.mark.slow
def test_zdt1_hypervolume_close_to_nsga2(zdt1):
    """Same budget (<= 20000 evaluations), seed 1, ref point (1.1, 1.1).

    Measured (pymoo 0.6.2): NSGA-II (pop 100) 0.8705; MOBA Table 1 sizes with
    ngh_rel=0.3: 0.8692 (19770 evaluations); with the generic default ngh_rel=0.1: 0.8242.
    """
    ref = [1.1, 1.1]
    budget = 20_000
    hv_nsga2 = moocore.hypervolume(minimize(zdt1, NSGA2(pop_size=100), ("n_eval", budget), seed=1).F, ref=ref)
    out = {}
    for label, kw in {"ngh_rel=0.3": dict(ngh_rel=0.3), "default": {}}.items():
        alg = MOBA(**kw)
        res = minimize(zdt1, alg, ("n_eval", budget - alg.n_evals_per_iteration + 1), seed=1)
        assert res.algorithm.evaluator.n_eval <= budget
        assert_mutually_nondominated(res.F)
        out[label] = moocore.hypervolume(res.F, ref=ref)
    log.info("ZDT1 HV at %d evals: NSGA-II %.4f, MOBA %s", budget, hv_nsga2, out)
    assert out["ngh_rel=0.3"] >= 0.97 * hv_nsga2
    assert out["default"] >= 0.90 * hv_nsga2


def test_three_objectives():
    problem = get_problem("dtlz2", n_obj=3)
    res = minimize(problem, MOBA(), ("n_eval", 8000), seed=1)
    assert res.F.shape[1] == 3 and len(res.F) > 50
    assert_mutually_nondominated(res.F)
    assert moocore.hypervolume(res.F, ref=[1.1] * 3) > 0.45  # optimum 0.8074, NSGA-II ~0.69 at 10k


# ----------------------------------------------------------------------------- constraints


@pytest.mark.parametrize("name", ["tnk", "osy"])
def test_constrained_archive_feasible(name):
    problem = get_problem(name)
    res = minimize(problem, MOBA(**SMALL), ("n_eval", 4000), seed=1)
    assert res.X is not None and len(res.X) > 5
    assert np.all(res.CV <= 0.0)
    G = problem.evaluate(res.X, return_values_of=["G"])
    assert np.all(G <= 0.0)
    assert_mutually_nondominated(res.F)
    assert np.all(res.X >= problem.xl) and np.all(res.X <= problem.xu)


class _NeverFeasible(Problem):
    def __init__(self):
        super().__init__(n_var=2, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = np.column_stack([x[:, 0], 1.0 - x[:, 0]])
        out["G"] = 1.0 + x[:, 1]  # > 0 everywhere, smallest at x1 = 0


def test_no_feasible_solution():
    problem = _NeverFeasible()
    res = minimize(problem, MOBA(n=20, m=5, nsp=4), ("n_gen", 4), seed=1)
    assert res.X is None and res.F is None
    res = minimize(problem, MOBA(n=20, m=5, nsp=4), ("n_gen", 4), seed=1, return_least_infeasible=True)
    assert res.X is not None and 1.0 <= res.CV[0] < 1.05


# ----------------------------------------------------------------------------- checkpointing


def test_pickle_mid_run_resumes_identically(zdt1):
    def fresh():
        alg = MOBA(**SMALL, shrink=0.9, abandon=True, stlim=2)
        alg.setup(zdt1, termination=("n_eval", 3000), seed=7)
        return alg

    ref = fresh()
    while ref.has_next():
        ref.next()
    ref_res = ref.result()

    alg = fresh()
    for _ in range(4):
        alg.next()
    alg = pickle.loads(pickle.dumps(alg))
    alg = copy.deepcopy(alg)
    while alg.has_next():
        alg.next()
    res = alg.result()
    assert alg.evaluator.n_eval == ref.evaluator.n_eval
    np.testing.assert_array_equal(res.X, ref_res.X)
    np.testing.assert_array_equal(res.F, ref_res.F)


def test_ask_tell_matches_run(zdt1):
    res_run = minimize(zdt1, MOBA(**SMALL), ("n_gen", 6), seed=5)

    alg = MOBA(**SMALL)
    alg.setup(zdt1, termination=("n_gen", 6), seed=5)
    while alg.has_next():
        pop = alg.ask()
        alg.evaluator.eval(zdt1, pop)
        alg.tell(infills=pop)
        if alg.n_iter == 3:
            alg = pickle.loads(pickle.dumps(alg))
    np.testing.assert_array_equal(alg.result().F, res_run.F)


# ----------------------------------------------------------------------------- options


def test_neighbourhood_radius_and_bounds(zdt1):
    ngh = np.array([0.01, 0.02, 0.03, 0.04, 0.05])
    alg = MOBA(**SMALL, ngh=ngh)
    alg.setup(zdt1, termination=("n_gen", 10), seed=1)
    pop = alg.ask()
    alg.evaluator.eval(zdt1, pop)
    alg.tell(infills=pop)
    off = alg.ask()
    centres = alg._sites.get("X")
    X = off.get("X")
    bees = X[: SMALL["m"] * SMALL["nsp"]].reshape(SMALL["m"], SMALL["nsp"], -1)
    assert np.all(np.abs(bees - centres[:, None, :]) <= ngh + 1e-15)
    assert np.all(X >= zdt1.xl) and np.all(X <= zdt1.xu)
    assert len(off) == SMALL_PER_IT

    with pytest.raises(ValueError):
        MOBA(ngh=0.1, ngh_rel=0.1)
    with pytest.raises(ValueError):
        MOBA(ngh=[0.1, 0.2]).setup(zdt1)
    rel = MOBA(ngh_rel=0.25)
    rel.setup(get_problem("bnh"))
    np.testing.assert_allclose(rel.ngh0, [1.25, 0.75])


def test_shrink_and_abandon(zdt1):
    cb = EvalLog()
    alg = MOBA(**SMALL, shrink=0.5, abandon=True, stlim=2)
    res = minimize(zdt1, alg, ("n_eval", 4000), seed=1, callback=cb)
    assert np.all(np.diff(cb.n_eval) == SMALL_PER_IT)
    assert_mutually_nondominated(res.F)
    radii = np.array([ind.get("ngh") for ind in res.algorithm.pop])
    assert radii.min() < res.algorithm.ngh0.min()  # some site shrank
    assert SMALL["m"] <= len(res.algorithm.pop) <= SMALL["n"]  # abandoned sites leave the population


def test_archive_cap(zdt1):
    free = minimize(zdt1, MOBA(**SMALL), ("n_eval", 6000), seed=4)
    capped = minimize(zdt1, MOBA(**SMALL, archive_size=40), ("n_eval", 6000), seed=4)
    assert len(free.F) > 40 and len(capped.F) == 40
    assert_mutually_nondominated(capped.F)
    # the cap does not perturb the search: same extremes found
    np.testing.assert_array_equal(free.F.min(axis=0), capped.F.min(axis=0))


def test_user_sampling_is_used_and_padded(zdt1):
    X0 = np.full((5, 5), 0.25)
    X0[:, 0] = np.linspace(0.0, 1.0, 5)
    alg = MOBA(**SMALL, sampling=X0)
    alg.setup(zdt1, termination=("n_gen", 2), seed=1)
    pop = alg.ask()
    assert len(pop) == SMALL["n"]
    np.testing.assert_array_equal(pop.get("X")[:5], X0)
