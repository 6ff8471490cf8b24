"""The design problem of any contract robot as one vectorised pymoo Problem (the generic twin of
:class:`hexa_sym.problems.hexa_problem.HexaProblem`).

Variables are the robot's design variables (``model.variables``, user units) within its bounds;
objectives minimise [−η_J, −η_M]; constraints ``G <= 0`` are the columns of
:mod:`hexa_sym.indices.robot_constraints`. A design that does not exist or misses part of the workspace
is an infeasible candidate with a positive violation and objectives 0 (the worst value), never a crash
and never a NaN handed to the optimiser.
"""
from __future__ import annotations

import numpy as np
from pymoo.core.problem import Problem

from hexa_sym.distributed import check_chunk_size, evaluate_problem
from hexa_sym.errors import InvalidOptionError
from hexa_sym.robots import get_robot
from hexa_sym.robots.poses import check_pose_domain
from hexa_sym.compiled.generic import BACKENDS, RobotEvaluator, global_fields
from hexa_sym.indices.robot_constraints import (quantity_floor_rows, robot_assembly_constants,
                                                robot_constraint_matrix, robot_constraint_names)
from hexa_sym.indices.robot_indices import RobotGlobalIndices, global_result, robot_global_indices
from hexa_sym.workspace import make_grid


#: Where :class:`RobotProblem` assembles objectives and constraints (its ``assembly`` option).
ASSEMBLIES = ("compiled", "numpy")


def check_domain(grid, model):
    """``grid``, if every pose of it is on the side of the base plane of ``model`` (a RobotModel; the one
    domain rule, :func:`hexa_sym.robots.poses.check_pose_domain`); else PoseOutsideDomainError."""
    check_pose_domain(grid.poses, model)
    return grid


class RobotProblem(Problem):
    """Maximise (η_J, η_M) of a contract robot over its design variables.

    Parameters
    ----------
    robot : str
        Registry name (:data:`hexa_sym.robots.ROBOTS`), e.g. ``"gough-stewart"``.
    grid : workspace grid spec (:func:`hexa_sym.make_grid`), default "paper"
    backend : {"compiled", "casadi"}
    n_threads : int
        Kept for the runner's interface; the generic evaluator runs on one thread.
    index_floors : (float, float), optional
        Floors of 1/k_J and 1/k_M (default the robot model's ``index_floors``).
    xl, xu : optional bounds (default the robot's optimisation box)
    executor : distributed.Client, optional
        Evaluate each population in chunks on this client's Dask workers, as
        :class:`~hexa_sym.problems.hexa_problem.HexaProblem` does (:func:`hexa_sym.distributed.evaluate_problem`;
        the results are bitwise equal). Not pickled.
    chunk_size : int, optional
        Designs per Dask task (default: two chunks per worker thread).
    assembly : {"compiled", "numpy"}
        Where objectives and constraints are assembled: in the compiled call (``robot_eval_problem``,
        default; a fixed Python cost per call) or in numpy from the global indices
        (:func:`~hexa_sym.indices.robot_constraints.robot_constraint_matrix`, kept for the benchmarks and
        the equality tests, and used without a compiler). The results are identical.
    """

    def __init__(self, robot: str = "gough-stewart", grid="paper", backend: str = "compiled", n_threads: int = 1,
                 index_floors: tuple[float, float] | None = None, xl=None, xu=None, executor=None,
                 chunk_size: int | None = None, assembly: str = "compiled"):
        if backend not in BACKENDS:
            raise InvalidOptionError(f"backend must be one of {BACKENDS}, got {backend!r}")
        if assembly not in ASSEMBLIES:
            raise InvalidOptionError(f"assembly must be one of {ASSEMBLIES}, got {assembly!r}")
        self.assembly = assembly
        self.robot = get_robot(robot).name
        self.model = get_robot(robot).model()
        self.grid = check_domain(make_grid(grid), self.model)
        self.backend = backend
        self.n_threads = int(n_threads)
        self.executor = executor
        self.chunk_size = check_chunk_size(chunk_size)
        self.index_floors = tuple(self.model.index_floors if index_floors is None else index_floors)
        self.constraint_names = robot_constraint_names(self.model)
        lo, hi = self.model.bounds
        super().__init__(n_var=len(self.model.variables), n_obj=2, n_ieq_constr=len(self.constraint_names),
                         xl=lo.copy() if xl is None else np.asarray(xl, float),
                         xu=hi.copy() if xu is None else np.asarray(xu, float), vtype=float)
        self.var_names = tuple(v.name for v in self.model.variables)
        #: Number of design rows this problem has evaluated through pymoo (the true evaluation count).
        self.n_evaluated = 0

    def __getstate__(self):
        state = self.__dict__.copy()
        state["executor"] = None        # a live connection; never part of a checkpoint or a task
        state.pop("_call", None)        # holds a ctypes library; rebuilt on the next compiled call
        state.pop("_fields", None)
        return state

    def __setstate__(self, state):
        state.setdefault("executor", None)
        state.setdefault("chunk_size", None)
        state.setdefault("assembly", "compiled")
        self.__dict__.update(state)

    def evaluate_designs(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, RobotGlobalIndices]:
        """(F (n, 2) as −η with infeasible/missing -> 0, G (n, k), the RobotGlobalIndices) for X (n, n_var)."""
        X = np.atleast_2d(np.asarray(X, float))
        if self.assembly == "compiled":
            out = self._compiled_designs(X)
            if out is not None:
                return out
        ix = robot_global_indices(X, self.grid, self.robot, backend=self.backend)
        P = self.model.params(X)
        G = robot_constraint_matrix(self.model, ix, X, P, self.index_floors)
        F = -np.column_stack([ix.eta_J, ix.eta_M])
        F[~np.isfinite(F)] = 0.0
        return F, G, ix

    def _compiled_designs(self, X):
        """evaluate_designs in one compiled call (``robot_eval_problem``); None without a compiled library."""
        call = self.__dict__.get("_call")
        if call is None:     # prepared once per problem (and after unpickling); False: no compiled library
            call = self._call = RobotEvaluator(self.model, self.backend).problem_call(
                self.model.model_poses(self.grid.poses), self.grid.weights,
                robot_assembly_constants(self.model, self.index_floors)) or False
            self._fields = global_fields(self.model)
        if not call:
            return None
        P = self.model.params(X)
        glob, ok, F, G = call(X, P, quantity_floor_rows(self.model, P))
        ix = global_result(self.model, dict(zip(self._fields, glob.T)), ok[:, 0] == 1.0, self.grid.name, self.robot)
        return F, G, ix

    def _evaluate(self, X, out, *args, **kwargs):
        F, G = evaluate_problem(self, X)          # on the executor's workers when one is set
        self.n_evaluated += len(F)
        out["F"] = F
        out["G"] = G
