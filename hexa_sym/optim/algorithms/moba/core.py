"""The multi-objective Bees Algorithm as the paper describes it (Pham & Ghanbarzadeh 2007), for pymoo.

The algorithm follows the steps printed by Mirshekari et al. (2016) for the Hexa robot:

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
   archive holds 120 non-dominated solutions, see
   :class:`~hexa_sym.optim.algorithms.moba.termination.NonDominatedTermination`).

Nothing in this module knows about the Hexa robot: :class:`MOBA` works on any pymoo
:class:`~pymoo.core.problem.Problem` with real variables and finite box bounds.  For the
Hexa problem the paper's Table 1 radii (0.02 m for the lengths, 2 degrees for
``theta_P``) are passed as an absolute per-variable ``ngh`` array by the caller, e.g.
``MOBA(ngh=[0.02, 0.02, 2.0, 0.02, 0.02])`` when ``theta_P`` is expressed in degrees.

Example
-------
>>> from pymoo.optimize import minimize
>>> from pymoo.problems import get_problem
>>> from hexa_sym.optim.algorithms.moba import MOBA, moba_termination
>>> res = minimize(get_problem("zdt1", n_var=5), MOBA(n=50, m=20, nsp=10),
...                moba_termination(n_max_evals=2000), seed=1)  # doctest: +SKIP
"""
from __future__ import annotations

import logging

import numpy as np
from moocore import is_nondominated
from pymoo.core.algorithm import Algorithm
from pymoo.core.initialization import Initialization
from pymoo.core.population import Population
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.util.display.multi import MultiObjectiveOutput
from pymoo.util.display.single import SingleObjectiveOutput

from hexa_sym.errors import InvalidOptionError
from hexa_sym.optim.algorithms.moba.sorting import (
    constrained_dominates,
    constrained_nondominated,
    constrained_sort,
    crowding_distance,
    prune_crowding,
)

__all__ = ["MOBA", "DEFAULT_NGH_REL", "CENTRE_RULES"]

logger = logging.getLogger(__name__)

#: Generic default neighbourhood radius, as a fraction of each variable's range, used
#: when neither ``ngh`` nor ``ngh_rel`` is given.  (Table 1 of the Hexa paper
#: corresponds to 2 %-40 % of the ranges, 14 % on average.)
DEFAULT_NGH_REL = 0.1

