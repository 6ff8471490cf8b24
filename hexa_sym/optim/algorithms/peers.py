"""The pymoo algorithms of the registry (:mod:`hexa_sym.optim.algorithms`), adapted to the runner.

Each ``make_*`` function builds one algorithm from resolved options. The adaptations, all small:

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

from hexa_sym.errors import InvalidOptionError

__all__ = ["BudgetMOEAD", "PenalisedProblem", "sms_tournament", "make_moba_variant", "make_nsga2",
           "make_sms_emoa", "make_age_moea2", "make_moead"]


def _plain(opts: dict) -> dict:
    return {k: v for k, v in opts.items() if not k.startswith("_")}


def make_moba_variant(opts: dict):
    """The Bees Algorithm variant ``opts["_algo"]`` ("moba" or "moba-paper") for budget ``opts["_budget"]``."""
    from hexa_sym.optim.algorithms.moba import make_moba
    kw = {k: v for k, v in _plain(opts).items() if k != "n_nondominated"}
    try:
        alg = make_moba(opts["_algo"], kw, opts["_budget"])
    except ValueError as exc:
        raise InvalidOptionError(str(exc)) from None
    return alg                              # MOBA accepts an iteration cut short by the budget


def _ga_kw(opts: dict) -> dict:
    opts = _plain(opts)
    pop = opts["pop_size"]
    if isinstance(pop, bool) or not isinstance(pop, int) or pop < 2:
        raise InvalidOptionError(f"pop_size must be an integer >= 2, got {pop!r}")
    kw = {"pop_size": pop}
    if opts.get("n_offsprings") is not None:
        n = opts["n_offsprings"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise InvalidOptionError(f"n_offsprings must be a positive integer, got {n!r}")
        kw["n_offsprings"] = n
    return kw


def make_nsga2(opts: dict):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    if opts["front"] not in ("archive", "population"):
        raise InvalidOptionError(f"nsga2 option front must be 'archive' or 'population', got {opts['front']!r}")
    return NSGA2(**_ga_kw(opts))


def sms_tournament(pop, P, *args, **kwargs):
    """pymoo's SMS-EMOA tournament (``cv_and_dom_tournament``) under a name pickle can find.

    pymoo's own function is wrapped by a decorator without ``functools.wraps``, so an SMS-EMOA holding it
    cannot be pickled into a checkpoint; this module-level function calls it and pickles by reference.
    """
    from pymoo.algorithms.moo.sms import cv_and_dom_tournament
    return cv_and_dom_tournament(pop, P, *args, **kwargs)


def make_sms_emoa(opts: dict):
    from pymoo.algorithms.moo.sms import SMSEMOA
    from pymoo.operators.selection.tournament import TournamentSelection
    return SMSEMOA(selection=TournamentSelection(func_comp=sms_tournament), **_ga_kw(opts))


def make_age_moea2(opts: dict):
    from pymoo.algorithms.moo.age2 import AGEMOEA2      # needs numba (checked by the registry first)
    return AGEMOEA2(**_ga_kw(opts))


def make_moead(opts: dict):
    from pymoo.util.ref_dirs import get_reference_directions
    pop = opts["pop_size"]
    if isinstance(pop, bool) or not isinstance(pop, int) or pop < 2:
        raise InvalidOptionError(f"pop_size must be an integer >= 2, got {pop!r}")
    nb = opts["n_neighbors"]
    if isinstance(nb, bool) or not isinstance(nb, int) or not 2 <= nb <= pop:
        raise InvalidOptionError(f"n_neighbors must be an integer in [2, pop_size={pop}], got {nb!r}")
    pen = opts["penalty"]
    if isinstance(pen, bool) or not isinstance(pen, (int, float)) or not pen > 0:
        raise InvalidOptionError(f"penalty must be a positive number, got {pen!r}")
    ref_dirs = get_reference_directions("uniform", 2, n_partitions=pop - 1)
    return BudgetMOEAD(ref_dirs, n_neighbors=nb, prob_neighbor_mating=float(opts["prob_neighbor_mating"]))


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
