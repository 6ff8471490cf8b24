"""The registry of optimisers :func:`hexa_sym.optim.optimize` runs: one place for every valid algorithm name.

Each entry (:class:`AlgoSpec`) gives the name (a contract of the API and the CLI), a label for tables and
plots, the default options, whether the algorithm sees a penalised problem instead of the constrained one,
and a factory that builds the pymoo algorithm from resolved options.

``"moba-paper"``
    :class:`~hexa_sym.optim.moba.MOBA` with the paper's Table 1 parameters (n = 150, m = 70, nsp = 30,
    ngh = 0.02 m on the lengths and 2° on θ_P).
``"moba"``
    The project's own Bees Algorithm variant (until its options are defined by the moba module it is the
    same algorithm as "moba-paper").
``"nsga2"``, ``"sms-emoa"``, ``"age-moea2"``
    pymoo's NSGA-II, SMS-EMOA and AGE-MOEA2 with pymoo's default operators (population 100, as many
    offspring per generation). AGE-MOEA2 needs numba (``pip install "hexa_sym[peers]"``).
``"moead"``
    pymoo's MOEA/D, generational variant (:class:`~pymoo.algorithms.moo.moead.ParallelMOEAD`: one offspring
    per weight vector per generation, so a generation is one vectorised evaluation). pymoo's MOEA/D refuses
    constraints, so it optimises the penalised objectives ``f + penalty · CV`` (:class:`PenalisedProblem`);
    its front is still judged on the true objectives and constraints. Labelled "MOEA/D (penalised)".
``"eps-ipopt"``
    The ε-constraint sweep (:func:`~hexa_sym.optim.eps_ipopt.eps_constraint_front`), not population based.

The front of every population-based algorithm is the non-dominated feasible set of *everything* it
evaluated (its archive), kept by the runner; the ``front="population"`` option of "nsga2" reports
pymoo's final population instead.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from pymoo.algorithms.moo.moead import ParallelMOEAD
from pymoo.core.problem import Problem

from ..errors import InvalidOptionError
from ..paper import TABLE1
from .moba import MOBA

__all__ = ["AlgoSpec", "ALGORITHMS", "ALGOS", "check_algo", "algo_label", "PenalisedProblem",
           "make_algorithm", "first_generation", "default_options", "BudgetMOEAD", "BudgetMOBA", "TABLE1_NGH", "MOBA_PAPER_OPTIONS"]

#: Table 1 neighbourhood radii per variable [r_B, r_P, θ_P (deg), l1, l2].
TABLE1_NGH = [TABLE1["ngh_length"], TABLE1["ngh_length"], TABLE1["ngh_angle_deg"], TABLE1["ngh_length"],
              TABLE1["ngh_length"]]

#: Options of "moba-paper" (the paper's Table 1) and their defaults.
MOBA_PAPER_OPTIONS: dict[str, Any] = {
    "n": TABLE1["n"], "m": TABLE1["m"], "nsp": TABLE1["nsp"], "ngh": TABLE1_NGH, "ngh_rel": None,
    "shrink": None, "abandon": False, "stlim": 10, "archive_size": None, "centre_rule": "dominating-random",
    "n_nondominated": None}

_GA = {"pop_size": 100, "n_offsprings": None}


@dataclass(frozen=True)
class AlgoSpec:
    """One registered optimiser.

    Attributes
    ----------
    name : the name :func:`~hexa_sym.optim.optimize` and ``hexa optimize --algo`` accept
    label : human-readable label used in every table and plot
    defaults : every option the algorithm accepts, with its default (anything else is an error)
    factory : ``factory(options) -> pymoo Algorithm`` (None for "eps-ipopt")
    penalised : the algorithm sees :class:`PenalisedProblem` (objectives + penalty × violation)
    population : population based (spends exactly the budget); False for the ε-constraint sweep
    """

    name: str
    label: str
    defaults: dict[str, Any] = field(default_factory=dict)
    factory: Callable[[dict], Any] | None = None
    penalised: bool = False
    population: bool = True


# ------------------------------------------------------------------------------------------ factories
class BudgetMOBA(MOBA):
    """The paper's MOBA that also accepts a truncated last iteration (its bees enter the archive)."""

    def _advance(self, infills=None, **kwargs):
        if infills is not None and self._sites is not None and len(infills) < self.n_evals_per_iteration:
            self._update_archive(infills)      # the budget's last, partial iteration: nothing follows it
            self._sites = None
            return None
        return super()._advance(infills=infills, **kwargs)


def _moba_paper(opts: dict):
    kw = {k: opts[k] for k in ("n", "m", "nsp", "ngh", "ngh_rel", "shrink", "abandon", "stlim",
                               "archive_size", "centre_rule")}
    return BudgetMOBA(**kw)


