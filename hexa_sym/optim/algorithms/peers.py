"""pymoo's algorithms of the registry (:mod:`hexa_sym.optim.algorithms`), adapted to the runner.

Their options classes (:mod:`hexa_sym.optim.algorithms.options`) build them. The adaptations, all small:

* :class:`BudgetMOEAD` accepts a truncated last generation (the runner cuts the last infill population
  to what is left of the budget); the Bees Algorithms, NSGA-II, SMS-EMOA and AGE-MOEA2 already do (the
  GAs' survival merges the population with however many offspring there are).
* :func:`sms_tournament` makes SMS-EMOA picklable (checkpoints).
* :class:`PenalisedProblem` is the unconstrained view MOEA/D needs.
"""
from __future__ import annotations

import numpy as np
from pymoo.algorithms.moo.moead import ParallelMOEAD
from pymoo.core.problem import Problem


__all__ = ["BudgetMOEAD", "PenalisedProblem", "sms_tournament"]


def sms_tournament(pop, P, *args, **kwargs):
    """pymoo's SMS-EMOA tournament (``cv_and_dom_tournament``) under a name pickle can find.

    pymoo's own function is wrapped by a decorator without ``functools.wraps``, so an SMS-EMOA holding it
    cannot be pickled into a checkpoint; this module-level function calls it and pickles by reference.
    """
    from pymoo.algorithms.moo.sms import cv_and_dom_tournament
    return cv_and_dom_tournament(pop, P, *args, **kwargs)


class BudgetMOEAD(ParallelMOEAD):
    """pymoo's ParallelMOEAD that accepts a truncated last generation (it replaces with the offspring given)."""

    def _advance(self, infills=None, **kwargs):
        if infills is not None and len(infills) < len(self.indices):
            self.indices = self.indices[:len(infills)]
        return super()._advance(infills=infills, **kwargs)


# ------------------------------------------------------------------------------------------ penalty
class PenalisedProblem(Problem):
    """Unconstrained view of a constrained problem: objectives ``f + penalty · CV``.

    ``CV = Σ max(0, g_i)`` is pymoo's total constraint violation of the inner problem, so a feasible
    design keeps its objectives. The true objectives and constraints are returned as well, as ``F_raw``
    and ``G_raw`` (pymoo stores them on the individuals), so a front is judged on the real problem.

    Parameters
    ----------
    inner : pymoo Problem with inequality constraints (e.g. :class:`~hexa_sym.problems.hexa_problem.HexaProblem`)
    penalty : float
        Factor of the violation added to every objective (objectives of the Hexa problem are −η, of
        order 0.1; violations of infeasible designs are of order 0.01–1).
    """

    def __init__(self, inner: Problem, penalty: float = 1000.0):
        self.inner = inner
        self.penalty = float(penalty)
        super().__init__(n_var=inner.n_var, n_obj=inner.n_obj, n_ieq_constr=0, xl=inner.xl, xu=inner.xu,
                         vtype=float)

    def _evaluate(self, X, out, *args, **kwargs):
        res = self.inner.evaluate(X, return_as_dictionary=True)
        F = np.asarray(res["F"], float)
        G = np.asarray(res["G"], float).reshape(len(F), -1)
        cv = np.maximum(G, 0.0).sum(axis=1)
        out["F"] = F + self.penalty * cv[:, None]
        out["F_raw"] = F
        out["G_raw"] = G
