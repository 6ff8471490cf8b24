"""Constrained Pareto domination (feasibility first, Deb 2000) and sorting used by the Bees Algorithms."""
from __future__ import annotations

import numpy as np
from moocore import is_nondominated, pareto_rank
from pymoo.operators.survival.rank_and_crowding.metrics import calc_crowding_distance, get_crowding_function

__all__ = ["crowding_distance", "prune_crowding", "constrained_dominates", "constrained_nondominated", "constrained_sort"]


def crowding_distance(F: np.ndarray) -> np.ndarray:
    """NSGA-II crowding distance of one front.

    Parameters
    ----------
    F : ndarray, shape (k, n_obj)

    Returns
    -------
    ndarray, shape (k,)
        ``inf`` for the boundary points and for every point of a front of <= 2 points.
    """
    if len(F) <= 2:
        return np.full(len(F), np.inf)
    return calc_crowding_distance(np.asarray(F, dtype=float))


def constrained_dominates(Fa: np.ndarray, cva: np.ndarray, Fb: np.ndarray, cvb: float) -> np.ndarray:
    """Whether each row ``a`` constrained-dominates the single point ``b``.

    Feasibility first (Deb's constrained domination): a feasible point (``CV <= 0``)
    dominates an infeasible one; of two infeasible points the one with the smaller total
    constraint violation ``CV`` dominates; two feasible points compare by Pareto
    dominance of their objective vectors (minimisation).

    Parameters
    ----------
    Fa : ndarray, shape (k, n_obj)
        Objective vectors of the candidates.
    cva : ndarray, shape (k,)
        Their total constraint violations.
    Fb : ndarray, shape (n_obj,)
        Objective vector of the reference point.
    cvb : float
        Its total constraint violation.

    Returns
    -------
    ndarray of bool, shape (k,)
    """
    Fa = np.atleast_2d(np.asarray(Fa, dtype=float))
    cva = np.asarray(cva, dtype=float).reshape(-1)
    fa, fb = cva <= 0.0, cvb <= 0.0
    if not fb:
        return fa | (cva < cvb)
    pareto = np.all(Fa <= Fb, axis=1) & np.any(Fa < Fb, axis=1)
    return fa & pareto


def constrained_nondominated(F: np.ndarray, CV: np.ndarray) -> np.ndarray:
    """Mask of the members not constrained-dominated by any other member.

    If any member is feasible the result is the Pareto non-dominated subset of the
    feasible members (duplicates of a non-dominated objective vector are all kept);
    otherwise it is the set of members with the smallest constraint violation.

    Parameters
    ----------
    F : ndarray, shape (k, n_obj)
    CV : ndarray, shape (k,)

    Returns
    -------
    ndarray of bool, shape (k,)
    """
    F = np.asarray(F, dtype=float)
    CV = np.asarray(CV, dtype=float).reshape(-1)
    feas = CV <= 0.0
    mask = np.zeros(len(F), dtype=bool)
    if feas.any():
        idx = np.flatnonzero(feas)
        mask[idx[is_nondominated(F[idx], keep_weakly=True)]] = True
    elif len(F):
        mask = CV == CV.min()
    return mask


def constrained_sort(F: np.ndarray, CV: np.ndarray, random_state: np.random.Generator):
    """Sort by constrained non-dominated rank, ties broken by crowding distance.

    Feasible members come first, ranked by non-dominated sorting of ``F``; the
    infeasible ones follow, ranked by ascending ``CV`` (members with equal ``CV`` share
    a rank).  This is the front structure of non-dominated sorting under Deb's
    constrained domination.  Within a rank, members with the larger crowding distance
    (computed in objective space within that rank) come first; remaining ties
    (e.g. several boundary points with infinite crowding) are broken at random with
    ``random_state``.

    Parameters
    ----------
    F : ndarray, shape (k, n_obj)
    CV : ndarray, shape (k,)
    random_state : numpy.random.Generator

    Returns
    -------
    order : ndarray of int, shape (k,)
        Indices of the members, best first.
    rank : ndarray of int, shape (k,)
    crowding : ndarray of float, shape (k,)
    """
    F = np.asarray(F, dtype=float)
    CV = np.asarray(CV, dtype=float).reshape(-1)
    k = len(F)
    rank = np.zeros(k, dtype=int)
    feas = CV <= 0.0
    fi, ii = np.flatnonzero(feas), np.flatnonzero(~feas)
    base = 0
    if fi.size:
        rank[fi] = pareto_rank(F[fi])
        base = int(rank[fi].max()) + 1
    if ii.size:
        _, inv = np.unique(CV[ii], return_inverse=True)
        rank[ii] = base + inv.reshape(-1)
    crowd = np.zeros(k)
    for r in np.unique(rank):
        idx = np.flatnonzero(rank == r)
        crowd[idx] = crowding_distance(F[idx])
    tiebreak = random_state.random(k)
    order = np.lexsort((tiebreak, -crowd, rank))
    return order, rank, crowd



def prune_crowding(F: np.ndarray, size: int) -> np.ndarray:
    """Mask of ``size`` well-spread members: iteratively drop the most crowded one (pymoo's ``"pcd"``).

    Boundary points are kept; ties keep the earlier member; no random numbers are used.  Below
    ``2 * n_obj + 1`` kept points, or when an objective is constant, plain crowding distance ranks them.

    Parameters
    ----------
    F : ndarray, shape (k, n_obj)
        A mutually non-dominated set.
    size : int
        Members to keep (all of them if ``size >= k``).

    Returns
    -------
    ndarray of bool, shape (k,)
    """
    F = np.asarray(F, dtype=float)
    k = len(F)
    if size >= k:
        return np.ones(k, dtype=bool)
    if size <= 2 * F.shape[1] or np.any(np.ptp(F, axis=0) == 0):
        d = crowding_distance(F)
    else:
        d = get_crowding_function("pcd").do(F, n_remove=k - size)
    d = np.nan_to_num(d, nan=0.0, posinf=np.inf)
    order = np.argsort(-d, kind="stable")
    mask = np.zeros(k, dtype=bool)
    mask[order[:size]] = True
    return mask
