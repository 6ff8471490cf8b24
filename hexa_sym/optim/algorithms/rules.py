"""The shared rules of option values: what each option of an algorithm must be, and the message if not.

Every typed options class of :mod:`hexa_sym.optim.algorithms.options` states its options' rules with these
(:class:`OptionRule` and its makers), and :func:`check_value` raises the one message form,
e.g. ``moba option n must be an integer >= 1, got 'abc'; give a value of that type``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from hexa_sym.errors import InvalidOptionError
from hexa_sym.validators import is_finite_number, is_int

__all__ = ["OptionRule", "int_at_least", "real_in", "positive_number_or_list", "one_of", "BOOL", "DICT", "STR",
           "check_value"]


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
    return is_int(v)


def _is_real(v) -> bool:
    return is_finite_number(v)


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
STR = OptionRule("a string", lambda v: isinstance(v, str))


def check_value(algo: str, name: str, value, rule: OptionRule | None) -> None:
    """Raise :class:`InvalidOptionError` if ``value`` does not fit ``rule`` (option ``name`` of ``algo``;
    no rule: any value)."""
    if rule is None or (value is None and rule.none_ok):
        return
    try:
        ok = rule.check(value)
    except TypeError:
        ok = False
    if not ok:
        raise InvalidOptionError(f"{algo} option {name} must be {rule.expected}, got {value!r}; give a value "
                                 "of that type")
