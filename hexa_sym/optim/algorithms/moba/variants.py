"""The named Bees Algorithm configurations the runner offers: ``"moba-paper"`` and ``"moba"``.

Their options live in their typed options classes (:class:`~hexa_sym.optim.algorithms.options.MobaPaperOptions`,
:class:`~hexa_sym.optim.algorithms.options.MobaOptions`); :data:`MOBA_VARIANTS` lists their algorithm
options with the defaults, and :func:`make_moba` builds one from a name, option overrides and a budget.
"""
from __future__ import annotations

from typing import Any

from hexa_sym.errors import InvalidOptionError
from hexa_sym.optim.algorithms.moba.core import MOBA
from hexa_sym.optim.algorithms.options import TABLE1_NGH, MobaOptions, MobaPaperOptions

__all__ = ["MOBA_VARIANTS", "TABLE1_NGH", "make_moba"]

_CLASSES = {cls.name: cls for cls in (MobaPaperOptions, MobaOptions)}

#: Every algorithm option of each named variant, with its default (option name -> default value). Run
#: options (the ``n_nondominated`` stopping rule) are not algorithm options and are not listed here.
MOBA_VARIANTS: dict[str, dict[str, Any]] = {
    name: {k: v for k, v in cls.defaults().items() if k not in cls.run_only} for name, cls in _CLASSES.items()}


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
    unknown = sorted(set(given) - set(MOBA_VARIANTS[variant]))
    if unknown:
        raise InvalidOptionError(f"unknown option{'s' if len(unknown) > 1 else ''} for {variant!r}: {', '.join(unknown)} "
                                 f"(valid: {', '.join(sorted(MOBA_VARIANTS[variant]))})")
    return _CLASSES[variant].from_dict(given).build(budget)
