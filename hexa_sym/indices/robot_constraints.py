"""Constraint values of any contract robot (g <= 0 feasible), the generic twin of :mod:`hexa_sym.indices.constraints`.

Every column is normalised as the Hexa's are (0.1 means "10 % past the limit"), and a quantity that does
not exist for a design (it does not exist, or it misses part of the workspace) gets
:data:`hexa_sym.indices.constraints.MISSING_PENALTY`, so an optimiser always receives finite numbers.

Columns (:func:`robot_constraint_names`): ``exists`` (max of the existence rule g(p), its strict rules
closed as IPOPT sees them), ``bounds`` (the largest excursion from the optimisation box, relative to its
span), ``reach`` (max(−reach_min, 1 − frac_reachable)), one column per per-pose quantity
(``(floor − q) / |floor|`` (absolute for a zero floor), the floors of ``model.quantity_floors``), then
``inv_kJ`` and ``inv_kM`` against ``model.index_floors``.
"""
from __future__ import annotations

import numpy as np

from hexa_sym.indices.constraints import MISSING_PENALTY
from hexa_sym.robots.base import STRICT_MARGIN, RobotModel


def robot_constraint_names(model: RobotModel) -> tuple[str, ...]:
    """Names of the constraint columns of ``model`` (see the module docstring)."""
    return ("exists", "bounds", "reach") + tuple(q.name for q in model.quantities) + ("inv_kJ", "inv_kM")


def robot_constraint_matrix(model: RobotModel, ix, X: np.ndarray, P: np.ndarray,
                            index_floors: tuple[float, float] | None = None) -> np.ndarray:
    """Normalised constraint matrix (n, k) from computed global indices.

    Parameters
    ----------
    model : RobotModel
    ix : RobotGlobalIndices of the designs (:func:`hexa_sym.indices.robot_indices.robot_global_indices`)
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


def robot_constraint_values(designs, grid, robot: str, *, backend: str = "compiled",
                            index_floors: tuple[float, float] | None = None):
    """(G (n, k), names, RobotGlobalIndices) of designs of a contract robot over a grid."""
    from hexa_sym.robots import get_robot
    from hexa_sym.indices.robot_indices import design_rows, robot_global_indices
    model = get_robot(robot).model()
    P, _ = design_rows(designs, model)
    X = P[:, :len(model.variables)] / np.array([v.to_model for v in model.variables])
    ix = robot_global_indices(designs, grid, robot, backend=backend)
    return robot_constraint_matrix(model, ix, X, P, index_floors), robot_constraint_names(model), ix
