"""Stopping rules for the Bees Algorithms: the paper's archive-size rule and combinations with pymoo's."""
from __future__ import annotations

import numpy as np
from moocore import is_nondominated
from pymoo.core.termination import TerminateIfAny, Termination
from pymoo.termination.max_eval import MaximumFunctionCallTermination
from pymoo.termination.max_gen import MaximumGenerationTermination
from pymoo.termination.max_time import TimeBasedTermination

from hexa_sym.errors import InvalidOptionError

__all__ = ["NonDominatedTermination", "moba_termination"]


def _count_nondominated(algorithm) -> int:
    arch = getattr(algorithm, "pareto_archive", None)
    if arch is not None:
        return len(arch)
    opt = getattr(algorithm, "opt", None)
    if opt is None or len(opt) == 0:
        return 0
    feas = opt[opt.get("feas")]
    if len(feas) == 0:
        return 0
    return int(np.count_nonzero(is_nondominated(feas.get("F").astype(float), keep_weakly=False)))


class NonDominatedTermination(Termination):
    """Stop once the Pareto archive holds at least ``n_nondominated`` solutions.

    The paper's stopping rule ("until the Pareto set holds 120 non-dominated
    solutions").  For :class:`MOBA` it counts :attr:`MOBA.pareto_archive` (feasible,
    mutually non-dominated, distinct objective vectors); for other pymoo algorithms it
    counts the distinct feasible non-dominated members of ``algorithm.opt``.  Combine
    it with an evaluation cap through :func:`moba_termination` (or pymoo's
    :class:`~pymoo.core.termination.TerminateIfAny`).

    Parameters
    ----------
    n_nondominated : int, default 120
    """

    def __init__(self, n_nondominated: int = 120) -> None:
        super().__init__()
        if int(n_nondominated) < 1:
            raise InvalidOptionError("n_nondominated must be >= 1")
        self.n_nondominated = int(n_nondominated)

    def _update(self, algorithm) -> float:
        cap = getattr(algorithm, "archive_size", None)
        if cap is not None and cap < self.n_nondominated:
            raise InvalidOptionError(
                f"archive_size={cap} < n_nondominated={self.n_nondominated}: the termination can never trigger"
            )
        return _count_nondominated(algorithm) / self.n_nondominated


def moba_termination(
    n_nondominated: int | None = None,
    n_max_evals: int | None = None,
    n_max_gen: int | None = None,
    max_time: float | str | None = None,
) -> Termination:
    """Stop as soon as any of the given criteria is met.

    Parameters
    ----------
    n_nondominated : int, optional
        Archive size to reach (:class:`NonDominatedTermination`; the paper uses 120).
    n_max_evals : int, optional
        Evaluation cap (checked after each iteration; see :class:`MOBA`).
    n_max_gen : int, optional
        Iteration cap (the initial scouting is iteration 1).
    max_time : float or str, optional
        Wall-time cap in seconds or pymoo's ``"hh:mm:ss"``.

    Returns
    -------
    pymoo.core.termination.TerminateIfAny
    """
    crit: list[Termination] = []
    if n_nondominated is not None:
        crit.append(NonDominatedTermination(n_nondominated))
    if n_max_evals is not None:
        crit.append(MaximumFunctionCallTermination(n_max_evals))
    if n_max_gen is not None:
        crit.append(MaximumGenerationTermination(n_max_gen))
    if max_time is not None:
        crit.append(TimeBasedTermination(max_time))
    if not crit:
        raise InvalidOptionError("give at least one stopping criterion")
    return TerminateIfAny(*crit)

