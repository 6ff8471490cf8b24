"""Two-objective fronts by sorted sweeps (optim/moba/fronts.py) against moocore, bit for bit; the moba
result and the runner's archive taken from the algorithm's arrays against pymoo's and the runner's own merge."""
from __future__ import annotations

import moocore
import numpy as np
import pytest
from pymoo.core.algorithm import Algorithm

from hexa_sym import problems
from hexa_sym.optim import optimize
from hexa_sym.optim.runs import loop
from hexa_sym.optim.runs.loop import BudgetTermination
from hexa_sym.optim.algorithms.moba import AdaptiveMOBA
from hexa_sym.optim.algorithms.moba.fronts import hv_contributions_2d, merge_front, staircase_order


def _front(rng, n, scale):
    A = rng.integers(0, scale, (n, 2)).astype(float)
    return A[moocore.is_nondominated(A, keep_weakly=False)] if n else A.reshape(0, 2)


@pytest.mark.parametrize("scale", [3, 12, 10**6])
def test_merge_front_is_moocores_nondominated_of_the_union(scale):
    """Integer grids give ties, duplicates of old and of new points, new points dominating runs of old ones."""
    rng = np.random.default_rng(scale)
    for _ in range(400):
        A = _front(rng, int(rng.integers(0, 60)), scale)
        P = rng.integers(0, scale, (int(rng.integers(0, 80)), 2)).astype(float)
        if len(A) and len(P) and rng.random() < 0.4:
            P[: min(len(P), len(A))] = A[rng.integers(0, len(A), min(len(P), len(A)))]    # exact duplicates
        ref = moocore.is_nondominated(np.vstack([A, P]), keep_weakly=False)
        keep, new = merge_front(A, P, staircase_order(A) if rng.random() < 0.5 else None)
        assert np.array_equal(keep, ref[:len(A)]) and np.array_equal(new, np.flatnonzero(ref[len(A):]))


def test_merge_front_falls_back_to_moocore():
    """Three objectives, non-finite values, an old set that is no staircase: moocore's answer each time."""
    rng = np.random.default_rng(0)
    A3 = rng.random((30, 3))
    A3 = A3[moocore.is_nondominated(A3)]
    P3 = rng.random((10, 3))
    ref = moocore.is_nondominated(np.vstack([A3, P3]), keep_weakly=False)
    keep, new = merge_front(A3, P3)
    assert np.array_equal(keep, ref[:len(A3)]) and np.array_equal(new, np.flatnonzero(ref[len(A3):]))
    A = _front(rng, 40, 10**6)
    P = np.array([[np.nan, 0.0], [-np.inf, 5.0], [1.0, 1.0]])
    assert staircase_order(np.vstack([A, A[:1]])) is None
    ref = moocore.is_nondominated(np.vstack([A, P]), keep_weakly=False)
    keep, new = merge_front(A, P)
    assert np.array_equal(keep, ref[:len(A)]) and np.array_equal(new, np.flatnonzero(ref[len(A):]))


def test_hv_contributions_2d_are_moocores_bits():
    rng = np.random.default_rng(1)
    for k in [2, 3, 17, 400]:
        for _ in range(20):
            P = rng.random((k, 2)) ** rng.uniform(0.2, 5.0)
            P = P[moocore.is_nondominated(P, keep_weakly=False)]
            if len(P) < 2:
                continue
            ref = P.max(axis=0) + rng.uniform(0.0, 0.2, 2)
            assert np.array_equal(hv_contributions_2d(P, ref), moocore.hv_contributions(P, ref=ref))
            assert np.array_equal(hv_contributions_2d(P, ref, staircase_order(P)), moocore.hv_contributions(P, ref=ref))
    P = np.array([[0.0, 1.0], [0.5, 0.5], [0.5, 0.5], [1.0, 0.0]])        # duplicates: moocore's answer
    assert np.array_equal(hv_contributions_2d(P, np.array([2.0, 2.0])), moocore.hv_contributions(P, ref=[2.0, 2.0]))


