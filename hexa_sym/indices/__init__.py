"""Public entry points: local and global dexterity indices (docs/robots/hexa.md#local-indices)."""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from hexa_sym.robots.hexa.design import Design, design_params_array
from hexa_sym.errors import InvalidDesignError
from hexa_sym.compiled.evaluator import Backend, get_evaluator
from hexa_sym.robots.hexa.options import ModelOptions, as_options, check_n_threads
from hexa_sym.robots import get_robot
from hexa_sym.robots.poses import as_poses, check_pose_domain
from hexa_sym.workspace import Grid, make_grid


class ResultMapping:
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
class LocalIndices(ResultMapping):
    """Local results at N poses of one design.

    A pose is ``reachable`` when every leg reaches it (the inverse kinematics has a solution) and it is
    not singular. It is ``singular`` when every leg reaches it but 1/k_J or 1/k_M is below
    :data:`hexa_sym.robots.poses.SINGULAR_INV_K` (1e-6) or not finite. Where ``reachable`` is False (either
    reason) every other array is NaN for that pose.

    Attributes
    ----------
    theta : (N, 6) joint angles [rad]
    J, J_d, M : (N, 6, 6) Jacobian (θ̇ = J Ẋ) [rad/m, rad/rad], homogenised Jacobian [rad/m],
        joint-space mass matrix [kg m²]
    inv_kJ, inv_kM : (N,) 1/cond₂(J_d), 1/cond₂(M J)
    reachable : (N,) bool
    J_X, MJ : (N, 6, 6);  J_q : (N, 6) diagonal of J_q [m²/rad]
    alpha1_deg, alpha2_deg : (N, 6) spherical- and universal-joint angles [deg]
    singular : (N,) bool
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
    singular: np.ndarray


@dataclass(frozen=True)
class GlobalIndices(ResultMapping):
    """Global results for n designs over a grid (all arrays (n,)).

    ``eta_J``, ``eta_M``, ``min_inv_kJ`` and ``min_inv_kM`` are NaN unless the design reaches every grid
    pose (a singular pose, see :class:`LocalIndices`, is not reached); the constraint quantities
    (α limits, rod and arm distances [m]) are taken over the poses it reaches. ``reach_min`` is the
    smallest IK discriminant margin 1 − c²/(a² + b²) over every pose and leg (≥ 0 iff every leg reaches
    every pose). ``dist_arms_min`` is the smallest distance between two arm axes (segments B_i → U_i,
    all 15 pairs) [m]; it is the last field, after ``valid`` and ``grid``, so that positional use of
    the older fields is unchanged.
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
    dist_arms_min: np.ndarray | None = None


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
                  backend: Backend = "compiled", robot: str | None = None, **option_kwargs) -> LocalIndices:
    """Joint angles, Jacobians, mass matrix and local indices of one design at N poses.

    Parameters
    ----------
    design : Design or GoughStewart, or an array or ``"name=value,..."`` string of ``robot``'s variables
        (the Hexa: [r_B, r_P, theta_P_deg, l1, l2]; the Gough–Stewart platform: [r_B, r_P, theta_B_deg,
        theta_P_deg, l_min, l_max]).
    poses : array_like (N, 6) or (6,)
        x, y, z [m], rx, ry, rz [rad] with R = Rz(rz) Ry(ry) Rx(rx).
    options, **option_kwargs
        :class:`~hexa_sym.robots.hexa.options.ModelOptions` (branch, arm_planes, inertia_frame; the Hexa only).
    backend : {"compiled", "casadi"}
    robot : {"hexa", "gough-stewart"}, optional
        Registry name (:data:`hexa_sym.robots.ROBOTS`); a design object names its own robot, arrays and
        strings default to "hexa".

    Returns
    -------
    LocalIndices
        (:class:`~hexa_sym.indices.robot_indices.RobotLocalIndices` for another robot than the Hexa.)
        Singular poses (1/k below :data:`hexa_sym.robots.poses.SINGULAR_INV_K`) have ``singular`` True,
        ``reachable`` False and NaN values, like unreachable ones.

    Raises
    ------
    InvalidDesignError, InvalidPoseError
    InvalidOptionError
        an unknown ``robot`` (the message lists the valid names).
    PoseOutsideDomainError
        (an :class:`InvalidPoseError`) for a pose with the platform centre on the base plane or on the other
        side of it than the robot's ``domain_side`` (the Hexa, the Gough–Stewart platform: z ≤ 0), for
        every robot alike (:func:`hexa_sym.robots.poses.check_pose_domain`).
    """
    from hexa_sym.indices.robot_indices import resolve_robot, robot_local_indices
    name = resolve_robot(design, robot)
    if not get_robot(name).hand_tuned:
        return robot_local_indices(design, poses, name, backend=backend, options=options, **option_kwargs)
    d = _as_design(design)
    q = check_pose_domain(as_poses(poses), get_robot(name).model())     # the robot's side of the base plane
    ev = get_evaluator(as_options(options, **option_kwargs), backend)
    return LocalIndices(**ev.local(d.params(), q))


def global_indices(designs, grid="paper", *, options: ModelOptions | dict | None = None,
                   backend: Backend = "compiled", n_threads: int = 1, robot: str | None = None,
                   **option_kwargs) -> GlobalIndices:
    """Global indices η_J, η_M (weighted means over a workspace grid) of n designs in one call.

    Parameters
    ----------
    designs : Design or GoughStewart, a list of them, or array_like (n, k) of ``robot``'s variables
        (the Hexa: (n, 5) [r_B, r_P, theta_P_deg, l1, l2]; the Gough–Stewart platform: (n, 6) [r_B, r_P,
        theta_B_deg, theta_P_deg, l_min, l_max]). An invalid array row gives NaN for that row
        (``valid`` False), not an exception.
    grid : "paper" (3×3×3 nodes, default), int n (n³ nodes), "cells:n", "gauss:n", or a Grid
        Any spec :func:`hexa_sym.workspace.make_grid` accepts (also 6-D grids with orientations).
    options, **option_kwargs
        :class:`~hexa_sym.robots.hexa.options.ModelOptions` (branch, arm_planes, inertia_frame), as a
        ModelOptions, a dict or keyword arguments; the Hexa only.
    backend : {"compiled", "casadi"}
        "compiled" (default): generated C, compiled on first use and cached (falls back to "casadi" with a
        warning when no C compiler works); "casadi": CasADi's virtual machine, slower, no compiler needed
        (:mod:`hexa_sym.compiled.evaluator`).
    n_threads : int
        Threads for the Hexa's compiled backend (designs are split between them).
    robot : {"hexa", "gough-stewart"}, optional
        Registry name; design objects name their own robot, arrays default to "hexa".

    Returns
    -------
    GlobalIndices for the Hexa; :class:`~hexa_sym.indices.robot_indices.RobotGlobalIndices` for another
    robot (its constraint quantities in ``quantities``).
    """
    from hexa_sym.indices.robot_indices import resolve_robot, robot_global_indices
    name = resolve_robot(designs, robot)
    if not get_robot(name).hand_tuned:
        return robot_global_indices(designs, grid, name, backend=backend, options=options, **option_kwargs)
    n_threads = check_n_threads(n_threads)
    P, valid = design_params_array(designs)
    g: Grid = make_grid(grid)
    check_pose_domain(g.poses, get_robot(name).model())
    ev = get_evaluator(as_options(options, **option_kwargs), backend)
    res = ev.global_quantities(P, g.poses, g.weights, n_threads=n_threads)
    return GlobalIndices(**res, valid=valid, grid=g.name)
