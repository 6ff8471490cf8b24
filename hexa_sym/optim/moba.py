"""Multi-objective Bees Algorithm (Pham & Ghanbarzadeh 2007) as a generic pymoo algorithm.

The algorithm follows the steps of docs/optimisers/bees-algorithm.md (the description used by
Mirshekari et al. 2016 for the Hexa robot):

1. ``n`` scout bees are placed uniformly at random in the box bounds and evaluated.
2. The population is sorted by Pareto dominance (non-dominated sorting, ties broken
   by crowding distance).
3. The first ``m`` members of the sorted population are the selected sites.
4. Around every site ``nsp`` bees are placed uniformly at random within the
   neighbourhood radius ``ngh`` (clipped to the bounds).
5. They are evaluated and each neighbourhood's non-dominated set is formed.
6. The best member of each neighbourhood replaces the site's centre.
7. The global Pareto archive is updated with every evaluated bee.
8. The remaining ``n - m`` bees scout at random.
9. Steps 2-8 repeat until the termination criterion is met (the paper: until the
   archive holds 120 non-dominated solutions, see :class:`NonDominatedTermination`).

Nothing in this module knows about the Hexa robot: :class:`MOBA` works on any pymoo
:class:`~pymoo.core.problem.Problem` with real variables and finite box bounds.  For the
Hexa problem the paper's Table 1 radii (0.02 m for the lengths, 2 degrees for
``theta_P``) are passed as an absolute per-variable ``ngh`` array by the caller, e.g.
``MOBA(ngh=[0.02, 0.02, 2.0, 0.02, 0.02])`` when ``theta_P`` is expressed in degrees.

Example
-------
>>> from pymoo.optimize import minimize
>>> from pymoo.problems import get_problem
>>> from hexa_sym.optim.moba import MOBA, moba_termination
>>> res = minimize(get_problem("zdt1", n_var=5), MOBA(n=50, m=20, nsp=10),
...                moba_termination(n_max_evals=2000), seed=1)  # doctest: +SKIP
"""
from __future__ import annotations

import logging

import numpy as np
from moocore import is_nondominated, pareto_rank
from pymoo.core.algorithm import Algorithm
from pymoo.core.initialization import Initialization
from pymoo.core.population import Population
from pymoo.core.termination import TerminateIfAny, Termination
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.operators.survival.rank_and_crowding.metrics import (
    calc_crowding_distance,
    get_crowding_function,
)
from pymoo.termination.max_eval import MaximumFunctionCallTermination
from pymoo.termination.max_gen import MaximumGenerationTermination
from pymoo.termination.max_time import TimeBasedTermination
from pymoo.util.display.multi import MultiObjectiveOutput
from pymoo.util.display.single import SingleObjectiveOutput

__all__ = [
    "MOBA",
    "NonDominatedTermination",
    "moba_termination",
    "constrained_sort",
    "constrained_nondominated",
    "constrained_dominates",
]

logger = logging.getLogger(__name__)

#: Generic default neighbourhood radius, as a fraction of each variable's range, used
#: when neither ``ngh`` nor ``ngh_rel`` is given.  (Table 1 of the Hexa paper
#: corresponds to 2 %-40 % of the ranges, 14 % on average.)
DEFAULT_NGH_REL = 0.1

_CENTRE_RULES = ("dominating-random", "dominating-crowding")


# ---------------------------------------------------------------------------------------
# Constrained domination helpers (feasibility first, Deb 2000)
# ---------------------------------------------------------------------------------------


def _crowding(F: np.ndarray) -> np.ndarray:
    """NSGA-II crowding distance of one front (``inf`` for fronts of <= 2 points)."""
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
        crowd[idx] = _crowding(F[idx])
    tiebreak = random_state.random(k)
    order = np.lexsort((tiebreak, -crowd, rank))
    return order, rank, crowd


# ---------------------------------------------------------------------------------------
# The algorithm
# ---------------------------------------------------------------------------------------


