"""The design problem as one vectorised pymoo Problem shared by every optimiser.

The problem is stated in docs/optimisers/index.md#the-design-problem.

Variables x = [r_B, r_P, theta_P_deg, l1, l2] within the paper's bounds; objectives minimise
[−η_J, −η_M] (pymoo minimises; negate them for the indices); inequality constraints
``G ≤ 0`` from :mod:`hexa_sym.indices.constraints`. A design that does not exist or cannot reach the workspace
is an infeasible candidate with a positive violation and finite objectives (0, the worst value), never
a crash and never a NaN handed to the optimiser.
"""
from __future__ import annotations

import logging

import numpy as np
from pymoo.core.problem import Problem

from hexa_sym.indices.constraints import (ConstraintLimits, Mode, assembly_constants, constraint_names,
                                          evaluate_constraints, joint_spacing_column)
from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER, DESIGN_VARIABLES, design_params_array
from hexa_sym.distributed import check_chunk_size, evaluate_problem
from hexa_sym.errors import InvalidOptionError
from hexa_sym.compiled.evaluator import GLOBAL_FIELDS, Backend, get_evaluator
from hexa_sym.indices import GlobalIndices
from hexa_sym.robots.hexa.options import as_options, check_n_threads
from hexa_sym.problems.robot_problem import ASSEMBLIES, check_domain
from hexa_sym.robots.hexa.contract import hexa_model
from hexa_sym.workspace import make_grid

log = logging.getLogger(__name__)


class HexaProblem(Problem):
    """Maximise (η_J, η_M) of the Hexa over [r_B, r_P, θ_P (deg), l1, l2].

    Parameters
    ----------
    grid : workspace grid ("paper" = 3×3×3 nodes by default; see :func:`hexa_sym.make_grid`)
    mode : {"paper", "realistic"} constraint mode (:mod:`hexa_sym.indices.constraints`)
    limits : ConstraintLimits, optional
    options : model options (dict or ModelOptions)
    backend : {"compiled", "casadi"}
    n_threads : threads of the compiled evaluator
    xl, xu : optional tighter/looser bounds (default docs/robots/hexa.md#constraints)
    executor : distributed.Client, optional
        Evaluate each population in chunks on this client's Dask workers
        (:func:`hexa_sym.distributed.evaluate_population`; the results are bitwise equal). Not pickled:
        a problem unpickled from a checkpoint evaluates locally until an executor is set again.
    chunk_size : int, optional
        Designs per Dask task (default: two chunks per worker thread).
    assembly : {"compiled", "numpy"}
        Where the constraint matrix is assembled: in the compiled call (default with the compiled
        backend; a fixed Python cost per call) or in numpy from the global indices
        (:func:`~hexa_sym.indices.constraints.evaluate_constraints`, the path of hexa_sym 0.2.0, kept for the
        benchmarks and the equality tests). The results are identical.
    """

    def __init__(self, grid="paper", mode: Mode = "paper", limits: ConstraintLimits | None = None,
                 options=None, backend: Backend = "compiled", n_threads: int = 1, xl=None, xu=None,
                 executor=None, chunk_size: int | None = None, assembly: str = "compiled"):
        if assembly not in ASSEMBLIES:
            raise InvalidOptionError(f"assembly must be one of {ASSEMBLIES}, got {assembly!r}")
        if mode not in ("paper", "realistic"):
            raise InvalidOptionError(f"constraint mode must be 'paper' or 'realistic', got {mode!r}")
        self.grid = check_domain(make_grid(grid), hexa_model())
        self.mode = mode
        self.limits = limits or ConstraintLimits()
        self.model_options = as_options(options)
        self.backend = backend
        self.n_threads = check_n_threads(n_threads)
        self.constraint_names = constraint_names(mode)
        self.evaluator = get_evaluator(self.model_options, backend)
        self.executor = executor
        self.chunk_size = check_chunk_size(chunk_size)
        self.assembly = assembly
        self._consts = assembly_constants(mode, self.limits)
        super().__init__(n_var=5, n_obj=2, n_ieq_constr=len(self.constraint_names),
                         xl=BOUNDS_LOWER.copy() if xl is None else np.asarray(xl, float),
                         xu=BOUNDS_UPPER.copy() if xu is None else np.asarray(xu, float),
                         vtype=float)
        self.var_names = DESIGN_VARIABLES
        #: Number of design rows this problem has evaluated through pymoo (the true evaluation count).
        self.n_evaluated = 0

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("evaluator", None)   # holds a ctypes library; rebuilt from the cache on unpickling
        state["executor"] = None        # a live connection; never part of a checkpoint or a task
        return state

    def __setstate__(self, state):
        state.setdefault("executor", None)
        state.setdefault("chunk_size", None)
        state.setdefault("assembly", "compiled")
        if "_consts" not in state:                 # pickled before the compiled assembly
            state["_consts"] = assembly_constants(state["mode"], state["limits"])
        self.__dict__.update(state)
        self.evaluator = get_evaluator(self.model_options, self.backend)

    def evaluate_designs(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, GlobalIndices]:
        """(F (n, 2) as −η with infeasible/missing → 0, G (n, k), the GlobalIndices) for designs X (n, 5)."""
        X = np.atleast_2d(np.asarray(X, float))
        if self.assembly == "compiled" and X.ndim == 2 and X.shape[1] == 5:
            out = self.evaluator.problem_values(X, self.grid.poses, self.grid.weights, self._consts,
                                                self.n_ieq_constr, self.n_threads)
            if out is not None:
                P, glob, F, G = out
                if self.mode == "realistic":
                    G[:, 8] = joint_spacing_column(P, self.limits)
                ix = GlobalIndices(**{k: glob[:, i] for i, k in enumerate(GLOBAL_FIELDS)},
                                   valid=~np.isnan(P[:, 0]), grid=self.grid.name)
                return F, G, ix
        P, valid = design_params_array(X)
        res = self.evaluator.global_quantities(P, self.grid.poses, self.grid.weights, self.n_threads)
        ix = GlobalIndices(**res, valid=valid, grid=self.grid.name)
        G = evaluate_constraints(ix, X, P, self.mode, self.limits)
        F = -np.column_stack([ix.eta_J, ix.eta_M])
        F[~np.isfinite(F)] = 0.0
        return F, G, ix

    def _evaluate(self, X, out, *args, **kwargs):
        F, G = evaluate_problem(self, X)          # on the executor's workers when one is set
        self.n_evaluated += len(F)
        out["F"] = F
        out["G"] = G

