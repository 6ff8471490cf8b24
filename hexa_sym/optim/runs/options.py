"""Typed rules of the optimisers' options: the one place option values are checked.

:data:`OPTION_RULES` maps each optimiser to ``{option name: OptionRule}``; :func:`check_options` checks a
complete option dict (defaults merged with what the user gave) and raises
:class:`~hexa_sym.errors.InvalidOptionError` naming the optimiser, the option, the expected type and the
value, e.g. ``moba option n must be an integer >= 1, got 'abc'``. Options without a spec (eps-ipopt's
less common keyword arguments) pass through unchecked; the function that receives them checks them.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Callable

from hexa_sym.errors import InvalidOptionError
from hexa_sym.serialize import jsonable
from hexa_sym.optim.algorithms.moba.adaptive import RECRUITMENTS, SITE_SELECTIONS

__all__ = ["OptionRule", "OPTION_RULES", "check_options", "check_value", "resolve_options", "canonical",
           "manifest_value"]


@dataclass(frozen=True)
class OptionRule:
    """One option: what it must be (``expected``, for messages) and the test of a value.

    Parameters
    ----------
    expected : str
        Human description, e.g. "an integer >= 1".
    check : callable
        ``check(value) -> bool``: True if the value is acceptable.
    none_ok : bool
        None ("use the default rule") is also acceptable.
    """

    expected: str
    check: Callable[[Any], bool]
    none_ok: bool = False


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_real(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def int_at_least(lo: int, none_ok: bool = False) -> OptionRule:
    """An integer >= ``lo`` (a float with an integer value, e.g. 30.0 from JSON, is accepted)."""
    def check(v):
        return (_is_int(v) or (_is_real(v) and float(v).is_integer())) and v >= lo
    return OptionRule(f"an integer >= {lo}" + (" or null" if none_ok else ""), check, none_ok)


def real_in(lo: float, hi: float, lo_open=True, hi_open=False, none_ok: bool = False) -> OptionRule:
    """A finite number in the interval (lo, hi] (open/closed ends as given)."""
    def check(v):
        return _is_real(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    text = f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
    return OptionRule(text + (" or null" if none_ok else ""), check, none_ok)


def positive_number_or_list(n: int, none_ok: bool = False) -> OptionRule:
    """A positive finite number or a list of ``n`` of them (per design variable)."""
    def check(v):
        if _is_real(v):
            return v > 0
        return isinstance(v, (list, tuple)) and len(v) == n and all(_is_real(x) and x > 0 for x in v)
    return OptionRule(f"a positive number or a list of {n} positive numbers" + (" or null" if none_ok else ""),
                      check, none_ok)


def one_of(*choices) -> OptionRule:
    return OptionRule("one of " + ", ".join(repr(c) for c in choices), lambda v: v in choices)


BOOL = OptionRule("true or false", lambda v: isinstance(v, bool))
DICT = OptionRule("a JSON object (dict)", lambda v: isinstance(v, dict), none_ok=True)

#: Specification of every checked option of each optimiser.
OPTION_RULES: dict[str, dict[str, OptionRule]] = {
    "moba": {"n": int_at_least(1), "m": int_at_least(1), "nsp": int_at_least(1),
             "ngh": positive_number_or_list(5, none_ok=True), "ngh_rel": positive_number_or_list(5, none_ok=True),
             "shrink": real_in(0.0, 1.0, none_ok=True), "abandon": BOOL, "stlim": int_at_least(1),
             "archive_size": int_at_least(1, none_ok=True),
             "centre_rule": OptionRule("a centre rule name (a string)", lambda v: isinstance(v, str)),
             "n_nondominated": int_at_least(1, none_ok=True)},
    "nsga2": {"pop_size": int_at_least(2), "n_offsprings": int_at_least(1, none_ok=True),
              "front": one_of("archive", "population")},
    "eps-ipopt": {"n_levels": int_at_least(1), "sweep": one_of("eta_M", "both"), "ipopt_options": DICT,
                  "n_starts": int_at_least(1), "n_extreme_starts": int_at_least(1), "retries": int_at_least(0),
                  "smoothing": real_in(0.0, math.inf, lo_open=False, hi_open=True),
                  "reach_margin": real_in(0.0, 1.0, lo_open=False, hi_open=True),
                  "constraint_margin": real_in(0.0, 1.0, lo_open=False, hi_open=True)},
}


# the same rules for the variants and peers of the algorithm registry (options they do not have are never
# looked up: the registry's defaults decide which names exist)
OPTION_RULES["moba-paper"] = OPTION_RULES["moba"]
# hexa_sym's own Bees Algorithm sizes itself from the budget: its sizes may be null ("follow the budget")
OPTION_RULES["moba"] = {
    **{k: int_at_least(1, none_ok=True) for k in ("n", "m", "e", "nep", "nsp", "n_scouts")},
    "ngh": OPTION_RULES["moba-paper"]["ngh"], "ngh_rel": OPTION_RULES["moba-paper"]["ngh_rel"],
    "shrink": real_in(0.0, 1.0), "grow": real_in(0.0, math.inf, hi_open=True), "stlim": int_at_least(1),
    "abandon": BOOL, "adapt": BOOL, "site_selection": one_of(*SITE_SELECTIONS),
    "recruitment": one_of(*RECRUITMENTS), "archive_size": int_at_least(1, none_ok=True),
    "n_nondominated": int_at_least(1, none_ok=True)}
for _peer in ("sms-emoa", "age-moea2", "moead"):
    OPTION_RULES[_peer] = {k: OPTION_RULES["nsga2"][k] for k in ("pop_size", "n_offsprings")}


def check_value(algo: str, name: str, value) -> None:
    """Raise :class:`InvalidOptionError` if ``value`` does not fit option ``name`` of ``algo``."""
    spec = OPTION_RULES.get(algo, {}).get(name)
    if spec is None or (value is None and spec.none_ok):
        return
    try:
        ok = spec.check(value)
    except TypeError:
        ok = False
    if not ok:
        raise InvalidOptionError(f"{algo} option {name} must be {spec.expected}, got {value!r}; give a value "
                                 "of that type")


def check_options(algo: str, opts: dict) -> None:
    """Check every option of a complete option dict of ``algo`` and the rules between options.

    Raises
    ------
    InvalidOptionError
        Naming the first bad option, what it must be, and the value given.
    """
    for name, value in opts.items():
        check_value(algo, name, value)
    if algo in ("moba", "moba-paper"):
        if opts.get("m") is not None and opts.get("n") is not None and opts["m"] > opts["n"]:
            raise InvalidOptionError(f"{algo} option m (selected sites, {opts['m']}) must not exceed n (scout "
                                     f"bees, {opts['n']}); lower m or raise n")
        if opts.get("ngh") is not None and opts.get("ngh_rel") is not None:
            raise InvalidOptionError(f"{algo} options ngh (absolute radii) and ngh_rel (fraction of the range) "
                                     "exclude each other; give one of them")
        a, k = opts.get("archive_size"), opts.get("n_nondominated")
        if a is not None and k is not None and a < k:
            raise InvalidOptionError(f"{algo} option archive_size={a} is below n_nondominated={k}: the run could "
                                     "never stop on n_nondominated; raise archive_size or lower n_nondominated")


def manifest_value(obj):
    """Option values as JSON data; anything else cannot be recorded in the manifest."""
    try:
        return jsonable(obj, strict=True)
    except TypeError as exc:
        raise InvalidOptionError(f"{exc}: it cannot be recorded in the manifest (use numbers, strings, "
                                 "lists or dicts)") from None


def canonical(obj):
    """JSON round trip, so values compare the way they are stored in the manifest."""
    return json.loads(json.dumps(manifest_value(obj)))


def resolve_options(algo: str, given: dict[str, Any]) -> dict[str, Any]:
    """Every option of ``algo``: its defaults updated with ``given``, checked (unknown names, values).

    Raises
    ------
    InvalidOptionError
        An unknown option (the message lists the accepted ones) or a value of the wrong type or range
        (:func:`hexa_sym.optim.runs.options.check_options`).
    """
    from hexa_sym.optim.algorithms import default_options
    opts = default_options(algo)
    unknown = sorted(set(given) - set(opts))
    if unknown:
        raise InvalidOptionError(
            f"unknown {algo} option{'s' if len(unknown) > 1 else ''} {', '.join(unknown)}; accepted: "
            f"{', '.join(sorted(opts))}")
    if "ngh_rel" in opts and given.get("ngh_rel") is not None and "ngh" not in given:
        opts["ngh"] = None          # ngh_rel replaces the Table 1 radii
    opts.update(given)
    check_options(algo, opts)
    return canonical(opts)
