"""The compiled problem call of the contract robots (``robot_eval_problem``) against the numpy assembly
(``robot_global_indices`` + ``robot_constraint_matrix``).

Two implementations of the same rule, C in one call against numpy from the global indices: they must agree
bit for bit (same operations in the same order, no contraction), on designs feasible and infeasible by every
column, outside the bounds, with non-finite values, and that do not exist at all. Every registered robot that
goes through the generic evaluator (not the one with a hand-tuned path) is tested, on its own task grid.
"""
import pickle

import numpy as np
import pytest

from hexa_sym.compiled.generic import global_fields
from hexa_sym.errors import InvalidOptionError
from hexa_sym.indices.constraints import MISSING_PENALTY
from hexa_sym.problems.robot_problem import RobotProblem
from hexa_sym.robots import ROBOTS

CONTRACT = [name for name, entry in ROBOTS.items() if not entry.hand_tuned]


def _problems(robot, **kw):
    grid = ROBOTS[robot].model().task_grid
    fast = RobotProblem(robot, grid=grid, **kw)
    if fast._compiled_designs(fast.xl[None, :]) is None:
        pytest.skip("no C compiler")
    return fast, RobotProblem(robot, grid=grid, assembly="numpy", **kw)


def _designs(problem, robot, n=2000, seed=3):
    """Designs of every kind: around the robot's example design (many feasible, each column violated by some),
    uniform over a box 30 % wider than the bounds, and rows that are not finite or do not exist."""
    rng = np.random.default_rng(seed)
    entry, m = ROBOTS[robot], problem.model
    x0 = entry.design.parse(entry.example).params()[:problem.n_var] / np.array([v.to_model for v in m.variables])
    near = x0 * (1 + 0.15 * rng.standard_normal((n // 2, problem.n_var)))
    wide = problem.xl + (problem.xu - problem.xl) * rng.uniform(-0.3, 1.3, (n - n // 2, problem.n_var))
    X = np.vstack([near, wide])
    X[::97, 1] = np.nan
    X[::101, 0] = -0.1                # a negative length: does not exist
    X[::103, -1] = np.inf
    X[::107, 2] = -np.inf
    X[::109] *= -1.0                  # every variable negative
    X[1::113, 0] = 0.0                # a zero length (a strict rule broken at its boundary)
    return X


@pytest.mark.parametrize("robot", CONTRACT)
def test_compiled_assembly_equals_numpy(robot):
    fast, ref = _problems(robot)
    X = _designs(fast, robot)
    Fa, Ga, ia = fast.evaluate_designs(X)
    Fb, Gb, ib = ref.evaluate_designs(X)
    assert Fa.shape == Fb.shape and Ga.shape == Gb.shape == (len(X), len(fast.constraint_names))
    assert Fa.tobytes() == Fb.tobytes() and Ga.tobytes() == Gb.tobytes()      # bit for bit
    assert np.array_equal(ia.valid, ib.valid)
    for k in global_fields(fast.model):
        a = ia.quantities[k] if k in ia.quantities else getattr(ia, k)
        b = ib.quantities[k] if k in ib.quantities else getattr(ib, k)
        assert np.array_equal(a, b, equal_nan=True), k
    assert (ia.grid, ia.robot) == (ib.grid, ib.robot)
    # the sample exercises every column on both sides of its limit, the penalty of missing values, and
    # feasible designs (reach is max(-reach_min, 1 - frac): 0 at best)
    assert (Ga <= 0).all(axis=1).sum() > 20
    assert (Ga > 0).any(axis=0).all() and (Ga <= 0).any(axis=0).all()
    cols = [k for k, name in enumerate(fast.constraint_names) if name != "reach"]
    assert (Ga[:, cols] < 0).any(axis=0).all()
    assert (Ga == MISSING_PENALTY).any(axis=0)[[0] + list(range(2, Ga.shape[1]))].all()
    assert (~ia.valid).sum() > 50 and (Fa == 0).all(axis=1).sum() > 50
    assert np.isfinite(Ga).all() and np.isfinite(Fa).all()


@pytest.mark.parametrize("robot", CONTRACT)
def test_small_calls_and_pickling(robot):
    """Calls of one design, of none, and after a pickle round trip give the rows of one bulk call."""
    fast, _ = _problems(robot)
    X = _designs(fast, robot, n=120, seed=5)
    F, G, _ = fast.evaluate_designs(X)
    rows = [fast.evaluate_designs(x) for x in X[:15]]
    assert np.vstack([r[0] for r in rows]).tobytes() == F[:15].tobytes()
    assert np.vstack([r[1] for r in rows]).tobytes() == G[:15].tobytes()
    F0, G0, ix0 = fast.evaluate_designs(X[:0])
    assert F0.shape == (0, 2) and G0.shape == (0, G.shape[1]) and ix0.eta_J.shape == (0,)
    back = pickle.loads(pickle.dumps(fast))
    assert "_call" not in back.__dict__ and back.assembly == "compiled"
    F2, G2, _ = back.evaluate_designs(X)
    assert F2.tobytes() == F.tobytes() and G2.tobytes() == G.tobytes()


def test_without_compiled_library_the_numpy_assembly_serves():
    """The VM backend has no compiled call: assembly="compiled" falls back to the numpy assembly."""
    robot = CONTRACT[0]
    grid = ROBOTS[robot].model().task_grid
    vm = RobotProblem(robot, grid=grid, backend="casadi")
    X = _designs(vm, robot, n=12, seed=7)
    assert vm._compiled_designs(X) is None
    F, G, _ = vm.evaluate_designs(X)
    Fn, Gn, _ = RobotProblem(robot, grid=grid, backend="casadi", assembly="numpy").evaluate_designs(X)
    assert F.tobytes() == Fn.tobytes() and G.tobytes() == Gn.tobytes()


def test_assembly_option_checked():
    with pytest.raises(InvalidOptionError, match="assembly"):
        RobotProblem(CONTRACT[0], assembly="fortran")
