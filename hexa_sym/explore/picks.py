"""Decision-making picks on a front: the knee point and pymoo's pseudo-weights.

Every front is maximised (η_J, η_M, ...); pymoo minimises, so the picks run on F = −objectives.
"""
from __future__ import annotations

import itertools

import numpy as np

#: Slider steps of the pseudo-weight tables: 2 objectives w_1 = 0, 0.01, ..., 1; 3 objectives on the
#: simplex in steps of 0.05.
WEIGHT_STEPS = {2: 100, 3: 20}


def _normalised(Fmin: np.ndarray) -> np.ndarray:
    ideal, nadir = Fmin.min(axis=0), Fmin.max(axis=0)
    span = np.where(nadir > ideal, nadir - ideal, 1.0)
    return (Fmin - ideal) / span


def knee_point(objectives) -> tuple[int, list[int]]:
    """The knee of a front and pymoo's high trade-off points.

    The knee is, among the high trade-off points of :class:`pymoo.mcdm.high_tradeoff.HighTradeoffPoints`
    (all points if pymoo finds none), the one farthest on the ideal side of the hyperplane
    Σ_k f̂_k = 1, f̂ the minimised objectives scaled to [0, 1] by the front's ideal and nadir points
    (through the extreme points of a two-objective front).

    Parameters
    ----------
    objectives : (n, m) array of maximised objectives

    Returns
    -------
    (int, list of int)
        The knee's row and the rows of pymoo's high trade-off points (empty when it finds none).
    """
    from pymoo.mcdm.high_tradeoff import HighTradeoffPoints
    Fmin = -np.asarray(objectives, float)
    if len(Fmin) < 3:
        return 0, []
    with np.errstate(all="ignore"):
        S = HighTradeoffPoints().do(Fmin)
    high = [] if S is None else sorted(int(i) for i in np.atleast_1d(S))
    cand = np.array(high if high else range(len(Fmin)))
    depth = 1.0 - _normalised(Fmin)[cand].sum(axis=1)
    return int(cand[int(np.argmax(depth))]), high


def weight_grid(m: int) -> np.ndarray:
    """The pseudo-weight vectors of the slider(s): (k, m) rows summing to one (:data:`WEIGHT_STEPS`)."""
    n = WEIGHT_STEPS.get(m, 10)
    rows = [c for c in itertools.product(range(n + 1), repeat=m - 1) if sum(c) <= n]
    return np.array([[*c, n - sum(c)] for c in rows], float) / n


def pseudo_weight_picks(objectives, weights: np.ndarray) -> list[int]:
    """pymoo's :class:`~pymoo.mcdm.pseudo_weights.PseudoWeights` pick for every weight row (w_k the
    weight of objective k)."""
    from pymoo.mcdm.pseudo_weights import PseudoWeights
    Fmin = -np.asarray(objectives, float)
    out = []
    with np.errstate(all="ignore"):
        for w in weights:
            out.append(int(PseudoWeights(w).do(Fmin)))
    return out


def nondominated(objectives) -> np.ndarray:
    """Rows (sorted) of the non-dominated points of maximised objectives (duplicates kept once; rows with a
    non-finite objective left out)."""
    F = np.asarray(objectives, float)
    keep = []
    for i, f in enumerate(F):
        if not np.isfinite(f).all():
            continue
        dom = np.all(F >= f, axis=1) & np.any(F > f, axis=1)
        same = np.all(F == f, axis=1)
        if not dom.any() and not same[:i].any():
            keep.append(i)
    return np.array(keep, int)
