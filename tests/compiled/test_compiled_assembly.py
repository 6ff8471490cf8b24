"""The compiled constraint assembly (``hexa_eval_problem``) against the numpy one (``evaluate_constraints``).

Two implementations of the same rule, C in one call against numpy from the global indices: they must agree
exactly (same operations in the same order, no contraction), on designs that are feasible, infeasible by
every constraint, outside the bounds, and that do not exist at all.
"""
import numpy as np
import pytest

from hexa_sym.compiled.evaluator import GLOBAL_FIELDS
from hexa_sym.errors import InvalidOptionError
from hexa_sym.indices.constraints import ConstraintLimits
from hexa_sym.problems.hexa_problem import HexaProblem


def _designs(problem, n=3000, seed=3):
    rng = np.random.default_rng(seed)
    X = problem.xl + (problem.xu - problem.xl) * rng.uniform(-0.3, 1.3, (n, 5))   # some outside the bounds
    X[::97, 1] = np.nan          # not finite
    X[::101, 0] = -0.1           # negative r_B: does not exist
    X[::103, 2] = 200.0          # theta_P beyond 180 deg
    X[::107, 3] = np.inf
    X[::109, 1] = X[::109, 0] * 1.5    # r_P sin(theta_P/2) > r_B for most theta_P: theta_B does not exist
    X[:8] = [[0.1912, 0.1498, 119.9891, 0.25, 0.4162]] * 8      # the paper's Table 2 design (feasible)
    return X


@pytest.mark.parametrize("mode", ["paper", "realistic"])
def test_compiled_assembly_equals_numpy(mode):
    limits = ConstraintLimits(rod_clearance=0.03, min_inv_kM=0.05)
    fast = HexaProblem(mode=mode, limits=limits)
    ref = HexaProblem(mode=mode, limits=limits, assembly="numpy")
    if fast.evaluator.backend != "compiled":
        pytest.skip("no C compiler")
    X = _designs(fast)
    Fa, Ga, ia = fast.evaluate_designs(X)
    Fb, Gb, ib = ref.evaluate_designs(X)
    assert np.array_equal(Fa, Fb) and np.array_equal(Ga, Gb)
    assert np.array_equal(ia.valid, ib.valid)
    for k in GLOBAL_FIELDS:
        assert np.array_equal(getattr(ia, k), getattr(ib, k), equal_nan=True), k
    # the sample exercises every column on both sides of its limit, and the penalty of missing values
    assert ((Ga <= 0).all(axis=1)).any()
    assert (Ga > 0).any(axis=0).all() and (Ga < 0).any(axis=0).all()
    assert (Ga == 1.0).any(axis=0)[[0, 2, 3]].all() and (~ia.valid).sum() > 50
    assert np.isfinite(Ga).all() and np.isfinite(Fa).all()


def test_compiled_assembly_small_calls_and_threads():
    """A call of one design, or designs split over threads, gives the rows of one bulk call."""
    fast = HexaProblem(n_threads=1)
    X = _designs(fast, n=200, seed=5)
    F, G, _ = fast.evaluate_designs(X)
    rows = [fast.evaluate_designs(x) for x in X[:20]]
    assert np.array_equal(np.vstack([r[0] for r in rows]), F[:20])
    assert np.array_equal(np.vstack([r[1] for r in rows]), G[:20])
    threaded = HexaProblem(n_threads=3)
    F3, G3, _ = threaded.evaluate_designs(X)
    assert np.array_equal(F3, F) and np.array_equal(G3, G)


def test_assembly_option_checked():
    with pytest.raises(InvalidOptionError, match="assembly"):
        HexaProblem(assembly="fortran")
