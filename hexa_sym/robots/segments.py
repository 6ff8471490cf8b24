"""Symbolic (CasADi SX) minimum distance between two segments, branch-free for generated code."""
from __future__ import annotations

import casadi as ca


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
