"""The named Bees Algorithm configurations the runner offers: ``"moba-paper"`` and ``"moba"``.

:data:`MOBA_VARIANTS` maps each name to its options with their defaults; :func:`make_moba` builds the
algorithm from a name, option overrides and (for ``"moba"``) the evaluation budget.
"""
from __future__ import annotations

import copy
import inspect
from typing import Any

from hexa_sym.errors import InvalidOptionError
from hexa_sym.robots.hexa.paper import TABLE1
from hexa_sym.optim.algorithms.moba.adaptive import AdaptiveMOBA
from hexa_sym.optim.algorithms.moba.core import MOBA

__all__ = ["MOBA_VARIANTS", "TABLE1_NGH", "make_moba", "ngh_per_unit"]

#: Table 1 neighbourhood radii per Hexa variable [r_B, r_P, θ_P (deg), l1, l2].
TABLE1_NGH = [TABLE1["ngh_length"], TABLE1["ngh_length"], TABLE1["ngh_angle_deg"], TABLE1["ngh_length"],
              TABLE1["ngh_length"]]

_PAPER = {"n": TABLE1["n"], "m": TABLE1["m"], "nsp": TABLE1["nsp"], "ngh": TABLE1_NGH, "ngh_rel": None,
          "shrink": None, "abandon": False, "stlim": 10, "archive_size": None,
          "centre_rule": "dominating-random"}


def _signature_defaults(cls, exclude=()) -> dict[str, Any]:
    """Keyword arguments of ``cls`` with their defaults (the defaults have one home: the signature)."""
    params = inspect.signature(cls.__init__).parameters.values()
    return {p.name: p.default for p in params
            if p.name != "self" and p.name not in exclude and p.default is not inspect.Parameter.empty}


#: Every option of each named variant, with its default (option name -> default value). Termination
#: options (such as the paper's archive-size rule) are not algorithm options and are not listed here.
MOBA_VARIANTS: dict[str, dict[str, Any]] = {
    "moba-paper": dict(_PAPER),
    "moba": _signature_defaults(AdaptiveMOBA, exclude=("budget", "sampling", "output")),
}


def make_moba(variant: str, options: dict[str, Any] | None = None, budget: int | None = None) -> MOBA:
    """Build the Bees Algorithm ``variant`` with ``options`` overriding its defaults.

    Parameters
    ----------
    variant : {"moba-paper", "moba"}
        Name in :data:`MOBA_VARIANTS`.
    options : dict, optional
        Option overrides (names from ``MOBA_VARIANTS[variant]``). Giving ``ngh_rel`` without ``ngh``
        replaces the default absolute radii.
    budget : int, optional
        Evaluation budget of the run; ``"moba"`` sizes itself from it, ``"moba-paper"`` ignores it.

    Returns
    -------
    MOBA

    Raises
    ------
    InvalidOptionError
        Unknown variant or option (the message lists the valid ones), or an invalid option value.
    """
    if variant not in MOBA_VARIANTS:
        raise InvalidOptionError(f"unknown Bees Algorithm variant {variant!r}; choose one of {', '.join(MOBA_VARIANTS)}")
    given = dict(options or {})
    opts = copy.deepcopy(MOBA_VARIANTS[variant])
    unknown = sorted(set(given) - set(opts))
    if unknown:
        raise InvalidOptionError(f"unknown option{'s' if len(unknown) > 1 else ''} for {variant!r}: {', '.join(unknown)} "
                         f"(valid: {', '.join(sorted(opts))})")
    if given.get("ngh_rel") is not None and "ngh" not in given:
        opts["ngh"] = None
    if given.get("ngh") is not None and "ngh_rel" not in given:
        opts["ngh_rel"] = None
    opts.update(given)
    if variant == "moba":
        return AdaptiveMOBA(**opts, budget=budget)
    return MOBA(**opts)


def ngh_per_unit(opts: dict, problem) -> dict:
    """Table 1's neighbourhood is per unit (a length for metres, an angle for degrees): on another robot's
    problem (one with a ``model``) the Hexa-shaped default ``ngh`` becomes one entry per design variable,
    by the variable's unit. Other options are returned unchanged."""
    model = getattr(problem, "model", None)
    if model is None or opts.get("ngh") != TABLE1_NGH:
        return opts
    return dict(opts, ngh=[TABLE1["ngh_angle_deg"] if v.unit == "deg" else TABLE1["ngh_length"]
                           for v in model.variables])