class MOBA(Algorithm):
    r"""Multi-objective Bees Algorithm (Pham & Ghanbarzadeh 2007).

    Each iteration evaluates exactly ``m * nsp + (n - m)`` new points (``nsp`` bees in
    each of the ``m`` selected neighbourhoods, plus ``n - m`` random scouts); the initial
    iteration evaluates the ``n`` initial scouts.  With the paper's defaults that is 150
    evaluations, then 2180 per iteration.  These are the counts seen by pymoo's
    evaluator (``algorithm.evaluator.n_eval``); no point is ever evaluated twice.

    **Population and sites.**  The population holds ``n`` members: the ``m`` site
    centres of the previous iteration and the ``n - m`` scouts.  At the start of an
    iteration it is sorted by :func:`constrained_sort` (constrained non-dominated rank,
    then descending crowding distance within the rank, then random) and its first ``m``
    members become the selected sites; the other members are discarded (they remain in
    the archive if they are non-dominated).

    **Neighbourhood search.**  Bee ``x' = clip(c + u * r, xl, xu)`` with
    ``u ~ U(-1, 1)^{n_var}`` for a site centre ``c`` of radius vector ``r``.

    **"Best" member of a neighbourhood (step 6).**  The paper does not define it; here:
    let ``N`` be the constrained-non-dominated subset of the site centre plus its
    ``nsp`` bees.  If no bee constrained-dominates the centre, the centre stays (the
    site *did not improve*).  Otherwise the new centre is a member of ``N`` that
    constrained-dominates the old centre (such a member exists by transitivity), picked
    uniformly at random with the algorithm's RNG (``centre_rule="dominating-random"``,
    default) or the one with the largest crowding distance within ``N``, random among
    ties (``centre_rule="dominating-crowding"``).  So a site only ever moves to a point
    that dominates it, and a centre is never replaced by a worse or incomparable point.

    **Constraints.**  Feasibility first / constrained domination (Deb 2000): a
    feasible solution dominates an infeasible one, two infeasible ones compare by total
    constraint violation ``CV`` (pymoo's ``CV`` attribute, feasible iff ``CV <= 0``,
    i.e. pymoo's ``feas``), two feasible ones by Pareto dominance of ``F``.  This rule
    is used in the sorting (step 2) and the site update (step 6).  Only feasible points
    enter the archive.

    **Archive (``opt``).**  The global Pareto archive holds the non-dominated
    feasible solutions among all points evaluated so far; duplicates (identical
    objective vectors) are removed, keeping the earliest found.  It is the algorithm's
    ``opt``, hence ``res.X`` / ``res.F`` of :func:`pymoo.optimize.minimize`.  It is
    unbounded by default (paper behaviour); with ``archive_size`` it is truncated by
    pruning crowding distance (pymoo's ``"pcd"``: iteratively drop the most crowded
    point, boundary points kept, ties keep the older member) whenever it grows beyond
    the cap.  The archive never feeds back into the search, and the truncation uses no
    random numbers, so a capped run visits exactly the same points as an uncapped run
    with the same seed.  While no feasible point has been found, ``opt`` is the least
    infeasible point evaluated so far and ``res.X`` is ``None`` unless
    ``return_least_infeasible=True``, as in pymoo.

    **Options (off by default = paper behaviour).**  ``shrink``: when a site does not
    improve, its radius is multiplied by ``shrink`` (0 < shrink < 1); the radius is
    inherited by the new centre when it improves, and a fresh site (a scout newly
    selected) starts at the initial radius.  ``abandon``: a site that has not improved
    for ``stlim`` consecutive iterations is dropped from the population (its best
    point stays in the archive if non-dominated); at the next sorting its slot is
    filled by the best of the random scouts.  At most ``n - m`` sites are abandoned per
    iteration (the most stagnant first) so that ``m`` sites can always be selected and
    the per-iteration evaluation count stays exact.

    **Random numbers** come only from pymoo's seeded ``algorithm.random_state``
    (``numpy.random.Generator`` created from ``seed`` in :meth:`setup`), so
    ``minimize(problem, MOBA(), seed=1)`` is reproducible and a deep copy / pickle of
    the algorithm taken between iterations continues identically.

    **Termination.**  Any pymoo termination works ("n_eval", "n_gen", "time",
    :class:`NonDominatedTermination`, :func:`moba_termination`).  pymoo checks it after
    each completed iteration, so with ``("n_eval", B)`` the final count is
    ``n_eval < B + m * nsp + (n - m)`` (at most one iteration of overshoot; the
    initial ``n`` scouts are always evaluated).

    Parameters
    ----------
    n : int, default 150
        Number of scout bees (population size), Table 1.
    m : int, default 70
        Number of selected sites, ``1 <= m <= n``.
    nsp : int, default 30
        Bees recruited around each selected site.
    ngh : float or array_like of shape (n_var,), optional
        Neighbourhood radius per variable, in the variables' own (absolute) units.
    ngh_rel : float or array_like of shape (n_var,), optional
        Neighbourhood radius as a fraction of each variable's range ``xu - xl``.
        Mutually exclusive with ``ngh``; if neither is given ``ngh_rel =
        DEFAULT_NGH_REL`` (0.1).
    shrink : float, optional
        Neighbourhood shrinking factor in (0, 1) applied when a site does not improve.
        ``None`` (default): no shrinking.
    abandon : bool, default False
        Abandon sites that stagnate for ``stlim`` iterations.
    stlim : int, default 10
        Stagnation limit for ``abandon``.
    archive_size : int, optional
        Cap of the Pareto archive (crowding-distance truncation); ``None`` = unbounded.
    centre_rule : {"dominating-random", "dominating-crowding"}
        How the new site centre is chosen (see above).
    sampling : pymoo Sampling, ndarray or Population, optional
        Initial scouts (pymoo semantics).  Default: uniform random in the bounds.  If it
        yields fewer than ``n`` points the rest are sampled at random; if more, only the
        first ``n`` are used.
    output : pymoo Output, optional
        Display columns; default pymoo's multi- (or single-) objective output.
    **kwargs
        Passed to :class:`pymoo.core.algorithm.Algorithm` (``termination``,
        ``callback``, ``verbose``, ``seed``, ``save_history``, ...).

    Attributes
    ----------
    pareto_archive : Population
        The global Pareto archive (also ``opt`` once a feasible point was found).
    n_evals_per_iteration : int
        ``m * nsp + n - m``.

    Notes
    -----
    Checkpointing: the whole algorithm (problem, evaluator, termination, RNG, archive)
    pickles; the problem object must therefore be picklable itself.  ``save_history``
    deep-copies the algorithm every iteration, archive included, which gets expensive
    with an unbounded archive.

    Measured on ZDT1 (``n_var=5``, ref point (1.1, 1.1), <= 20000 evaluations, i.e.
    9 iterations of the Table 1 sizes, seeds 1-5; pymoo 0.6.2): NSGA-II (pop 100)
    0.870-0.871; MOBA default (``ngh_rel=0.1``) 0.78-0.85; ``ngh_rel=0.3`` 0.845-0.872.
    With so few iterations the radius matters more than anything else.
    """

    def __init__(
        self,
        n: int = 150,
        m: int = 70,
        nsp: int = 30,
        ngh=None,
        ngh_rel=None,
        shrink: float | None = None,
        abandon: bool = False,
        stlim: int = 10,
        archive_size: int | None = None,
        centre_rule: str = "dominating-random",
        sampling=None,
        output=None,
        **kwargs,
    ):
        super().__init__(output=output, **kwargs)
        n, m, nsp = int(n), int(m), int(nsp)
        if n < 1 or nsp < 1 or not 1 <= m <= n:
            raise ValueError(f"MOBA needs n >= 1, 1 <= m <= n and nsp >= 1 (got n={n}, m={m}, nsp={nsp})")
        if ngh is not None and ngh_rel is not None:
            raise ValueError("give either ngh (absolute) or ngh_rel (fraction of range), not both")
        if shrink is not None and not 0.0 < float(shrink) <= 1.0:
            raise ValueError(f"shrink must be in (0, 1], got {shrink}")
        if int(stlim) < 1:
            raise ValueError(f"stlim must be >= 1, got {stlim}")
        if archive_size is not None and int(archive_size) < 1:
            raise ValueError(f"archive_size must be >= 1 or None, got {archive_size}")
        if centre_rule not in _CENTRE_RULES:
            raise ValueError(f"centre_rule must be one of {_CENTRE_RULES}, got {centre_rule!r}")
        self.n, self.m, self.nsp = n, m, nsp
        self.ngh = ngh
        self.ngh_rel = ngh_rel
        self.shrink = None if shrink is None else float(shrink)
        self.abandon = bool(abandon)
        self.stlim = int(stlim)
        self.archive_size = None if archive_size is None else int(archive_size)
        self.centre_rule = centre_rule
        self.sampling = FloatRandomSampling() if sampling is None else sampling
        self.initialization = Initialization(self.sampling)

        # run state (set in _setup / during the run; everything here is picklable)
        self.pareto_archive: Population = Population.empty()
        self.least_infeasible: Population | None = None
        self.ngh0: np.ndarray | None = None
        self.xl: np.ndarray | None = None
        self.xu: np.ndarray | None = None
        self._sites: Population | None = None

    # ------------------------------------------------------------------ properties

    @property
    def n_evals_per_iteration(self) -> int:
        """Evaluations of every iteration after the first: ``m * nsp + n - m``."""
        return self.m * self.nsp + self.n - self.m

    @property
    def n_nondominated(self) -> int:
        """Number of (feasible, mutually non-dominated, distinct) archive members."""
        return len(self.pareto_archive)

    # ------------------------------------------------------------------ setup

    def setup(self, problem, **kwargs):
        """Set the problem up (see :meth:`pymoo.core.algorithm.Algorithm.setup`)."""
        if self.output is None and "output" not in kwargs:
            self.output = MultiObjectiveOutput() if problem.n_obj > 1 else SingleObjectiveOutput()
        return super().setup(problem, **kwargs)

    def _setup(self, problem, **kwargs):
        if getattr(problem, "vars", None) is not None:
            raise ValueError("MOBA supports real-valued problems only (no mixed variables)")
        if not problem.has_bounds():
            raise ValueError("MOBA needs finite box bounds xl, xu")
        xl, xu = (np.asarray(b, dtype=float) for b in problem.bounds())
        xl = np.broadcast_to(xl, (problem.n_var,)).copy()
        xu = np.broadcast_to(xu, (problem.n_var,)).copy()
        if not (np.all(np.isfinite(xl)) and np.all(np.isfinite(xu)) and np.all(xu >= xl)):
            raise ValueError("MOBA needs finite box bounds with xl <= xu")
        self.xl, self.xu = xl, xu
        if self.ngh is not None:
            ngh = self._per_var(self.ngh, problem.n_var, "ngh")
        else:
            rel = DEFAULT_NGH_REL if self.ngh_rel is None else self.ngh_rel
            ngh = self._per_var(rel, problem.n_var, "ngh_rel") * (xu - xl)
        if np.any(ngh < 0) or not np.any(ngh > 0):
            raise ValueError("neighbourhood radii must be >= 0 and not all zero")
        self.ngh0 = ngh
        self.pareto_archive = Population.empty()
        self.least_infeasible = None
        self._sites = None
        logger.debug(
            "MOBA setup: n=%d m=%d nsp=%d, %d evaluations per iteration, ngh=%s",
            self.n, self.m, self.nsp, self.n_evals_per_iteration, ngh,
        )

    @staticmethod
    def _per_var(value, n_var: int, name: str) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        if arr.ndim == 0:
            return np.full(n_var, float(arr))
        if arr.shape != (n_var,):
            raise ValueError(f"{name} must be a scalar or have length n_var={n_var}, got shape {arr.shape}")
        return arr.copy()

    def _rng(self) -> np.random.Generator:
        if self.random_state is None:  # pymoo < 0.6.2 did not create one
            self.random_state = np.random.default_rng(self.seed)
        return self.random_state

    # ------------------------------------------------------------------ helpers

    def _random_scouts(self, k: int) -> np.ndarray:
        return self.xl + (self.xu - self.xl) * self._rng().random((k, self.problem.n_var))

    def _fresh(self, pop: Population) -> None:
        """Give members their initial site state (radius, stagnation counter)."""
        for ind in pop:
            ind.set("ngh", self.ngh0.copy())
            ind.set("stag", 0)

    def _update_archive(self, pop: Population) -> None:
        CV = pop.get("CV").reshape(-1)
        feas = CV <= 0.0
        if not feas.all() and len(self.pareto_archive) == 0:
            i = int(np.argmin(CV))
            if self.least_infeasible is None or CV[i] < self.least_infeasible[0].CV[0]:
                self.least_infeasible = Population.create(pop[i])
        if not feas.any():
            return
        merged = Population.merge(self.pareto_archive, pop[feas])
        F = merged.get("F").astype(float)
        merged = merged[is_nondominated(F, keep_weakly=False)]
        if self.archive_size is not None and len(merged) > self.archive_size:
            merged = self._truncate(merged, self.archive_size)
        self.pareto_archive = merged

    def _truncate(self, pop: Population, size: int) -> Population:
        F = pop.get("F").astype(float)
        n_remove = len(pop) - size
        if size <= 2 * F.shape[1] or np.any(np.ptp(F, axis=0) == 0):
            # too few points for pruning-cd: plain crowding distance
            d = _crowding(F)
        else:
            d = get_crowding_function("pcd").do(F, n_remove=n_remove)
        d = np.nan_to_num(d, nan=0.0, posinf=np.inf)
        # no RNG here: the cap must not perturb the search (ties keep the older member)
        order = np.argsort(-d, kind="stable")
        keep = np.sort(order[:size])
        return pop[keep]

    def _select_centre(self, centre, bees: Population):
        """Return (new_centre, improved) for one neighbourhood (step 6)."""
        Fb = bees.get("F").astype(float)
        cvb = bees.get("CV").reshape(-1).astype(float)
        dom = constrained_dominates(Fb, cvb, np.asarray(centre.F, dtype=float), float(centre.CV[0]))
        if not dom.any():
            return centre, False
        F = np.vstack([np.asarray(centre.F, dtype=float)[None, :], Fb])
        CV = np.concatenate([[float(centre.CV[0])], cvb])
        nd = constrained_nondominated(F, CV)[1:]
        cand = np.flatnonzero(nd & dom)
        if cand.size == 0:  # cannot happen (transitivity); be safe anyway
            cand = np.flatnonzero(dom)
        rng = self._rng()
        if self.centre_rule == "dominating-crowding" and cand.size > 1:
            nd_idx = np.flatnonzero(nd)
            cd = dict(zip(nd_idx.tolist(), _crowding(Fb[nd_idx]).tolist()))
            c = np.array([cd.get(int(i), 0.0) for i in cand])
            best = cand[c == c.max()]
            j = int(best[rng.integers(best.size)])
        else:
            j = int(cand[rng.integers(cand.size)])
        return bees[j], True

    # ------------------------------------------------------------------ pymoo hooks

    def _initialize_infill(self):
        pop = self.initialization.do(self.problem, self.n, algorithm=self, random_state=self._rng())
        if len(pop) > self.n:
            pop = pop[: self.n]
        elif len(pop) < self.n:
            pop = Population.merge(pop, Population.new(X=self._random_scouts(self.n - len(pop))))
        X = np.clip(pop.get("X").astype(float), self.xl, self.xu)
        for ind, x in zip(pop, X):
            if not ind.evaluated:
                ind.X = x
        return pop

    def _initialize_advance(self, infills=None, **kwargs):
        self._fresh(infills)
        self.pop = infills
        self._update_archive(infills)
        logger.debug("MOBA init: %d scouts, archive %d", len(infills), len(self.pareto_archive))

    def _infill(self):
        pop = self.pop
        order, _, _ = constrained_sort(pop.get("F").astype(float), pop.get("CV").reshape(-1), self._rng())
        pop = pop[order]  # step 2
        self.pop = pop
        sites = pop[: self.m]  # step 3
        self._sites = sites
        rng = self._rng()
        Xc = sites.get("X").astype(float)
        R = np.vstack([ind.get("ngh") for ind in sites])
        U = rng.uniform(-1.0, 1.0, size=(self.m, self.nsp, self.problem.n_var))  # step 4
        Xb = np.clip(Xc[:, None, :] + U * R[:, None, :], self.xl, self.xu).reshape(-1, self.problem.n_var)
        Xs = self._random_scouts(self.n - self.m)  # step 8
        return Population.new(X=np.vstack([Xb, Xs]))

    def _advance(self, infills=None, **kwargs):
        if infills is None or self._sites is None:
            raise RuntimeError("MOBA.tell() must receive the evaluated population returned by ask()")
        n_bees = self.m * self.nsp
        if len(infills) != n_bees + self.n - self.m:
            raise ValueError(f"expected {n_bees + self.n - self.m} evaluated bees, got {len(infills)}")
        sites = self._sites
        bees, scouts = infills[:n_bees], infills[n_bees:]
        self._fresh(scouts)
        centres, n_improved = [], 0
        for j, centre in enumerate(sites):  # steps 5-6
            new, improved = self._select_centre(centre, bees[j * self.nsp:(j + 1) * self.nsp])
            r = np.asarray(centre.get("ngh"), dtype=float)
            if improved:
                n_improved += 1
                new.set("ngh", r.copy())
                new.set("stag", 0)
            else:
                new.set("ngh", r * self.shrink if self.shrink is not None else r.copy())
                new.set("stag", int(centre.get("stag")) + 1)
            centres.append(new)
        centres = Population.create(*centres)
        self._update_archive(infills)  # step 7

        n_abandoned = 0
        if self.abandon:
            stag = np.array([int(ind.get("stag")) for ind in centres])
            cand = np.flatnonzero(stag >= self.stlim)
            n_abandoned = min(cand.size, self.n - self.m)
            if n_abandoned:
                cand = cand[np.argsort(-stag[cand], kind="stable")][:n_abandoned]
                keep = np.setdiff1d(np.arange(len(centres)), cand)
                centres = centres[keep]
        self.pop = Population.merge(centres, scouts)
        self._sites = None
        logger.debug(
            "MOBA iter %s: n_eval=%d, %d/%d sites improved, %d abandoned, archive %d",
            self.n_iter, self.evaluator.n_eval, n_improved, self.m, n_abandoned, len(self.pareto_archive),
        )

    def _set_optimum(self):
        if len(self.pareto_archive) > 0:
            self.opt = self.pareto_archive
        else:
            self.opt = self.least_infeasible


