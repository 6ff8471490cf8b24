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

from hexa_sym.compiled.generic import RobotEvaluator, global_fields
from hexa_sym.errors import InvalidOptionError
from hexa_sym.indices.constraints import MISSING_PENALTY
from hexa_sym.problems.robot_problem import RobotProblem
from hexa_sym.robots import ROBOTS

CONTRACT = [name for name, entry in ROBOTS.items() if not entry.hand_tuned]


def _problems(robot, **kw):
    model = ROBOTS[robot].model()
    if RobotEvaluator(model).backend != "compiled":
        pytest.skip("no C compiler")
    return (RobotProblem(robot, grid=model.task_grid, **kw),
            RobotProblem(robot, grid=model.task_grid, assembly="numpy", **kw))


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
    assert back.assembly == "compiled"
    F2, G2, _ = back.evaluate_designs(X)
    assert F2.tobytes() == F.tobytes() and G2.tobytes() == G.tobytes()


@pytest.mark.parametrize("robot", CONTRACT[:1])
def test_evaluator_problem_values(robot):
    """RobotEvaluator.problem_values, the call's public form, gives the problem's rows; bad shapes are refused."""
    from hexa_sym.indices.robot_constraints import quantity_floor_rows, robot_assembly_constants
    fast, _ = _problems(robot)
    m, X = fast.model, _designs(fast, robot, n=60, seed=9)
    P = m.params(X)
    ev = RobotEvaluator(m)
    args = (m.model_poses(fast.grid.poses), fast.grid.weights, robot_assembly_constants(m, fast.index_floors))
    glob, valid, F, G = ev.problem_values(X, P, quantity_floor_rows(m, P), *args)
    Fp, Gp, ix = fast.evaluate_designs(X)
    assert F.tobytes() == Fp.tobytes() and G.tobytes() == Gp.tobytes() and np.array_equal(valid, ix.valid)
    assert np.array_equal(glob[:, 0], ix.eta_J, equal_nan=True)
    assert ev.problem_call(*args) is ev.problem_call(*args)      # prepared once per grid and constants
    with pytest.raises(ValueError, match="floors"):
        ev.problem_values(X, P, quantity_floor_rows(m, P)[:, :-1], *args)
    with pytest.raises(ValueError, match="constants"):
        ev.problem_values(X, P, quantity_floor_rows(m, P), *args[:2], args[2][:-1])


def test_without_compiled_library_the_numpy_assembly_serves():
    """The VM backend has no compiled call: assembly="compiled" falls back to the numpy assembly."""
    robot = CONTRACT[0]
    grid = ROBOTS[robot].model().task_grid
    vm = RobotProblem(robot, grid=grid, backend="casadi")
    X = _designs(vm, robot, n=12, seed=7)
    assert RobotEvaluator(vm.model, "casadi").problem_values(X, None, None, None, None, None) is None
    F, G, _ = vm.evaluate_designs(X)
    Fn, Gn, _ = RobotProblem(robot, grid=grid, backend="casadi", assembly="numpy").evaluate_designs(X)
    assert F.tobytes() == Fn.tobytes() and G.tobytes() == Gn.tobytes()


def test_assembly_option_checked():
    with pytest.raises(InvalidOptionError, match="assembly"):
        RobotProblem(CONTRACT[0], assembly="fortran")
