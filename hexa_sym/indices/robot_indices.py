"""Local and global indices of any robot of the contract, through the generic evaluator.

:func:`hexa_sym.local_indices`, :func:`hexa_sym.global_indices` and :func:`hexa_sym.constraint_values`
dispatch here for every robot except the Hexa (which keeps its hand-tuned evaluator): the compiled
library of :mod:`hexa_sym.compiled.generic` (CasADi's virtual machine without a compiler), with the
mirror fold when the robot has it. The full matrices of :func:`robot_local_indices` come from the
robot's CasADi ``full`` function, mapped over the poses.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexa_sym.errors import InvalidDesignError, InvalidOptionError
from hexa_sym.indices import ResultMapping
from hexa_sym.robots.hexa.options import ModelOptions, as_options
from hexa_sym.workspace import make_grid
from hexa_sym.robots import ROBOTS, get_robot, robot_of
from hexa_sym.robots.base import RobotModel
from hexa_sym.compiled.generic import RobotEvaluator


@dataclass(frozen=True)
class RobotLocalIndices(ResultMapping):
    """Local results of one design of a contract robot at N poses (unreachable poses NaN, reachable False).

    Attributes
    ----------
    theta : (N, n_legs) actuated joint variables (leg lengths [m] for the Gough–Stewart platform)
    J, J_d, M, MJ : (N, n, n) Jacobian (θ̇ = J Ẋ), homogenised Jacobian, joint-space mass matrix, M·J
        (n = the model's ``n_dof``: 6, or 3 for a translational robot)
    inv_kJ, inv_kM : (N,) 1/cond₂(J_d), 1/cond₂(M J)
    reachable : (N,) bool
    reach_min : (N,) smallest per-leg reach margin (>= 0 where every leg reaches)
    singular : (N,) bool, every leg reaches but J_d or M J is singular (1/k zero or not finite)
    quantities : dict name -> (N,) the robot's per-pose constraint quantities (``model.quantities``)
    robot : registry name
    """

    theta: np.ndarray
    J: np.ndarray
    J_d: np.ndarray
    M: np.ndarray
    MJ: np.ndarray
    inv_kJ: np.ndarray
    inv_kM: np.ndarray
    reachable: np.ndarray
    reach_min: np.ndarray
    singular: np.ndarray
    quantities: dict
    robot: str


@dataclass(frozen=True)
class RobotGlobalIndices(ResultMapping):
    """Global results of n designs of a contract robot over a grid (arrays (n,)).

    ``eta_J``, ``eta_M``, ``min_inv_kJ``, ``min_inv_kM`` are NaN unless the design reaches every grid pose;
    ``quantities`` (name -> (n,)) are the minima of the per-pose constraint quantities over the poses it
    reaches. ``valid`` is False where a row does not describe a robot that exists.
    """

    eta_J: np.ndarray
    eta_M: np.ndarray
    min_inv_kJ: np.ndarray
    min_inv_kM: np.ndarray
    frac_reachable: np.ndarray
    reach_min: np.ndarray
    quantities: dict
    valid: np.ndarray
    grid: str
    robot: str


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
    return found or robot or "hexa"


def design_rows(designs, model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """(P (n, n_params) model parameter rows, valid (n,) bool) from design objects or an (n, k) array."""
    cls = next(e.design for e in ROBOTS.values() if e.name == model.name)
    if isinstance(designs, cls):
        designs = [designs]
    if isinstance(designs, (list, tuple)) and designs and all(isinstance(d, cls) for d in designs):
        return np.array([d.params() for d in designs]), np.ones(len(designs), bool)
    X = np.asarray(designs, float)
    if X.ndim == 1:
        X = X[None, :]
    P = model.params(X)                 # raises InvalidDesignError naming the columns on a bad shape
    return P, model.params_valid(P)


def _check_options(options, option_kwargs, robot: str) -> None:
    if option_kwargs or as_options(options) != ModelOptions():
        raise InvalidOptionError(f"model options (branch, arm_planes, inertia_frame) are the Hexa's; "
                                 f"robot {robot!r} has none")


def _evaluator(model: RobotModel, backend: str) -> RobotEvaluator:
    return RobotEvaluator(model, backend)


def robot_local_indices(design, poses, robot: str, *, backend: str = "compiled", options=None,
                        **option_kwargs) -> RobotLocalIndices:
    """Local indices of one design of a contract robot at N poses (see :func:`hexa_sym.local_indices`)."""
    _check_options(options, option_kwargs, robot)
    entry = get_robot(robot)
    model = entry.model()
    if isinstance(design, str):
        design = entry.design.parse(design)
    elif isinstance(design, dict):
        design = entry.design.from_mapping(design)
    P, valid = design_rows(design, model)
    if len(P) != 1:
        raise InvalidDesignError(f"local_indices takes one design, got {len(P)}")
    if not valid[0]:
        model.check_params(P[0])        # raises quoting the broken rule
    q = model.model_poses(poses)         # shape, rotation and the one domain rule (the robot's side of the base)
    N = len(q)
    pq = _evaluator(model, backend).pose_quantities(P, q)
    full = model.functions()["full"].map(N)
    theta, _, J, J_d, M, MJ, quant = (np.asarray(a) for a in full(q.T, np.repeat(P.T, N, axis=1)))
    ok = pq["reachable"][0]

    d = model.n_dof

    def blocks(a):
        a = a.reshape(d, N, d).transpose(1, 0, 2).copy()
        a[~ok] = np.nan
        return a

    th = theta.T.copy()
    th[~ok] = np.nan
    quants = {}
    for i, qd in enumerate(model.quantities):
        v = quant.reshape(len(model.quantities), N)[i].copy()
        v[~ok] = np.nan
        quants[qd.name] = v
    return RobotLocalIndices(theta=th, J=blocks(J), J_d=blocks(J_d), M=blocks(M), MJ=blocks(MJ),
                             inv_kJ=pq["inv_kJ"][0], inv_kM=pq["inv_kM"][0], reachable=ok,
                             reach_min=pq["reach_min"][0], singular=(pq["reach_min"][0] >= 0) & ~ok,
                             quantities=quants, robot=robot)


def robot_global_indices(designs, grid, robot: str, *, backend: str = "compiled", fold: bool = True,
                         options=None, **option_kwargs) -> RobotGlobalIndices:
    """Global indices of n designs of a contract robot (see :func:`hexa_sym.global_indices`)."""
    _check_options(options, option_kwargs, robot)
    model = get_robot(robot).model()
    P, valid = design_rows(designs, model)
    g = make_grid(grid)
    res = _evaluator(model, backend).global_quantities(P, model.model_poses(g.poses), g.weights, fold=fold)
    return global_result(model, res, valid, g.name, robot)


def global_result(model: RobotModel, res: dict, valid: np.ndarray, grid: str, robot: str) -> RobotGlobalIndices:
    """:class:`RobotGlobalIndices` from the evaluator's per-design outputs ``res`` (name -> (n,), the names of
    :func:`hexa_sym.compiled.generic.global_fields`) and ``valid`` (n,) bool."""
    return RobotGlobalIndices(eta_J=res["eta_J"], eta_M=res["eta_M"], min_inv_kJ=res["min_inv_kJ"],
                              min_inv_kM=res["min_inv_kM"], frac_reachable=res["frac_reachable"],
                              reach_min=res["reach_min"], quantities={q.name: res[q.name] for q in model.quantities},
                              valid=valid, grid=grid, robot=robot)