# ---------------------------------------------------------------------------------------
# Termination
# ---------------------------------------------------------------------------------------


def _count_nondominated(algorithm) -> int:
    arch = getattr(algorithm, "pareto_archive", None)
    if arch is not None:
        return len(arch)
    opt = getattr(algorithm, "opt", None)
    if opt is None or len(opt) == 0:
        return 0
    feas = opt[opt.get("feas")]
    if len(feas) == 0:
        return 0
    return int(np.count_nonzero(is_nondominated(feas.get("F").astype(float), keep_weakly=False)))


class NonDominatedTermination(Termination):
    """Stop once the Pareto archive holds at least ``n_nondominated`` solutions.

    The paper's stopping rule ("until the Pareto set holds 120 non-dominated
    solutions").  For :class:`MOBA` it counts :attr:`MOBA.pareto_archive` (feasible,
    mutually non-dominated, distinct objective vectors); for other pymoo algorithms it
    counts the distinct feasible non-dominated members of ``algorithm.opt``.  Combine
    it with an evaluation cap through :func:`moba_termination` (or pymoo's
    :class:`~pymoo.core.termination.TerminateIfAny`).

    Parameters
    ----------
    n_nondominated : int, default 120
    """

    def __init__(self, n_nondominated: int = 120) -> None:
        super().__init__()
        if int(n_nondominated) < 1:
            raise ValueError("n_nondominated must be >= 1")
        self.n_nondominated = int(n_nondominated)

    def _update(self, algorithm) -> float:
        cap = getattr(algorithm, "archive_size", None)
        if cap is not None and cap < self.n_nondominated:
            raise ValueError(
                f"archive_size={cap} < n_nondominated={self.n_nondominated}: the termination can never trigger"
            )
        return _count_nondominated(algorithm) / self.n_nondominated


def moba_termination(
    n_nondominated: int | None = None,
    n_max_evals: int | None = None,
    n_max_gen: int | None = None,
    max_time: float | str | None = None,
) -> Termination:
    """Stop as soon as any of the given criteria is met.

    Parameters
    ----------
    n_nondominated : int, optional
        Archive size to reach (:class:`NonDominatedTermination`; the paper uses 120).
    n_max_evals : int, optional
        Evaluation cap (checked after each iteration; see :class:`MOBA`).
    n_max_gen : int, optional
        Iteration cap (the initial scouting is iteration 1).
    max_time : float or str, optional
        Wall-time cap in seconds or pymoo's ``"hh:mm:ss"``.

    Returns
    -------
    pymoo.core.termination.TerminateIfAny
    """
    crit: list[Termination] = []
    if n_nondominated is not None:
        crit.append(NonDominatedTermination(n_nondominated))
    if n_max_evals is not None:
        crit.append(MaximumFunctionCallTermination(n_max_evals))
    if n_max_gen is not None:
        crit.append(MaximumGenerationTermination(n_max_gen))
    if max_time is not None:
        crit.append(TimeBasedTermination(max_time))
    if not crit:
        raise ValueError("give at least one stopping criterion")
    return TerminateIfAny(*crit)

