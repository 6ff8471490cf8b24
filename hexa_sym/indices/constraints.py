"""Constraint values of docs/robots/hexa.md#constraints, as numbers an optimiser can use (g ≤ 0 is feasible).

Every constraint is normalised by its limit so that the values are comparable (0.1 means "10 % past the
limit"). A quantity that does not exist for a design (a design that does not exist, a workspace it does
not reach) gets the fixed violation :data:`MISSING_PENALTY` instead of NaN, so an optimiser always
receives finite numbers.

Modes
-----
``"paper"``
    rod–rod clearance over every pair except the three whose platform joints coincide at θ_P = 120°
    ((2,3), (4,5), (6,1)); the paper's optimum is only feasible this way.
``"realistic"``
    rod–rod clearance over all 15 pairs, plus a minimum spacing between neighbouring joints on the
    platform and on the base (joint housings need room), plus arm–arm clearance: the arms (links l1,
    segments B_i → U_i) are cylinders of the link radius like the rods, so the distance between the axes
    of every pair of arms must be at least two link radii. All 15 pairs are checked: within the design
    bounds the base joints of any two legs can be closer than the arms are long together
    (|B_i − B_j| ≤ 2 r_B = 0.3 m ≤ 2 l1 at r_B = 0.15 m) and arms of different pairs swing in planes
    that intersect, so no pair can be ruled out by geometry alone. Rod–arm contacts are not checked.

Reach
-----
The ``reach`` constraint is a margin, not a flag: with the IK of leg i at a pose written as
c = a cos θ + b sin θ (a solution exists iff |c| ≤ ρ = √(a² + b²)), it is

    g_reach = max over grid poses and legs of |c|/ρ − 1  =  √(1 − reach_min) − 1   ∈ [−1, ∞),

negative when every leg reaches every pose (−1 would be c = 0 everywhere), 0 at the edge of reach,
positive when some pose is out of reach, growing linearly in how far. A design that reaches every pose
by the IK but has a singular one (not counted as reached, see :class:`hexa_sym.LocalIndices`) gets
1 − frac_reachable > 0 instead.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER, PAPER_LINK_RADIUS, design_params_array
from hexa_sym.errors import InvalidOptionError
from hexa_sym.compiled.evaluator import Backend, get_evaluator
from hexa_sym.indices import GlobalIndices
from hexa_sym.robots.hexa.options import as_options
from hexa_sym.robots.hexa.contract import hexa_model
from hexa_sym.robots.poses import check_pose_domain
from hexa_sym.workspace import make_grid

Mode = Literal["paper", "realistic"]
MISSING_PENALTY = 1.0


@dataclass(frozen=True)
class ConstraintLimits:
    """Limits of docs/robots/hexa.md#constraints (the paper's values by default)."""

    alpha1_max_deg: float = 90.0
    alpha2_min_deg: float = 30.0
    min_inv_kJ: float = 0.2
    min_inv_kM: float = 0.04
    rod_clearance: float = 2 * PAPER_LINK_RADIUS   # minimum distance between rod axes [m]
    min_joint_spacing: float = 0.03                 # realistic mode only [m]
    arm_clearance: float = 2 * PAPER_LINK_RADIUS   # minimum distance between arm axes, realistic only [m]

    def __post_init__(self):
        for f in ("alpha1_max_deg", "alpha2_min_deg", "min_inv_kJ", "min_inv_kM", "rod_clearance",
                  "min_joint_spacing", "arm_clearance"):
            v = getattr(self, f)
            if not np.isfinite(v) or v <= 0:
                raise InvalidOptionError(f"constraint limit {f} must be positive and finite, got {v}")


def constraint_names(mode: Mode = "paper") -> tuple[str, ...]:
    base = ("exists", "bounds", "reach", "alpha1", "alpha2", "inv_kJ", "inv_kM", "rod_distance")
    return base + (("joint_spacing", "arm_distance") if mode == "realistic" else ())


def joint_spacing(params: np.ndarray) -> np.ndarray:
    """Smallest distance between neighbouring joints on the platform and on the base [m], (n,)."""
    r_B, r_P, th_P = params[:, 0], params[:, 1], params[:, 2]
    with np.errstate(invalid="ignore"):
        th_B = 2 * np.arcsin(np.clip(r_P * np.sin(th_P / 2) / r_B, -1, 1))
    third = 2 * np.pi / 3
    plat = 2 * r_P * np.minimum(np.sin(th_P / 2), np.abs(np.sin((third - th_P) / 2)))
    base = 2 * r_B * np.minimum(np.sin(th_B / 2), np.abs(np.sin((third - th_B) / 2)))
    return np.minimum(plat, base)


