"""The registry of optimisers :func:`hexa_sym.optim.optimize` runs: one place for every valid algorithm name.

Each entry (:class:`AlgoSpec`) gives the name (a contract of the API and the CLI), a label for tables and
plots, the default options, whether the algorithm sees a penalised problem instead of the constrained one,
and a factory that builds the pymoo algorithm from resolved options.

``"moba-paper"``, ``"moba"``
    The Bees Algorithm variants of :mod:`hexa_sym.optim.algorithms.moba` (``MOBA_VARIANTS``, ``make_moba``):
    the paper's Table 1 algorithm and the project's own, whose sizes follow the budget.
``"nsga2"``, ``"sms-emoa"``, ``"age-moea2"``
    pymoo's NSGA-II, SMS-EMOA and AGE-MOEA2 with pymoo's default operators (population 100, as many
    offspring per generation). AGE-MOEA2 needs numba (``pip install "hexa_sym[peers]"``).
``"moead"``
    pymoo's MOEA/D, generational variant (:class:`~pymoo.algorithms.moo.moead.ParallelMOEAD`: one offspring
    per weight vector per generation, so a generation is one vectorised evaluation). pymoo's MOEA/D refuses
    constraints, so it optimises the penalised objectives ``f + penalty · CV`` (:class:`hexa_sym.optim.algorithms.peers.PenalisedProblem`);
    its front is still judged on the true objectives and constraints. Labelled "MOEA/D (penalised)".
``"eps-ipopt"``
    The ε-constraint sweep (:func:`~hexa_sym.optim.algorithms.eps_ipopt.eps_constraint_front`), not population based.

The front of every population-based algorithm is the non-dominated feasible set of *everything* it
evaluated (its archive), kept by the runner; the ``front="population"`` option of "nsga2" reports
pymoo's final population instead.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from hexa_sym.errors import InvalidOptionError

__all__ = ["AlgoSpec", "ALGORITHMS", "ALGOS", "check_algo", "check_available", "algo_label", "make_algorithm", "first_generation",
           "default_options"]

def _moba_defaults(variant: str) -> dict[str, Any]:
    """Options of a Bees Algorithm variant (the moba package's MOBA_VARIANTS) plus the runner's
    ``n_nondominated`` stopping rule."""
    from hexa_sym.optim.algorithms.moba.variants import MOBA_VARIANTS
    return dict(copy.deepcopy(MOBA_VARIANTS[variant]), n_nondominated=None)


_GA = {"pop_size": 100, "n_offsprings": None}


@dataclass(frozen=True)
class AlgoSpec:
    """One registered optimiser.

    Attributes
    ----------
    name : the name :func:`~hexa_sym.optim.optimize` and ``hexa optimize --algo`` accept
    label : human-readable label used in every table and plot
    defaults : every option the algorithm accepts, with its default (anything else is an error), or a
        function returning them (read through :func:`default_options`)
    factory : ``factory(options) -> pymoo Algorithm`` (None for "eps-ipopt")
    penalised : the algorithm sees :class:`PenalisedProblem` (objectives + penalty × violation)
    population : population based (spends exactly the budget); False for the ε-constraint sweep
    requires : ``(module, extra)`` of an optional dependency, e.g. ``("numba", "peers")``
    """

    name: str
    label: str
    defaults: dict[str, Any] | Callable[[], dict[str, Any]] = field(default_factory=dict)
    factory: Callable[[dict], Any] | None = None
    penalised: bool = False
    population: bool = True
    requires: tuple[str, str] | None = None


# ------------------------------------------------------------------------------------------ factories
def _factory(name: str) -> Callable[[dict], Any]:
    def build(opts: dict):
        from hexa_sym.optim.algorithms import peers             # pymoo is imported only when an algorithm is built
        return getattr(peers, name)(opts)
    build.__name__ = name
    return build


def _eps_defaults() -> dict:
    import inspect

    from hexa_sym.optim.algorithms.eps_ipopt import eps_constraint_front
    reserved = ("grid", "mode", "progress", "backend", "limits", "options", "budget")
    return {k: p.default for k, p in inspect.signature(eps_constraint_front).parameters.items()
            if k not in reserved and p.default is not inspect.Parameter.empty
            and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}


#: Every registered optimiser, by name (the order is the order of tables and plots).
ALGORITHMS: dict[str, AlgoSpec] = {
    "moba": AlgoSpec("moba", "MOBA", lambda: _moba_defaults("moba"), _factory("make_moba_variant")),
    "moba-paper": AlgoSpec("moba-paper", "MOBA (paper, Table 1)", lambda: _moba_defaults("moba-paper"),
                           _factory("make_moba_variant")),
    "nsga2": AlgoSpec("nsga2", "NSGA-II", dict(_GA, front="archive"), _factory("make_nsga2")),
    "sms-emoa": AlgoSpec("sms-emoa", "SMS-EMOA", dict(_GA), _factory("make_sms_emoa")),
    "age-moea2": AlgoSpec("age-moea2", "AGE-MOEA2", dict(_GA), _factory("make_age_moea2"),
                          requires=("numba", "peers")),
    "moead": AlgoSpec("moead", "MOEA/D (penalised)",
                      {"pop_size": 100, "n_neighbors": 20, "prob_neighbor_mating": 0.9, "penalty": 1000.0},
                      _factory("make_moead"), penalised=True),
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


def check_available(name) -> AlgoSpec:
    """:func:`check_algo`, and the optional dependency the algorithm needs is installed.

    Raises
    ------
    InvalidOptionError
        Naming the missing module and the extra that installs it.
    """
    spec = check_algo(name)
    if spec.requires is not None:
        import importlib
        module, extra = spec.requires
        try:
            importlib.import_module(module)
        except ImportError:
            raise InvalidOptionError(f'algo "{name}" needs {module}: pip install "hexa_sym[{extra}]" '
                                     f"(or pip install {module})") from None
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
    return copy.deepcopy(spec.defaults() if callable(spec.defaults) else spec.defaults)


def make_algorithm(name: str, opts: dict, budget: int | None = None):
    """The pymoo algorithm ``name`` built from resolved options ``opts`` (see :data:`ALGORITHMS`).

    ``budget`` is passed to the Bees Algorithm variants ("moba" sizes itself from it).
    """
    spec = check_available(name)
    if spec.factory is None:
        raise InvalidOptionError(f"algo {name!r} is not population based; it has no pymoo algorithm")
    return spec.factory(dict(opts, _algo=name, _budget=budget))


def first_generation(alg) -> int:
    """Evaluations of an algorithm's first generation (MOBA's ``n`` scouts or the population size)."""
    n = getattr(alg, "n", None)
    return int(n if isinstance(n, (int, np.integer)) else alg.pop_size)


