"""Public entry points: local and global dexterity indices (SPEC §§6–7)."""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .design import Design, design_params_array
from .errors import InvalidDesignError
from .evaluator import Backend, get_evaluator
from .options import ModelOptions, as_options, check_n_threads
from .poses import as_poses
from .workspace import Grid, make_grid


class _Mapping:
    """Dataclass results that also behave as read-only mappings (``res["eta_J"]``)."""

    def __getitem__(self, key):
        if key not in self.keys():
            raise KeyError(key)
        return getattr(self, key)

    def keys(self):
        return [f.name for f in fields(self)]

    def items(self):
        return [(k, getattr(self, k)) for k in self.keys()]

    def __contains__(self, key):
        return key in self.keys()

    def to_dict(self):
        return dict(self.items())


@dataclass(frozen=True)
class LocalIndices(_Mapping):
    """Local results at N poses of one design. Unreachable or singular poses are NaN with reachable False.

    Attributes
    ----------
    theta : (N, 6) joint angles [rad]
    J, J_d, M : (N, 6, 6) Jacobian (θ̇ = J Ẋ), homogenised Jacobian, joint-space mass matrix [kg m²]
    inv_kJ, inv_kM : (N,) 1/cond₂(J_d), 1/cond₂(M J)
    reachable : (N,) bool
    J_X, MJ : (N, 6, 6);  J_q : (N, 6) diagonal of J_q
    alpha1_deg, alpha2_deg : (N, 6) spherical- and universal-joint angles [deg]
    """

    theta: np.ndarray
    J: np.ndarray
    J_d: np.ndarray
    M: np.ndarray
    inv_kJ: np.ndarray
    inv_kM: np.ndarray
    reachable: np.ndarray
    J_X: np.ndarray
    J_q: np.ndarray
    MJ: np.ndarray
    alpha1_deg: np.ndarray
    alpha2_deg: np.ndarray


@dataclass(frozen=True)
class GlobalIndices(_Mapping):
    """Global results for n designs over a grid (all arrays (n,)).

    ``eta_J``, ``eta_M``, ``min_inv_kJ`` and ``min_inv_kM`` are NaN unless the design reaches every grid
    pose; the constraint quantities (α limits, rod distances) are taken over the poses it reaches.
    """

    eta_J: np.ndarray
    eta_M: np.ndarray
    min_inv_kJ: np.ndarray
    min_inv_kM: np.ndarray
    frac_reachable: np.ndarray
    reach_min: np.ndarray
    alpha1_max_deg: np.ndarray
    alpha2_min_deg: np.ndarray
    dist_paper_min: np.ndarray
    dist_all_min: np.ndarray
    valid: np.ndarray
    grid: str


def _as_design(design) -> Design:
    if isinstance(design, Design):
        return design
    if isinstance(design, str):
        return Design.parse(design)
    if isinstance(design, dict):
        return Design.from_mapping(design)
    try:
        return Design.from_array(np.asarray(design, float).ravel())
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InvalidDesignError):
            raise
        raise InvalidDesignError(f"cannot read a design from {design!r}") from None


def local_indices(design, poses, *, options: ModelOptions | dict | None = None,
                  backend: Backend = "compiled", **option_kwargs) -> LocalIndices:
    """Joint angles, Jacobians, mass matrix and local indices of one design at N poses.

    Parameters
    ----------
    design : Design, or [r_B, r_P, theta_P_deg, l1, l2], or ``"r_B=..,r_P=..,..."``
    poses : array_like (N, 6) or (6,)
        x, y, z [m], rx, ry, rz [rad] with R = Rz(rz) Ry(ry) Rx(rx).
    options, **option_kwargs
        :class:`~hexa_sym.options.ModelOptions` (branch, arm_planes, inertia_frame).
    backend : {"compiled", "casadi"}

    Raises
    ------
    InvalidDesignError, InvalidPoseError
    """
    d = _as_design(design)
    q = as_poses(poses)
    ev = get_evaluator(as_options(options, **option_kwargs), backend)
    p = d.params()
    full = ev.full(p, q)
    pq = ev.local_index_values(p[None, :], q)
    ok = np.isfinite(pq["inv_kJ"][0]) & np.isfinite(pq["inv_kM"][0])
    nan_rows = ~ok

    def mask(a):
        a = np.array(a, dtype=float, copy=True)
        a[nan_rows] = np.nan
        return a

    return LocalIndices(
        theta=mask(full["theta"]), J=mask(full["J"]), J_d=mask(full["J_d"]), M=mask(full["M"]),
        inv_kJ=pq["inv_kJ"][0], inv_kM=pq["inv_kM"][0], reachable=ok, J_X=mask(full["J_X"]),
        J_q=mask(full["J_q"]), MJ=mask(full["MJ"]),
        alpha1_deg=mask(np.degrees(np.arccos(np.clip(full["cos_alpha1"], -1, 1)))),
        alpha2_deg=mask(np.degrees(np.arccos(np.clip(full["cos_alpha2"], -1, 1)))),
    )


def global_indices(designs, grid="paper", *, options: ModelOptions | dict | None = None,
                   backend: Backend = "compiled", n_threads: int = 1, **option_kwargs) -> GlobalIndices:
    """Global indices η_J, η_M (weighted means over a workspace grid) of n designs in one call.

    Parameters
    ----------
    designs : Design, list of Design, or array_like (n, 5) [r_B, r_P, theta_P_deg, l1, l2]
        An invalid array row gives NaN for that row (``valid`` False), not an exception.
    grid : "paper" (3×3×3 nodes, default), int n (n³ nodes), "cells:n", "gauss:n", or a Grid
    n_threads : int
        Threads for the compiled backend (designs are split between them).
    """
    n_threads = check_n_threads(n_threads)
    P, valid = design_params_array(designs)
    g: Grid = make_grid(grid)
    ev = get_evaluator(as_options(options, **option_kwargs), backend)
    res = ev.global_quantities(P, g.poses, g.weights, n_threads=n_threads)
    return GlobalIndices(**res, valid=valid, grid=g.name)