def existence_margin(X: np.ndarray) -> np.ndarray:
    """The ``exists`` constraint value (n,) of design rows X (n, 5): the θ_B rule of the Hexa's contract,
    (r_P sin(θ_P/2) − r_B) / r_B (≤ 0 where θ_B exists), and :data:`MISSING_PENALTY` where another of its
    existence rules fails or the value is not finite."""
    hexa = hexa_model()
    P = hexa.params(X)
    k = [r.name for r in hexa.existence_rules()].index("theta_B")
    others = np.delete(hexa.rules_hold(P), k, axis=1).all(axis=1)
    with np.errstate(all="ignore"):
        g = hexa.existence_values(P)[:, k] / np.abs(X[:, 0])
    return np.where(others & np.isfinite(g), g, MISSING_PENALTY)


def reach_margin(indices: GlobalIndices) -> np.ndarray:
    """The ``reach`` constraint value (n,): worst |c|/ρ − 1 over poses and legs (see module docstring).

    Negative when every leg reaches every grid pose, positive when not; 1 − frac_reachable for a design
    whose only unreached poses are singular; NaN where the design does not exist.
    """
    with np.errstate(invalid="ignore"):
        m = np.sqrt(np.maximum(1.0 - indices.reach_min, 0.0)) - 1.0
        frac = indices.frac_reachable
        return np.where((m > 0) | (frac >= 1.0), m, np.maximum(m, 1.0 - frac))


@dataclass(frozen=True)
class ConstraintValues:
    """G (n, k) normalised constraint values (≤ 0 feasible), their names, and the global indices."""

    G: np.ndarray
    names: tuple[str, ...]
    indices: GlobalIndices
    mode: str
    limits: ConstraintLimits = field(default_factory=ConstraintLimits)

    @property
    def feasible(self) -> np.ndarray:
        return np.all(self.G <= 0, axis=1)

    @property
    def CV(self) -> np.ndarray:
        """Total violation Σ max(g, 0) per design (pymoo's convention)."""
        return np.maximum(self.G, 0).sum(axis=1)

    def as_dict(self) -> dict[str, np.ndarray]:
        return {n: self.G[:, i] for i, n in enumerate(self.names)}


def evaluate_constraints(indices: GlobalIndices, X: np.ndarray, params: np.ndarray, mode: Mode = "paper",
                         limits: ConstraintLimits | None = None) -> np.ndarray:
    """Normalised constraint matrix (n, k) from already computed global indices (no re-evaluation)."""
    if mode not in ("paper", "realistic"):
        raise InvalidOptionError(f"constraint mode must be 'paper' or 'realistic', got {mode!r}")
    lim = limits or ConstraintLimits()
    X = np.asarray(X, float).reshape(-1, 5)
    span = BOUNDS_UPPER - BOUNDS_LOWER
    with np.errstate(invalid="ignore", divide="ignore"):
        exists = existence_margin(X)
        bounds = np.max(np.maximum(BOUNDS_LOWER - X, X - BOUNDS_UPPER) / span, axis=1)
        ix = indices
        reach = reach_margin(ix)
        dist = ix.dist_paper_min if mode == "paper" else ix.dist_all_min
        cols = [exists, bounds, reach,
                (ix.alpha1_max_deg - lim.alpha1_max_deg) / lim.alpha1_max_deg,
                (lim.alpha2_min_deg - ix.alpha2_min_deg) / lim.alpha2_min_deg,
                (lim.min_inv_kJ - ix.min_inv_kJ) / lim.min_inv_kJ,
                (lim.min_inv_kM - ix.min_inv_kM) / lim.min_inv_kM,
                (lim.rod_clearance - dist) / lim.rod_clearance]
        if mode == "realistic":
            cols.append(joint_spacing_column(params, lim))
            arms = np.nan if ix.dist_arms_min is None else ix.dist_arms_min
            cols.append((lim.arm_clearance - arms) / lim.arm_clearance * np.ones(len(X)))
    G = np.column_stack(cols)
    G[~np.isfinite(G)] = MISSING_PENALTY
    return G


def joint_spacing_column(params: np.ndarray, limits: ConstraintLimits) -> np.ndarray:
    """The realistic mode's ``joint_spacing`` constraint column (n,) of parameter rows (n, 8) (NaN rows: the
    penalty), the one home of its formula for :func:`evaluate_constraints` and the compiled assembly."""
    with np.errstate(invalid="ignore", divide="ignore"):
        g = (limits.min_joint_spacing - joint_spacing(params)) / limits.min_joint_spacing
    return np.where(np.isfinite(g), g, MISSING_PENALTY)


