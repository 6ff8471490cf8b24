"""Constraint values of any robot, as numbers an optimiser can use (g ≤ 0 is feasible).

Every column is normalised by its limit so that the values are comparable (0.1 means "10 % past the
limit"). A quantity that does not exist for a design (a design that does not exist, a workspace it does
not reach) gets the fixed violation :data:`MISSING_PENALTY` instead of NaN, so an optimiser always
receives finite numbers.

A robot's constraints are a *constraint set*: the contract's one set (:class:`ContractConstraints`), or the
robot's own modes when its registry entry offers them (``RobotEntry.constraints``; the Hexa's modes
``"paper"`` and ``"realistic"``, :mod:`hexa_sym.robots.hexa.constraints`).

The contract's columns (:func:`robot_constraint_names`): ``exists`` (max of the existence rule g(p), its
strict rules closed as IPOPT sees them), ``bounds`` (the largest excursion from the optimisation box,
relative to its span), ``reach`` (max(−reach_min, 1 − frac_reachable)), one column per per-pose quantity
(``(floor − q) / |floor|`` (absolute for a zero floor), the floors of ``model.quantity_floors``), then
``inv_kJ`` and ``inv_kM`` against ``model.index_floors``.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from hexa_sym.errors import InvalidOptionError
from hexa_sym.robots.base import MISSING_PENALTY, STRICT_MARGIN, RobotModel

__all__ = ["MISSING_PENALTY", "ConstraintValues", "ContractConstraints", "constraint_set", "constraint_values",
           "robot_constraint_names", "robot_constraint_matrix", "robot_constraint_values", "quantity_floor_rows",
           "robot_assembly_constants"]


@dataclass(frozen=True)
class ConstraintValues:
    """G (n, k) normalised constraint values (≤ 0 feasible), their names, and the global indices."""

    G: np.ndarray
    names: tuple[str, ...]
    indices: Any
    mode: str
    limits: Any = None

    @property
    def feasible(self) -> np.ndarray:
        return np.all(self.G <= 0, axis=1)

    @property
    def CV(self) -> np.ndarray:
        """Total violation Σ max(g, 0) per design (pymoo's convention)."""
        return np.maximum(self.G, 0).sum(axis=1)

    def as_dict(self) -> dict[str, np.ndarray]:
        return {n: self.G[:, i] for i, n in enumerate(self.names)}


def robot_constraint_names(model: RobotModel) -> tuple[str, ...]:
    """Names of the contract's constraint columns of ``model`` (see the module docstring)."""
    return ("exists", "bounds", "reach") + tuple(q.name for q in model.quantities) + ("inv_kJ", "inv_kM")


def robot_constraint_matrix(model: RobotModel, ix, X: np.ndarray, P: np.ndarray,
                            index_floors: tuple[float, float] | None = None) -> np.ndarray:
    """The contract's normalised constraint matrix (n, k) from computed global indices.

    Parameters
    ----------
    model : RobotModel
    ix : GlobalIndices of the designs (:func:`hexa_sym.global_indices`)
    X : (n, n_vars) design rows in user units (for the bounds column)
    P : (n, n_params) model parameter rows
    index_floors : (1/k_J floor, 1/k_M floor), default ``model.index_floors``
    """
    X = np.atleast_2d(np.asarray(X, float))
    P = np.atleast_2d(np.asarray(P, float))
    kJ, kM = model.index_floors if index_floors is None else index_floors
    lo, hi = model.bounds
    fin = np.isfinite(P).all(axis=1)
    g_exist = np.where(fin, model.existence_values(P, closed=True).max(axis=1), MISSING_PENALTY)
    floors = quantity_floor_rows(model, P)
    with np.errstate(invalid="ignore", divide="ignore"):
        cols = [g_exist, np.max(np.maximum(lo - X, X - hi) / (hi - lo), axis=1),
                np.maximum(-ix.reach_min, 1.0 - ix.frac_reachable)]
        for k, q in enumerate(model.quantities):
            scale = np.where(floors[:, k] != 0, np.abs(floors[:, k]), 1.0)    # a zero floor: absolute
            cols.append((floors[:, k] - ix.quantities[q.name]) / scale)
        cols += [(kJ - ix.min_inv_kJ) / kJ, (kM - ix.min_inv_kM) / kM]
    G = np.column_stack(cols)
    G[~np.isfinite(G)] = MISSING_PENALTY
    return G


def quantity_floor_rows(model: RobotModel, P: np.ndarray) -> np.ndarray:
    """Floors (n, k) of the per-pose quantities for parameter rows P (n, n_params), rows with a non-finite
    entry taken at zeros (their columns get the penalty anyway)."""
    P = np.atleast_2d(np.asarray(P, float))
    fin = np.isfinite(P)
    if not fin.all():               # (a check of the whole array first: the common case costs one pass)
        P = np.where(fin.all(axis=1)[:, None], P, 0.0)
    return np.asarray(model.quantity_floors(P), float)


def robot_assembly_constants(model: RobotModel, index_floors: tuple[float, float] | None = None) -> np.ndarray:
    """The constants of the compiled assembly (``robot_eval_problem`` in ``codegen/robot_batch.h``): the
    penalty, the index floors, the box (lower, upper, span) and the margins closing the strict existence
    rules, the values :func:`robot_constraint_matrix` uses."""
    kJ, kM = model.index_floors if index_floors is None else index_floors
    lo, hi = model.bounds
    return np.concatenate([[MISSING_PENALTY, kJ, kM], lo, hi, hi - lo,
                           STRICT_MARGIN * np.array(model.existence_strict)]).astype(float)


class ContractConstraints:
    """The contract's one set of constraints (one mode, ``"paper"``; limits: the 1/k floors ``index_floors``)."""

    modes = ("paper",)

    def __init__(self):
        self._calls = {}                    # the prepared compiled calls (see assembled)

    def check(self, mode, limits, robot: str) -> None:
        if mode not in (None, "paper") or limits is not None:
            raise InvalidOptionError(f"robot {robot!r} has one set of constraints (no constraint modes or "
                                     f"limits); leave mode and limits unset")

    def limits(self, model, limits):
        return getattr(model, "limits", None) if limits is None else limits

    def names(self, model, mode="paper") -> tuple[str, ...]:
        return robot_constraint_names(model)

    def matrix(self, model, ix, X, P, mode="paper", limits=None) -> np.ndarray:
        return robot_constraint_matrix(model, ix, X, P, limits)

    def assembly(self, model, mode="paper", limits=None) -> np.ndarray:
        """The constants of the compiled assembly (:func:`robot_assembly_constants`), made once per problem."""
        return robot_assembly_constants(model, limits)

    def assembled(self, evaluator, model, X, poses, weights, consts, mode, limits, n_constr: int, n_threads: int = 1):
        """(P, valid, global outputs, F, G) of design rows X in one compiled call (``robot_eval_problem``),
        or None when the evaluator has no compiled library; bitwise :func:`robot_constraint_matrix`. The
        prepared call is kept per (evaluator, grid, constants): an optimiser passes the same every call."""
        key = (id(evaluator), id(model), id(poses), id(weights), id(consts))
        kept = self._calls.get(key)
        if kept is None:
            if not hasattr(evaluator, "problem_call"):
                return None
            from hexa_sym.compiled.generic import global_fields
            call = evaluator.problem_call(poses, weights, consts)
            kept = self._calls[key] = (call, global_fields(model), (evaluator, model, poses, weights, consts))
        call, names, _ = kept           # (the objects of the key are kept alive with it)
        if call is None:
            return None
        P = model.params(X)
        glob, ok, F, G = call(X, P, quantity_floor_rows(model, P))
        return P, ok[:, 0] == 1.0, dict(zip(names, glob.T)), F, G


def constraint_set(entry):
    """The constraint set of a registry entry: its own (``entry.constraints()``) or the contract's."""
    return entry.constraints() if entry.constraints is not None else ContractConstraints()


def constraint_values(designs, grid=None, *, mode="paper", limits=None, options=None,
                      backend: str = "compiled", n_threads: int = 1, robot: str | None = None) -> ConstraintValues:
    """Constraint values of n designs of a robot over a grid (see the module docstring).

    Parameters
    ----------
    designs : a design object, a list of them, or array_like (n, k) of ``robot``'s variables
        (the Hexa: (n, 5) [r_B, r_P, theta_P_deg, l1, l2])
    grid : workspace grid specification (see :func:`hexa_sym.make_grid`); default the robot's task grid
        (``model.task_grid``, "paper" but for a robot whose task lies elsewhere, such as the Delta)
    mode : str
        A constraint mode of the robot's constraint set (the Hexa: "paper" or "realistic"); a robot with
        the contract's one set takes only "paper".
    limits : the constraint set's limits, optional (the Hexa: :class:`~hexa_sym.robots.hexa.constraints.ConstraintLimits`)
    options : the robot's model options, if it has any
    robot : str, optional
        Registry name; design objects name their own robot, arrays default to "hexa".

    Returns
    -------
    ConstraintValues
        ``G`` (n, k) with the constraint set's names for ``mode``, ≤ 0 where satisfied.
    """
    from hexa_sym.indices import evaluate_global, resolve_robot
    from hexa_sym.robots import get_robot
    name = resolve_robot(designs, robot)
    entry = get_robot(name)
    cs = constraint_set(entry)
    cs.check(mode, limits, name)
    if entry.options is None and options is not None:
        raise InvalidOptionError(f"robot {name!r} has no model options; leave options unset")
    model, X, P, ix = evaluate_global(entry, designs, grid, options=options, backend=backend, n_threads=n_threads)
    G = cs.matrix(model, ix, X, P, mode, limits)
    shown = mode if entry.constraints is not None else name
    return ConstraintValues(G, cs.names(model, mode), ix, shown, cs.limits(model, limits))


def robot_constraint_values(designs, grid, robot: str, *, backend: str = "compiled",
                            index_floors: tuple[float, float] | None = None):
    """(G (n, k), names, GlobalIndices) of designs of a robot over a grid, with the contract's constraints."""
    from hexa_sym.indices import evaluate_global
    from hexa_sym.robots import get_robot
    model, X, P, ix = evaluate_global(get_robot(robot), designs, grid, backend=backend)
    return robot_constraint_matrix(model, ix, X, P, index_floors), robot_constraint_names(model), ix


#: Names that lived here before the Hexa's constraint modes moved to their robot (still importable here).
_MOVED = {"ConstraintLimits", "Mode", "constraint_names", "joint_spacing", "existence_margin", "reach_margin",
          "evaluate_constraints", "joint_spacing_column", "assembly_constants", "HexaConstraints", "MODES"}


def __getattr__(name):
    if name in _MOVED:
        return getattr(importlib.import_module("hexa_sym.robots.hexa.constraints"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
