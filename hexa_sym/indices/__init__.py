"""Public entry points: local and global dexterity indices of any registered robot
(docs/robots/hexa.md#local-indices).

One implementation for every robot: the robot's registry entry (:func:`hexa_sym.robots.get_robot`)
gives its design class, its contract model (built with its model options, if it has any) and, if it
offers one, a fast evaluator (the Hexa's hand-tuned kernels); otherwise the generic evaluator of
:mod:`hexa_sym.compiled.generic` runs the contract. The results are one type per kind,
:class:`LocalIndices` and :class:`GlobalIndices`, whose robot-specific quantities live in ``quantities``
(also readable as attributes and items: ``res.alpha1_max_deg``, ``res["dist_all_min"]``).
"""
from __future__ import annotations


import numpy as np

from hexa_sym.errors import InvalidDesignError, InvalidOptionError
from hexa_sym.robots import DEFAULT_ROBOT, ROBOTS, get_robot, robot_of
from hexa_sym.robots.base import RobotModel
from hexa_sym.validators import check_n_threads
from hexa_sym.workspace import make_grid

BACKENDS = ("compiled", "casadi")


class ResultMapping:
    """Results that also behave as read-only mappings (``res["eta_J"]``)."""

    def __getitem__(self, key):
        if key not in self.keys() and key not in ("quantities", "robot"):
            raise KeyError(key)
        return getattr(self, key)

    def keys(self):
        raise NotImplementedError

    def items(self):
        return [(k, getattr(self, k)) for k in self.keys()]

    def __contains__(self, key):
        return key in self.keys()

    def to_dict(self):
        return dict(self.items())


class _Quantities(ResultMapping):
    """Common fields, then the robot's own quantities (``quantities``), readable as attributes too."""

    _COMMON: tuple = ()
    _TAIL: tuple = ()

    def __init__(self, quantities=None, robot=None, **values):
        d = self.__dict__                   # (frozen: written here only; an optimiser builds one per call)
        for k in self._COMMON + self._TAIL:
            d[k] = values.pop(k, None)
        q = dict(quantities) if quantities else {}
        if values:
            q.update(values)
        d["quantities"] = q
        d["robot"] = robot

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __getattr__(self, name):
        q = self.__dict__.get("quantities")
        if q is not None and name in q:
            return q[name]
        raise AttributeError(f"{type(self).__name__} has no field or quantity {name!r}")

    def __setstate__(self, state):
        if "quantities" not in state:                  # pickled before the one result type
            q = {k: state.pop(k) for k in list(state) if k not in self._COMMON + self._TAIL + ("robot",)}
            state["quantities"] = {k: v for k, v in q.items() if v is not None}
            state.setdefault("robot", None)
        self.__dict__.update(state)

    def keys(self):
        return ([k for k in self._COMMON if self.__dict__.get(k) is not None] + list(self.quantities)
                + list(self._TAIL))

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(self.keys())}; robot={self.robot!r})"


class LocalIndices(_Quantities):
    """Local results at N poses of one design, the one type for every robot.

    A pose is ``reachable`` when every leg reaches it (the inverse kinematics has a solution) and it is
    not singular. It is ``singular`` when every leg reaches it but 1/k_J or 1/k_M is below
    :data:`hexa_sym.robots.poses.SINGULAR_INV_K` (1e-6) or not finite. Where ``reachable`` is False (either
    reason) every other array is NaN for that pose.

    Attributes
    ----------
    theta : (N, n_legs) actuated joint variables [rad, or m for prismatic legs]
    J, J_d, M, MJ : (N, n, n) Jacobian (θ̇ = J Ẋ), homogenised Jacobian, joint-space mass matrix [kg m²],
        M·J (n = the model's ``n_dof``)
    inv_kJ, inv_kM : (N,) 1/cond₂(J_d), 1/cond₂(M J)
    reachable, singular : (N,) bool
    reach_min : (N,) smallest per-leg reach margin (>= 0 where every leg reaches), where the evaluator
        gives it (None for the Hexa's fast evaluator)
    quantities : dict name -> (N, ...) the robot's own per-pose outputs: the contract's per-pose
        constraint quantities (``model.quantities``); the Hexa's J_X, MJ (N, 6, 6), J_q (N, 6) diagonal of
        J_q [m²/rad], alpha1_deg, alpha2_deg (N, 6) spherical- and universal-joint angles [deg]
    robot : registry name
    """

    _COMMON = ("theta", "J", "J_d", "M", "MJ", "inv_kJ", "inv_kM", "reachable", "singular", "reach_min")


