"""The Hexa's constraint modes (docs/robots/hexa.md#constraints), as numbers an optimiser can use (g ≤ 0 is feasible).

The registry entry offers them (:func:`hexa_sym.robots.hexa.fast.constraint_set`); :func:`hexa_sym.constraint_values`
and the problems reach them through it.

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

import functools
import math
from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np

from hexa_sym.errors import InvalidOptionError
from hexa_sym.validators import is_positive_number
from hexa_sym.robots.base import MISSING_PENALTY
from hexa_sym.robots.hexa.contract import hexa_model
from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER, PAPER_LINK_RADIUS

Mode = Literal["paper", "realistic"]
MODES = ("paper", "realistic")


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
            if not is_positive_number(v):
                raise InvalidOptionError(f"constraint limit {f} must be positive and finite, got {v}")


def constraint_names(mode: Mode = "paper") -> tuple[str, ...]:
    base = ("exists", "bounds", "reach", "alpha1", "alpha2", "inv_kJ", "inv_kM", "rod_distance")
    return base + (("joint_spacing", "arm_distance") if mode == "realistic" else ())


def joint_chords_sx(r_B, r_P, th_P):
    """The four chords between neighbouring joints [m], (4,) SX: on the platform 2 r_P sin(θ_P/2) and
    2 r_P sin((120° − θ_P)/2), on the base the same of r_B and θ_B = 2 asin(r_P sin(θ_P/2) / r_B)
    (clipped to [−1, 1]); θ_P [rad]. The one statement of the joint spacing: the realistic mode's column
    (:func:`joint_spacing`, its numpy twin) and the ε-IPOPT design rows both come from it."""
    third = 2 * math.pi / 3
    th_B = 2 * ca.asin(ca.fmin(ca.fmax(r_P * ca.sin(th_P / 2) / r_B, -1), 1))
    return ca.vertcat(2 * r_P * ca.sin(th_P / 2), 2 * r_P * ca.sin((third - th_P) / 2),
                      2 * r_B * ca.sin(th_B / 2), 2 * r_B * ca.sin((third - th_B) / 2))


@functools.lru_cache(maxsize=None)
def _chords_numpy():
    from hexa_sym.robots.sx_numpy import numpy_function
    p = ca.SX.sym("p", 3)
    return numpy_function(ca.Function("joint_chords", [p], [joint_chords_sx(p[0], p[1], p[2])]))


def joint_spacing(params: np.ndarray) -> np.ndarray:
    """Smallest distance between neighbouring joints on the platform and on the base [m], (n,), of
    parameter rows (n, 8) (:func:`joint_chords_sx`, evaluated by its numpy twin)."""
    P = np.atleast_2d(np.asarray(params, float))[:, :3]
    return np.abs(_chords_numpy()(P)).min(axis=0)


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


def reach_margin(indices) -> np.ndarray:
    """The ``reach`` constraint value (n,): worst |c|/ρ − 1 over poses and legs (see module docstring).

    Negative when every leg reaches every grid pose, positive when not; 1 − frac_reachable for a design
    whose only unreached poses are singular; NaN where the design does not exist.
    """
    with np.errstate(invalid="ignore"):
        m = np.sqrt(np.maximum(1.0 - indices.reach_min, 0.0)) - 1.0
        frac = indices.frac_reachable
        return np.where((m > 0) | (frac >= 1.0), m, np.maximum(m, 1.0 - frac))


def evaluate_constraints(indices, X: np.ndarray, params: np.ndarray, mode: Mode = "paper",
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
            arms = np.nan if getattr(ix, "dist_arms_min", None) is None else ix.dist_arms_min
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




class HexaConstraints:
    """The Hexa's constraint set behind the interface of :class:`hexa_sym.indices.constraints.ContractConstraints`:
    two modes, limits :class:`ConstraintLimits`, columns :func:`constraint_names`, matrix
    :func:`evaluate_constraints`."""

    modes = MODES

    def check(self, mode, limits, robot: str) -> None:
        if mode not in MODES:
            raise InvalidOptionError(f"constraint mode must be 'paper' or 'realistic', got {mode!r}")

    def limits(self, model, limits):
        return limits or ConstraintLimits()

    def names(self, model, mode="paper") -> tuple[str, ...]:
        return constraint_names(mode)

    def matrix(self, model, ix, X, P, mode="paper", limits=None) -> np.ndarray:
        return evaluate_constraints(ix, X, P, mode, limits)

    def assembly(self, model, mode="paper", limits=None) -> np.ndarray:
        """The constants of the compiled constraint assembly (:func:`assembly_constants`), made once per problem."""
        return assembly_constants(mode, limits)

    def assembled(self, evaluator, model, X, poses, weights, consts, mode, limits, n_constr: int, n_threads: int = 1):
        """(P, valid, global outputs, F, G) of design rows X (n, 5) in one compiled call of the Hexa's fast
        evaluator (``hexa_eval_problem``; the realistic mode's joint-spacing column is computed here), or
        None without a compiled library; bitwise what :func:`evaluate_constraints` gives."""
        out = evaluator.problem_values(X, poses, weights, consts, n_constr, n_threads)
        if out is None:
            return None
        from hexa_sym.compiled.reduce import GLOBAL_FIELDS      # (a cached module: no cost after the first call)
        P, glob, F, G = out
        if mode == "realistic":
            G[:, 8] = joint_spacing_column(P, limits)
        return P, ~np.isnan(P[:, 0]), dict(zip(GLOBAL_FIELDS, glob.T)), F, G
