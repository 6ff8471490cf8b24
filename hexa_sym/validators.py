"""Shared validators of numbers given by users (options, design classes, the CLI): the one home of
"is this a finite number", "a positive one", "an integer >= 1".

Each raises :class:`~hexa_sym.errors.InvalidOptionError` (a ``ValueError``) unless the caller passes
another error class, with a message naming the value and what to give.
"""
from __future__ import annotations

import math

import numpy as np

from hexa_sym.errors import InvalidOptionError


def is_number(x) -> bool:
    """True for a real number (int, float, numpy scalar), False for bool, str, None and the rest."""
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def is_int(x, minimum: int | None = None) -> bool:
    """True for an integer (int or numpy integer, not a bool) that is >= ``minimum`` when one is given."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
        return False
    return minimum is None or int(x) >= minimum


def is_finite_number(x) -> bool:
    """True for a real number that is finite (bools, NaN and ±inf are not)."""
    return is_number(x) and math.isfinite(float(x))


def is_positive_number(x, finite: bool = True) -> bool:
    """True for a real number > 0 (and finite, unless ``finite`` is False)."""
    return is_number(x) and float(x) > 0 and (not finite or math.isfinite(float(x)))


def as_finite_float(value, refuse) -> float:
    """``value`` as a finite float, refusing booleans, non-numbers, NaN and ±inf (strings of numbers are
    read): the one rule of the design classes' numbers. ``refuse(kind, shown)`` makes the exception to
    raise, ``kind`` "boolean", "number" (not a number) or "finite", ``shown`` the value (as a float for
    "finite")."""
    if isinstance(value, (bool, np.bool_)):
        raise refuse("boolean", value)
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise refuse("number", value) from None
    if not math.isfinite(v):
        raise refuse("finite", v)
    return v


def check_finite(x, name: str, error=InvalidOptionError) -> float:
    """``x`` as a finite float, else ``error`` naming ``name``."""
    if not is_number(x) or not math.isfinite(float(x)):
        raise error(f"{name} must be a finite number, got {x!r}")
    return float(x)


def check_positive(x, name: str, error=InvalidOptionError) -> float:
    """``x`` as a finite float > 0, else ``error`` naming ``name``."""
    if not is_number(x) or not math.isfinite(float(x)) or float(x) <= 0:
        raise error(f"{name} must be positive and finite, got {x!r}")
    return float(x)


def check_int(x, name: str, minimum: int = 1, error=InvalidOptionError, what: str = "") -> int:
    """``x`` as an int >= ``minimum`` (bools refused), else ``error`` naming ``name``."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)) or int(x) < minimum:
        raise error(f"{name} must be an integer >= {minimum}{what}, got {x!r}; give {minimum} or more")
    return int(x)


def check_n_threads(n_threads) -> int:
    """``n_threads`` as an int >= 1 (threads of the compiled evaluator), else :class:`InvalidOptionError`."""
    return check_int(n_threads, "n_threads", 1, what=" (threads of the compiled evaluator)")