class GlobalIndices(_Quantities):
    """Global results for n designs over a grid (arrays (n,)), the one type for every robot.

    ``eta_J``, ``eta_M``, ``min_inv_kJ`` and ``min_inv_kM`` are NaN unless the design reaches every grid
    pose (a singular pose, see :class:`LocalIndices`, is not reached). ``reach_min`` is the smallest
    per-leg reach margin over every pose and leg (≥ 0 iff every leg reaches every pose; the Hexa: the IK
    discriminant margin 1 − c²/(a² + b²)). ``quantities`` (name -> (n,)) are the robot's constraint
    quantities over the poses it reaches: the contract's minima of its per-pose quantities; the Hexa's
    evaluator gives alpha1_max_deg, alpha2_min_deg, dist_paper_min, dist_all_min (rod axes) and
    dist_arms_min (arm axes) [deg, m]. ``valid`` is False where a row does not describe a robot that
    exists.
    """

    _COMMON = ("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable", "reach_min")
    _TAIL = ("valid", "grid")


#: The contract's names of the two result types (the same classes).
RobotLocalIndices = LocalIndices
RobotGlobalIndices = GlobalIndices


def resolve_robot(designs, robot: str | None) -> str:
    """Registry name for ``designs`` (design objects name their robot) and an optional ``robot=``.

    Raises
    ------
    InvalidOptionError
        ``robot`` is not registered (the message lists the valid names).
    InvalidDesignError
        design objects of another robot than ``robot``.
    """
    if robot is not None:
        get_robot(robot)
    found = robot_of(designs)
    if found is not None and robot is not None and found != robot:
        raise InvalidDesignError(f"designs of robot {found!r} given with robot={robot!r}; drop robot= or "
                                 f"pass arrays")
    return found or robot or DEFAULT_ROBOT


def entry_model(entry, options=None, **option_kwargs) -> RobotModel:
    """The contract model of a registry entry, built with its model options (a robot without options
    refuses them)."""
    if entry.options is None:
        if option_kwargs or options is not None:
            have = ", ".join(e.name for e in ROBOTS.values() if e.options is not None)
            raise InvalidOptionError(f"robot {entry.name!r} has no model options (given: "
                                     f"{', '.join(option_kwargs) or 'options='}); only {have} take them")
        return entry.model()
    return entry.model(entry.options(options, **option_kwargs))


def design_rows(designs, model: RobotModel, entry=None) -> tuple[np.ndarray, np.ndarray]:
    """(P (n, n_params) model parameter rows, valid (n,) bool) from design objects or an (n, k) array.

    The design class's own ``params_array`` is used where it offers one (the Hexa's, with its messages).
    """
    entry = entry or next(e for e in ROBOTS.values() if e.name == model.name)
    cls = entry.design
    if hasattr(cls, "params_array"):
        return cls.params_array(designs)
    if isinstance(designs, cls):
        designs = [designs]
    if isinstance(designs, (list, tuple)) and designs and all(isinstance(d, cls) for d in designs):
        return np.array([d.params() for d in designs]), np.ones(len(designs), bool)
    X = np.asarray(designs, float)
    if X.ndim == 1:
        X = X[None, :]
    P = model.params(X)                 # raises InvalidDesignError naming the columns on a bad shape
    return P, model.params_valid(P)


def design_array(designs, entry, n_vars: int) -> np.ndarray:
    """(n, n_vars) design rows in user units of design objects or an array (for the bounds columns)."""
    cls = entry.design
    if isinstance(designs, cls):
        return designs.as_array()[None, :]
    if isinstance(designs, (list, tuple)) and designs and all(isinstance(d, cls) for d in designs):
        return np.array([d.as_array() for d in designs])
    return np.asarray(designs, float).reshape(-1, n_vars)


def evaluator(entry, model: RobotModel, backend: str = "compiled"):
    """The evaluator of a robot: the fast one its entry offers, else the generic one of the contract."""
    if backend not in BACKENDS:
        raise InvalidOptionError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if entry.fast_evaluator is not None:
        return entry.fast_evaluator(model, backend)
    from hexa_sym.compiled.generic import RobotEvaluator
    return RobotEvaluator(model, backend)


def _as_design(entry, design):
    cls = entry.design
    if isinstance(design, cls):
        return design
    if isinstance(design, str):
        return cls.parse(design)
    if isinstance(design, dict):
        return cls.from_mapping(design)
    try:
        return cls.from_array(np.asarray(design, float).ravel())
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InvalidDesignError):
            raise
        raise InvalidDesignError(f"cannot read a {entry.name} design from {design!r}") from None


