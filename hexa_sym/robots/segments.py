"""Minimum distance between two segments: stated once in CasADi SX (branch-free for generated code),
with its numpy twin derived from that statement (:func:`segment_distance`, through
:func:`hexa_sym.robots.sx_numpy.numpy_function`).

The contract robots' generated C comes from the same SX. The Hexa's hand-written C
(``codegen/hexa_links.h``, used by ``hexa_batch.c``) is the one other copy; it is held equal to this
statement by the tests that compare the Hexa's compiled rod and arm distances with its VM path, which
reduces with :func:`segment_distance`.
"""
from __future__ import annotations

import functools

import casadi as ca
import numpy as np


def _clamp01(x):
    return ca.fmin(ca.fmax(x, 0), 1)


def segment_distance_sx(p1, q1, p2, q2):
    """Minimum distance between segments [p1, q1] and [p2, q2] (each (3,) SX), as an SX scalar.

    Ericson, *Real-Time Collision Detection*, 5.1.9, with the branches written as ``if_else`` (both
    sides are evaluated, the unused one is discarded, so a degenerate denominator does no harm).
    Both segments must have positive length.
    """
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = ca.dot(d1, d1)
    e = ca.dot(d2, d2)
    f = ca.dot(d2, r)
    c = ca.dot(d1, r)
    b = ca.dot(d1, d2)
    denom = a * e - b * b
    s = ca.if_else(denom > 0, _clamp01((b * f - c * e) / denom), 0)
    t = (b * s + f) / e
    s = ca.if_else(t < 0, _clamp01(-c / a), ca.if_else(t > 1, _clamp01((b - c) / a), s))
    t = _clamp01(t)
    diff = (p1 + d1 * s) - (p2 + d2 * t)
    return ca.sqrt(ca.dot(diff, diff))


@functools.lru_cache(maxsize=None)
def _segment_numpy():
    from hexa_sym.robots.sx_numpy import numpy_function
    x = ca.SX.sym("x", 12)
    f = ca.Function("segment_distance", [x], [segment_distance_sx(x[0:3], x[3:6], x[6:9], x[9:12])])
    return numpy_function(f)


def segment_distance(p1, q1, p2, q2) -> np.ndarray:
    """Minimum distance between segments [p1, q1] and [p2, q2], arrays (..., 3) (broadcast) -> (...).

    The numpy twin of :func:`segment_distance_sx`, evaluated from its SX instructions (one statement of
    the rule); a degenerate pair gives what the generated C gives.
    """
    p1, q1, p2, q2 = np.broadcast_arrays(*(np.asarray(a, float) for a in (p1, q1, p2, q2)))
    shape = p1.shape[:-1]
    X = np.concatenate([p1, q1, p2, q2], axis=-1).reshape(-1, 12)
    return _segment_numpy()(X)[0].reshape(shape)
