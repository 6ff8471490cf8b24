"""The options a run is given, resolved against the algorithm's typed options and recorded in the manifest.

The options themselves (names, defaults, rules, factory) are the algorithm's own typed options class
(:mod:`hexa_sym.optim.algorithms.options`). Here: :func:`resolve_options` turns the options a caller gave
(a dict, e.g. from ``hexa optimize -o key=value``) into every option of the algorithm, checked, as JSON
data (:func:`canonical`), which is what the run manifest records and a resume compares.
"""
from __future__ import annotations

import json
from typing import Any

from hexa_sym.errors import InvalidOptionError
from hexa_sym.serialize import jsonable

__all__ = ["check_options", "resolve_options", "canonical", "manifest_value"]


def check_options(algo: str, opts: dict) -> None:
    """Check a complete option dict of ``algo`` (every value, and the rules between options).

    Raises
    ------
    InvalidOptionError
        Naming the first bad option, what it must be, and the value given.
    """
    from hexa_sym.optim.algorithms import check_algo
    check_algo(algo)(**opts)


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

    Returns
    -------
    dict
        ``check_algo(algo).from_dict(given).to_dict()`` as JSON data (:func:`canonical`).

    Raises
    ------
    InvalidOptionError
        An unknown option (the message lists the accepted ones) or a value of the wrong type or range
        (:meth:`hexa_sym.optim.algorithms.options.AlgoOptions.from_dict`).
    """
    from hexa_sym.optim.algorithms import check_algo
    return canonical(check_algo(algo).from_dict(given).to_dict())