def local_indices(design, poses, *, options=None, backend: str = "compiled", robot: str | None = None,
                  **option_kwargs) -> LocalIndices:
    """Joint angles, Jacobians, mass matrix and local indices of one design at N poses.

    Parameters
    ----------
    design : a design object (Design, GoughStewart, Delta), or an array or ``"name=value,..."`` string of
        ``robot``'s variables (the Hexa: [r_B, r_P, theta_P_deg, l1, l2]; the Gough–Stewart platform:
        [r_B, r_P, theta_B_deg, theta_P_deg, l_min, l_max]).
    poses : array_like (N, 6) or (6,)
        x, y, z [m], rx, ry, rz [rad] with R = Rz(rz) Ry(ry) Rx(rx) (a translational robot also takes
        (N, 3) positions).
    options, **option_kwargs
        The robot's model options, if it has any (the Hexa's
        :class:`~hexa_sym.robots.hexa.options.ModelOptions`: branch, arm_planes, inertia_frame).
    backend : {"compiled", "casadi"}
    robot : str, optional
        Registry name (:data:`hexa_sym.robots.ROBOTS`); a design object names its own robot, arrays and
        strings default to "hexa".

    Returns
    -------
    LocalIndices
        Singular poses (1/k below :data:`hexa_sym.robots.poses.SINGULAR_INV_K`) have ``singular`` True,
        ``reachable`` False and NaN values, like unreachable ones.

    Raises
    ------
    InvalidDesignError, InvalidPoseError
    InvalidOptionError
        an unknown ``robot`` (the message lists the valid names), or model options it does not have.
    PoseOutsideDomainError
        (an :class:`InvalidPoseError`) for a pose on the wrong side of the base plane (the robot's
        ``domain_side``: z ≤ 0 for the Hexa).
    """
    entry = get_robot(resolve_robot(design, robot))
    model = entry_model(entry, options, **option_kwargs)
    d = _as_design(entry, design)
    p = np.asarray(d.params(), float)
    if not model.params_valid(p[None, :])[0]:
        model.check_params(p)           # raises quoting the broken rule
    q = model.model_poses(poses)        # shape, rotation and the one domain rule
    out = evaluator(entry, model, backend).local(p, q)
    return LocalIndices(robot=entry.name, **out)


def evaluate_global(entry, designs, grid=None, *, options=None, backend: str = "compiled", n_threads: int = 1,
                    fold: bool = True, **option_kwargs):
    """(model, X (n, n_vars), P (n, n_params), GlobalIndices) of designs of a registry entry over a grid."""
    n_threads = check_n_threads(n_threads)
    model = entry_model(entry, options, **option_kwargs)
    P, valid = design_rows(designs, model, entry)
    X = design_array(designs, entry, len(model.variables))
    g = make_grid(model.task_grid if grid is None else grid)
    res = evaluator(entry, model, backend).global_quantities(P, model.model_poses(g.poses), g.weights,
                                                             n_threads=n_threads, fold=fold)
    return model, X, P, GlobalIndices(**res, valid=valid, grid=g.name, robot=entry.name)


def global_indices(designs, grid=None, *, options=None, backend: str = "compiled", n_threads: int = 1,
                   robot: str | None = None, **option_kwargs) -> GlobalIndices:
    """Global indices η_J, η_M (weighted means over a workspace grid) of n designs in one call.

    Parameters
    ----------
    designs : a design object, a list of them, or array_like (n, k) of ``robot``'s variables
        (the Hexa: (n, 5) [r_B, r_P, theta_P_deg, l1, l2]; the Gough–Stewart platform: (n, 6) [r_B, r_P,
        theta_B_deg, theta_P_deg, l_min, l_max]). An invalid array row gives NaN for that row
        (``valid`` False), not an exception.
    grid : "paper" (3×3×3 nodes), int n (n³ nodes), "cells:n", "gauss:n", or a Grid
        Any spec :func:`hexa_sym.workspace.make_grid` accepts (also 6-D grids with orientations). Default:
        the robot's task grid (``model.task_grid``: "paper" for the Hexa and the Gough–Stewart platform,
        the paper grid moved below the base, "paper@z=-0.3", for the Delta).
    options, **option_kwargs
        The robot's model options, if it has any (the Hexa's ModelOptions: branch, arm_planes,
        inertia_frame), as an options object, a dict or keyword arguments.
    backend : {"compiled", "casadi"}
        "compiled" (default): generated C, compiled on first use and cached (falls back to "casadi" with a
        warning when no C compiler works); "casadi": CasADi's virtual machine, slower, no compiler needed.
    n_threads : int
        Threads of a fast evaluator that has them (the Hexa's; designs are split between them).
    robot : str, optional
        Registry name; design objects name their own robot, arrays default to "hexa".

    Returns
    -------
    GlobalIndices
        The robot's constraint quantities in ``quantities``.
    """
    entry = get_robot(resolve_robot(designs, robot))
    return evaluate_global(entry, designs, grid, options=options, backend=backend, n_threads=n_threads,
                           **option_kwargs)[3]


def robot_local_indices(design, poses, robot: str, *, backend: str = "compiled", options=None,
                        **option_kwargs) -> LocalIndices:
    """:func:`local_indices` with the robot named (kept for compatibility)."""
    return local_indices(design, poses, backend=backend, robot=robot, options=options, **option_kwargs)


def robot_global_indices(designs, grid, robot: str, *, backend: str = "compiled", fold: bool = True,
                         options=None, **option_kwargs) -> GlobalIndices:
    """:func:`global_indices` with the robot named, optionally without the mirror fold (kept for compatibility)."""
    return evaluate_global(get_robot(robot), designs, grid, options=options, backend=backend, fold=fold,
                           **option_kwargs)[3]