CENTRE_RULES = ("dominating-random", "dominating-crowding")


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
    initial ``n`` scouts are always evaluated).  An exact budget is kept by evaluating only a
    prefix of the last :meth:`ask` population and telling that: the sites whose bees were
    cut off are carried over unsearched, the archive takes every evaluated bee.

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
            raise InvalidOptionError(f"MOBA needs n >= 1, 1 <= m <= n and nsp >= 1 (got n={n}, m={m}, nsp={nsp})")
        if ngh is not None and ngh_rel is not None:
            raise InvalidOptionError("give either ngh (absolute) or ngh_rel (fraction of range), not both")
        if shrink is not None and not 0.0 < float(shrink) <= 1.0:
            raise InvalidOptionError(f"shrink must be in (0, 1], got {shrink}")
        if int(stlim) < 1:
            raise InvalidOptionError(f"stlim must be >= 1, got {stlim}")
        if archive_size is not None and int(archive_size) < 1:
            raise InvalidOptionError(f"archive_size must be >= 1 or None, got {archive_size}")
        if centre_rule not in CENTRE_RULES:
            raise InvalidOptionError(f"centre_rule must be one of {CENTRE_RULES}, got {centre_rule!r}")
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
        self._archive_arrays: tuple | None = None   # (X, F, G) of pareto_archive, kept in step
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
            raise InvalidOptionError("MOBA supports real-valued problems only (no mixed variables)")
        if not problem.has_bounds():
            raise InvalidOptionError("MOBA needs finite box bounds xl, xu")
        xl, xu = (np.asarray(b, dtype=float) for b in problem.bounds())
        xl = np.broadcast_to(xl, (problem.n_var,)).copy()
        xu = np.broadcast_to(xu, (problem.n_var,)).copy()
        if not (np.all(np.isfinite(xl)) and np.all(np.isfinite(xu)) and np.all(xu >= xl)):
            raise InvalidOptionError("MOBA needs finite box bounds with xl <= xu")
        self.xl, self.xu = xl, xu
        if self.ngh is not None:
            ngh = self._per_var(self.ngh, problem.n_var, "ngh")
        else:
            rel = DEFAULT_NGH_REL if self.ngh_rel is None else self.ngh_rel
            ngh = self._per_var(rel, problem.n_var, "ngh_rel") * (xu - xl)
        if np.any(ngh < 0) or not np.any(ngh > 0):
            raise InvalidOptionError("neighbourhood radii must be >= 0 and not all zero")
        self.ngh0 = ngh
        self.pareto_archive = Population.empty()
        self._archive_arrays = None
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
            raise InvalidOptionError(f"{name} must be a scalar or have length n_var={n_var}, got shape {arr.shape}")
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

    def _update_archive(self, pop: Population, CV: np.ndarray | None = None) -> np.ndarray:
        """Merge the evaluated ``pop`` into the archive; return which members of ``pop`` entered it.

        ``CV`` (k,) may be passed when the caller has it already.  Returns a bool array of shape (k,).
        """
        CV = pop.get("CV").reshape(-1) if CV is None else CV
        feas = CV <= 0.0
        entered = np.zeros(len(pop), dtype=bool)
        if not feas.all() and len(self.pareto_archive) == 0:
            i = int(np.argmin(CV))
            if self.least_infeasible is None or CV[i] < self.least_infeasible[0].CV[0]:
                self.least_infeasible = Population.create(pop[i])
        n_old = len(self.pareto_archive)
        if not feas.any():
            self._archive_src = np.arange(n_old)
            return entered
        fi = np.flatnonzero(feas)
        new = pop[fi]
        X, F, G = (np.asarray(a, dtype=float).reshape(len(new), -1) for a in new.get("X", "F", "G"))
        if n_old:
            X, F, G = (np.vstack([a, b]) for a, b in zip(self._archive_arrays, (X, F, G)))
        src = np.flatnonzero(is_nondominated(F, keep_weakly=False))
        if self.archive_size is not None and len(src) > self.archive_size:
            src = src[prune_crowding(F[src], self.archive_size)]
        self.pareto_archive = Population.merge(self.pareto_archive, new)[src]
        self._archive_arrays = (X[src], F[src], G[src])
        self._archive_src = src          # positions in (old archive, new feasible members) of the new archive
        entered[fi[src[src >= n_old] - n_old]] = True
        return entered

    def archive_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The Pareto archive as arrays, without a pass over its members.

        Returns
        -------
        X : ndarray, shape (k, n_var)
        F : ndarray, shape (k, n_obj)
            Minimised objectives.
        G : ndarray, shape (k, n_ieq_constr)
        """
        if len(self.pareto_archive) == 0:
            nv, no = (0, 0) if self.problem is None else (self.problem.n_var, self.problem.n_obj)
            ng = 0 if self.problem is None else self.problem.n_ieq_constr
            return np.zeros((0, nv)), np.zeros((0, no)), np.zeros((0, ng))
        return tuple(a.copy() for a in self._archive_arrays)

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
            cd = dict(zip(nd_idx.tolist(), crowding_distance(Fb[nd_idx]).tolist()))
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
        if len(infills) > n_bees + self.n - self.m:
            raise ValueError(f"expected at most {n_bees + self.n - self.m} evaluated bees, got {len(infills)}")
        sites = self._sites
        bees, scouts = infills[:n_bees], infills[n_bees:]
        self._fresh(scouts)
        centres, n_improved = [], 0
        for j, centre in enumerate(sites):  # steps 5-6
            site_bees = bees[j * self.nsp:(j + 1) * self.nsp]
            if len(site_bees) == 0:   # truncated last infill: this site was not searched
                centres.append(centre)
                continue
            new, improved = self._select_centre(centre, site_bees)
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