def _ga_kw(opts: dict) -> dict:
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


def _nsga2(opts: dict):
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


def _sms_emoa(opts: dict):
    from pymoo.algorithms.moo.sms import SMSEMOA
    from pymoo.operators.selection.tournament import TournamentSelection
    return SMSEMOA(selection=TournamentSelection(func_comp=sms_tournament), **_ga_kw(opts))


def _age_moea2(opts: dict):
    try:
        import numba  # noqa: F401 - pymoo's AGE-MOEA2 jit-compiles its survival with numba
    except ImportError:
        raise InvalidOptionError('algo "age-moea2" needs numba: pip install "hexa_sym[peers]" '
                                 "(or pip install numba)") from None
    from pymoo.algorithms.moo.age2 import AGEMOEA2
    return AGEMOEA2(**_ga_kw(opts))


def _moead(opts: dict):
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


def _eps_defaults() -> dict:
    import inspect

    from .eps_ipopt import eps_constraint_front
    reserved = ("grid", "mode", "progress", "backend", "limits", "options")
    return {k: p.default for k, p in inspect.signature(eps_constraint_front).parameters.items()
            if k not in reserved and p.default is not inspect.Parameter.empty
            and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}


#: Every registered optimiser, by name (the order is the order of tables and plots).
ALGORITHMS: dict[str, AlgoSpec] = {
    "moba": AlgoSpec("moba", "MOBA", MOBA_PAPER_OPTIONS, _moba_paper),
    "moba-paper": AlgoSpec("moba-paper", "MOBA (paper, Table 1)", MOBA_PAPER_OPTIONS, _moba_paper),
    "nsga2": AlgoSpec("nsga2", "NSGA-II", dict(_GA, front="archive"), _nsga2),
    "sms-emoa": AlgoSpec("sms-emoa", "SMS-EMOA", dict(_GA), _sms_emoa),
    "age-moea2": AlgoSpec("age-moea2", "AGE-MOEA2", dict(_GA), _age_moea2),
    "moead": AlgoSpec("moead", "MOEA/D (penalised)",
                      {"pop_size": 100, "n_neighbors": 20, "prob_neighbor_mating": 0.9, "penalty": 1000.0},
                      _moead, penalised=True),
    "eps-ipopt": AlgoSpec("eps-ipopt", "ε-IPOPT", {}, None, population=False),
}

#: Valid algorithm names, in table order.
ALGOS = tuple(ALGORITHMS)


def check_algo(name) -> AlgoSpec:
    """The :class:`AlgoSpec` of ``name``; :class:`InvalidOptionError` listing the valid names otherwise."""
    spec = ALGORITHMS.get(name) if isinstance(name, str) else None
    if spec is None:
        raise InvalidOptionError(f"unknown algo {name!r}; choose one of {', '.join(ALGOS)}")
    return spec


def algo_label(name: str) -> str:
    """Label of an algorithm for tables and plots (the name itself if unregistered)."""
    spec = ALGORITHMS.get(name)
    return spec.label if spec is not None else name


def default_options(name: str) -> dict[str, Any]:
    """Every option algorithm ``name`` accepts, with its default (a fresh copy)."""
    spec = check_algo(name)
    if name == "eps-ipopt":
        return _eps_defaults()
    return copy.deepcopy(spec.defaults)


def make_algorithm(name: str, opts: dict):
    """The pymoo algorithm ``name`` built from resolved options ``opts`` (see :data:`ALGORITHMS`)."""
    spec = check_algo(name)
    if spec.factory is None:
        raise InvalidOptionError(f"algo {name!r} is not population based; it has no pymoo algorithm")
    return spec.factory(opts)


def first_generation(alg) -> int:
    """Evaluations of an algorithm's first generation (MOBA's ``n`` scouts or the population size)."""
    n = getattr(alg, "n", None)
    return int(n if isinstance(n, (int, np.integer)) else alg.pop_size)


# ------------------------------------------------------------------------------------------ penalty
class PenalisedProblem(Problem):
    """Unconstrained view of a constrained problem: objectives ``f + penalty · CV``.

    ``CV = Σ max(0, g_i)`` is pymoo's total constraint violation of the inner problem, so a feasible
    design keeps its objectives. The true objectives and constraints are returned as well, as ``F_raw``
    and ``G_raw`` (pymoo stores them on the individuals), so a front is judged on the real problem.

    Parameters
    ----------
    inner : pymoo Problem with inequality constraints (e.g. :class:`~hexa_sym.problem.HexaProblem`)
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