def assembly_constants(mode: Mode = "paper", limits: ConstraintLimits | None = None) -> np.ndarray:
    """The constants of the compiled constraint assembly (``hexa_eval_problem`` in ``codegen/hexa_batch.h``),
    shape (32,): unit scales (5), mass parameters (3), design bounds lower, upper, span (5 each), the
    limits (7, :class:`ConstraintLimits`' fields in order), the index of the θ_B existence rule and the mode
    flag (1: realistic). The C code then computes what :func:`evaluate_constraints` computes, in the same
    operations and order."""
    if mode not in ("paper", "realistic"):
        raise InvalidOptionError(f"constraint mode must be 'paper' or 'realistic', got {mode!r}")
    lim = limits or ConstraintLimits()
    hexa = hexa_model()
    scale = [v.to_model for v in hexa.variables]
    tail = [m.default * m.to_model for m in hexa.mass]
    k = [r.name for r in hexa.existence_rules()].index("theta_B")
    fields = (lim.alpha1_max_deg, lim.alpha2_min_deg, lim.min_inv_kJ, lim.min_inv_kM, lim.rod_clearance,
              lim.min_joint_spacing, lim.arm_clearance)
    c = np.concatenate([scale, tail, BOUNDS_LOWER, BOUNDS_UPPER, BOUNDS_UPPER - BOUNDS_LOWER, fields,
                        [k, 1.0 if mode == "realistic" else 0.0]]).astype(float)
    return c


def constraint_values(designs, grid="paper", *, mode: Mode = "paper", limits: ConstraintLimits | None = None,
                      options=None, backend: Backend = "compiled", n_threads: int = 1,
                      robot: str | None = None) -> ConstraintValues:
    """Constraint values of docs/robots/hexa.md#constraints for n designs (see module docstring).

    Parameters
    ----------
    designs : Design or GoughStewart, a list of them, or array_like (n, k) of ``robot``'s variables
        (the Hexa: (n, 5) [r_B, r_P, theta_P_deg, l1, l2])
    grid : workspace grid specification (see :func:`hexa_sym.make_grid`)
    mode : {"paper", "realistic"}
        The Hexa's constraint modes; another robot has one set of constraints (leave ``mode`` at "paper").
    limits : ConstraintLimits, optional (the Hexa's)
    robot : {"hexa", "gough-stewart"}, optional
        Registry name; design objects name their own robot, arrays default to "hexa". Another robot's
        constraints are those of :mod:`hexa_sym.indices.robot_constraints`.

    Returns
    -------
    ConstraintValues
        ``G`` (n, k) with names :func:`constraint_names` (``mode``), ≤ 0 where satisfied.
    """
    from hexa_sym.indices.robot_indices import resolve_robot
    from hexa_sym.robots import get_robot
    name = resolve_robot(designs, robot)
    if not get_robot(name).hand_tuned:
        if mode != "paper" or limits is not None or options is not None:
            raise InvalidOptionError(f"mode, limits and options are the Hexa's constraint settings; robot "
                                     f"{name!r} has its own (hexa_sym.indices.robot_constraints)")
        from hexa_sym.indices.robot_constraints import robot_constraint_values
        G, names, ix = robot_constraint_values(designs, grid, name, backend=backend)
        return ConstraintValues(G, names, ix, name, getattr(get_robot(name).model(), "limits", None))
    if mode not in ("paper", "realistic"):
        raise InvalidOptionError(f"constraint mode must be 'paper' or 'realistic', got {mode!r}")
    from hexa_sym.robots.hexa.design import Design
    if isinstance(designs, Design):
        X = designs.as_array()[None, :]
    elif isinstance(designs, (list, tuple)) and designs and all(isinstance(d, Design) for d in designs):
        X = np.array([d.as_array() for d in designs])
    else:
        X = np.asarray(designs, float).reshape(-1, 5)
    P, valid = design_params_array(designs)
    g = make_grid(grid)
    check_pose_domain(g.poses, get_robot(name).model())
    res = get_evaluator(as_options(options), backend).global_quantities(P, g.poses, g.weights, n_threads)
    ix = GlobalIndices(**res, valid=valid, grid=g.name)
    G = evaluate_constraints(ix, X, P, mode, limits)
    return ConstraintValues(G, constraint_names(mode), ix, mode, limits or ConstraintLimits())