def test_moba_result_from_arrays_equals_pymoos():
    problem = problems.get("hexa-paper")
    alg = AdaptiveMOBA(budget=1500)
    alg.setup(problem, termination=BudgetTermination(1500), seed=2, verbose=False)
    while alg.has_next():
        infills = alg.ask()
        alg.evaluator.eval(problem, infills, algorithm=alg)
        alg.tell(infills=infills)
    a, b = alg.result(), Algorithm.result(alg)
    assert a.opt is b.opt and len(a.X) > 5
    for key in ("X", "F", "CV", "G", "H"):
        x, y = getattr(a, key), getattr(b, key)
        assert x.shape == y.shape and x.dtype == y.dtype and np.array_equal(x, y), key


@pytest.mark.parametrize("options", [{}, {"archive_size": 25}])
def test_runner_takes_the_moba_archive_it_would_merge(monkeypatch, options):
    """Same snapshots (the runner's archive merged with part of a generation), history and front, with and
    without the runner's own merge."""
    kw = dict(budget=1300, seed=3, problem="hexa-paper", snapshots=[700, 1001, 1299], **options)
    fast = optimize("moba", **kw)
    monkeypatch.setattr(loop, "_own_archive", lambda alg: None)
    slow = optimize("moba", **kw)
    assert np.array_equal(fast.X, slow.X) and np.array_equal(fast.F, slow.F)
    assert [h["hypervolume"] for h in fast.history] == [h["hypervolume"] for h in slow.history]
    assert [h["n_front"] for h in fast.history] == [h["n_front"] for h in slow.history]
    snaps = fast.info["snapshots"]
    assert sorted(snaps, key=int) == ["700", "1001", "1299"] and len(snaps["1299"]["F"]) > 5
    for b, s in snaps.items():
        assert np.array_equal(s["X"], slow.info["snapshots"][b]["X"]) and np.array_equal(s["F"], slow.info["snapshots"][b]["F"])


def _steps(alg, problem, n):
    for _ in range(n):
        infills = alg.ask()
        alg.evaluator.eval(problem, infills, algorithm=alg)
        alg.tell(infills=infills)


def test_pickled_mid_run_continues_identically():
    """The archive's staircase order travels with the archive (one pickle keeps them together)."""
    import pickle
    problem = problems.get("hexa-paper")
    alg = AdaptiveMOBA(budget=3000)
    alg.setup(problem, termination=BudgetTermination(3000), seed=4, verbose=False)
    _steps(alg, problem, 20)
    copy = pickle.loads(pickle.dumps(alg))
    assert copy._order_cache[0] is copy._archive_arrays[1] and "_last" not in copy.evaluator.__dict__
    _steps(alg, copy.problem, 15)
    _steps(copy, copy.problem, 15)
    for x, y in zip(alg.archive_arrays(), copy.archive_arrays()):
        assert np.array_equal(x, y)
    assert np.array_equal(alg._arch_stag, copy._arch_stag) and alg.evaluator.n_eval == copy.evaluator.n_eval


def test_evaluator_hands_over_arrays_only_of_a_population_evaluated_whole():
    from hexa_sym.optim.algorithms.moba.arrays import ArrayEvaluator, member_arrays, new_population
    problem = problems.get("hexa-paper")
    xl, xu = problem.bounds()
    X = xl + (xu - xl) * np.random.default_rng(0).random((6, problem.n_var))
    ev, pop = ArrayEvaluator(), new_population(X)
    ev.eval(problem, pop)
    got = ev.take_arrays(pop)
    for a, b in zip(got, member_arrays(pop)):
        assert np.array_equal(a, b)
    assert ev.take_arrays(pop) is None                       # handed over once
    more = new_population(np.vstack([X[:2], X[:3]]))
    more = type(pop).merge(pop[:2], more[2:])                # two members evaluated already
    ev.eval(problem, more)
    assert ev.take_arrays(more) is None and ev.n_eval == 9
