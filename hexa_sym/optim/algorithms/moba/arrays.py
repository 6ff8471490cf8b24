"""pymoo's population bookkeeping on arrays, for the loop of :class:`~hexa_sym.optim.algorithms.moba.adaptive.AdaptiveMOBA`.

pymoo keeps every value on an :class:`~pymoo.core.individual.Individual` and reads it back through
``Population.get`` / ``Individual.get`` (an attribute lookup, a ``hasattr`` and a list per member and key).
For populations of a few dozen members that costs as much as evaluating them. The helpers here do the same
work with one pass over the members and numpy arrays, giving the same values:

- :class:`ArrayEvaluator`: pymoo's :class:`~pymoo.core.evaluator.Evaluator`, the same semantics (skip the
  evaluated members, count, set every returned value on each member as a copy, mark it evaluated);
- :func:`new_population`: ``Population.new(X=X)``;
- :func:`member_arrays`: ``pop.get("X")``, ``pop.get("F")``, ``pop.get("G")`` as float arrays;
- :func:`constraint_violation`: pymoo's ``CV`` of every row of ``G`` (its default configuration: the sum of
  the positive parts), as pymoo's ``calc_cv`` computes it member by member.
"""
from __future__ import annotations

import numpy as np
from pymoo.core.evaluator import Evaluator
from pymoo.core.individual import Individual
from pymoo.core.population import Population

__all__ = ["ArrayEvaluator", "new_population", "member_arrays", "constraint_violation", "lexsort_head"]

#: The values pymoo keeps as attributes ``_X``, ``_F``, ... of an Individual (properties without side effects).
_SLOTS = {"X": "_X", "F": "_F", "G": "_G", "H": "_H"}


#: Attribute names of a fresh Individual (``Individual.__init__`` then ``reset``), in their order.
_FRESH = tuple(Individual().__dict__)


def new_population(X: np.ndarray) -> Population:
    """``Population.new(X=X)``: one fresh Individual per row, each holding its own copy of the row.

    The members are what ``Individual()`` makes (empty values, no violation, its own ``data`` and
    ``evaluated``), built without running its constructor member by member; they share one default
    ``config`` and one empty array for the values not set yet (pymoo only reads both, and replaces values).
    """
    empty = np.array([])
    template = dict.fromkeys(_FRESH, empty)
    template.update(_CV=None, config=Individual.default_config())
    members = []
    for x in X:
        ind = Individual.__new__(Individual)
        d = template.copy()
        d["_X"], d["evaluated"], d["data"] = x.copy(), set(), {}
        ind.__dict__.update(d)
        members.append(ind)
    return Population.create(*members)


def member_arrays(pop: Population) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(X, F, G) of the members of ``pop`` as float arrays of shapes (k, n_var), (k, n_obj), (k, n_g)."""
    k = len(pop)
    if k == 0:
        return np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0))
    X = np.array([ind._X for ind in pop], dtype=float).reshape(k, -1)
    F = np.array([ind._F for ind in pop], dtype=float).reshape(k, -1)
    G = np.array([ind._G for ind in pop], dtype=float).reshape(k, -1)
    return X, F, G


def constraint_violation(G: np.ndarray) -> np.ndarray:
    """pymoo's total constraint violation of each row of ``G`` (k, n_g), shape (k,): the default
    configuration of ``pymoo.core.individual.calc_cv``, ``sum(max(0, g - 0))`` plus the equality part
    (0 without equality constraints)."""
    G = np.asarray(G, dtype=float)
    if G.shape[1] == 0:
        return np.zeros(len(G))
    return np.maximum(0.0, G - 0.0).sum(axis=1) + 0.0


def lexsort_head(tie: np.ndarray, key: np.ndarray, m: int) -> np.ndarray:
    """``np.lexsort((tie, key))[:m]`` (sort by ``key``, then ``tie``) without sorting all of ``key``.

    Every member of the first ``m`` has a key at most the ``m``-th smallest one; sorting those alone, in their
    original order (lexsort is stable), gives the same first ``m``.
    """
    n = len(key)
    if m >= n:
        return np.lexsort((tie, key))[:m]
    thr = np.partition(key, m - 1)[m - 1]
    if np.isnan(thr):
        return np.lexsort((tie, key))[:m]
    sub = np.flatnonzero(key <= thr)
    return sub[np.lexsort((tie[sub], key[sub]))][:m]


class ArrayEvaluator(Evaluator):
    """pymoo's :class:`~pymoo.core.evaluator.Evaluator` with one pass over the members per value.

    The same behaviour: members already evaluated are skipped (by default), ``n_eval`` counts the others,
    every value the problem returns is set on each member as its own copy, the member is marked evaluated,
    the callback is called with the population.
    """

    def eval(self, problem, pop, skip_already_evaluated=None, evaluate_values_of=None, count_evals=True,
             **kwargs):
        if isinstance(pop, Individual):
            return super().eval(problem, pop, skip_already_evaluated, evaluate_values_of, count_evals, **kwargs)
        values = self.evaluate_values_of if evaluate_values_of is None else evaluate_values_of
        skip = self.skip_already_evaluated if skip_already_evaluated is None else skip_already_evaluated
        if skip:
            want = set(values)
            todo = [i for i, ind in enumerate(pop) if not want <= ind.evaluated]
            sub = pop if len(todo) == len(pop) else pop[np.array(todo, dtype=int)]
        else:
            sub = pop
        if len(sub) > 0:
            self._eval(problem, sub, values, **kwargs)
        if count_evals:
            self.n_eval += len(sub)
        if self.callback:
            self.callback(pop)
        return pop

    def _eval(self, problem, pop, evaluate_values_of, **kwargs):
        X = np.array([ind._X for ind in pop])
        out = problem.evaluate(X, return_values_of=evaluate_values_of, return_as_dictionary=True, **kwargs)
        for key, val in out.items():
            if val is None:
                continue
            slot = _SLOTS.get(key)
            if slot is not None and isinstance(val, np.ndarray) and val.ndim == 2:    # rows: views, copied
                if val.shape[1] == 0 and all(ind.__dict__[slot].shape == (0,) for ind in pop):
                    continue             # no values (e.g. H without equality constraints): already empty
                for ind, v in zip(pop, val):
                    ind.__dict__[slot] = v.copy()
                continue
            for ind, v in zip(pop, val):
                if isinstance(v, np.ndarray) and not v.flags["OWNDATA"]:
                    v = v.copy()
                if slot is not None:
                    setattr(ind, slot, v)
                else:
                    ind.set(key, v)
        keys = out.keys()
        for ind in pop:
            ind.evaluated.update(keys)
