"""The Hexa (6-RUS) stated through the robot contract, built from :mod:`hexa_sym.robots.hexa.model`'s own expressions.

This is the proof that the contract fits the Hexa: the generic evaluator run on :func:`hexa_model`
gives the Hexa evaluator's global indices and constraint quantities (to rounding; the Hexa keeps its
hand-tuned compiled path, which splits design and pose geometry and is bitwise what the studies use).

Per-pose quantities (each reduced by min over reachable poses, see :mod:`hexa_sym.robots.base`):
``alpha1_cos`` (min cos α1: rod vs platform normal), ``alpha2_negcos`` (min of −cos α2: arm vs rod,
so its minimum is −max cos α2), ``rod_distance_paper`` (rod axes, the three pairs whose platform joints
coincide at θ_P = 120° excluded) and ``rod_distance_all`` (all 15 pairs).
"""
from __future__ import annotations

import functools
import math

import casadi as ca
import numpy as np

from hexa_sym.robots.hexa import mass, model
from hexa_sym.robots.hexa.design import (ALUMINIUM_DENSITY, BOUNDS_LOWER, BOUNDS_UPPER, PAPER_LINK_RADIUS,
                      PAPER_PLATFORM_THICKNESS, QUANTITIES)
from hexa_sym.robots.hexa.options import ModelOptions, as_options
from hexa_sym.robots.base import MIRROR_Y, ExistenceRule, Parameter, PoseExpressions, PoseQuantity, RobotModel
from hexa_sym.robots.segments import segment_distance_sx

_UNITS = ("m", "m", "deg", "m", "m")
_DESCRIPTIONS = ("base radius", "platform radius", "angular spacing of a platform joint pair", "arm length",
                 "rod length")


class HexaModel(RobotModel):
    """The Hexa as a :class:`~hexa_sym.robots.base.RobotModel` (model options fixed per instance)."""

    name = "hexa"
    variables = tuple(Parameter(n, u, float(lo), float(hi), float(0.5 * (lo + hi)), d) for n, u, lo, hi, d in
                      zip(("r_B", "r_P", "theta_P_deg", "l1", "l2"), _UNITS, BOUNDS_LOWER, BOUNDS_UPPER,
                          _DESCRIPTIONS))
    mass = (Parameter("density", "kg/m^3", ALUMINIUM_DENSITY, ALUMINIUM_DENSITY, ALUMINIUM_DENSITY),
            Parameter("link_radius", "m", PAPER_LINK_RADIUS, PAPER_LINK_RADIUS, PAPER_LINK_RADIUS),
            Parameter("platform_thickness", "m", PAPER_PLATFORM_THICKNESS, PAPER_PLATFORM_THICKNESS,
                      PAPER_PLATFORM_THICKNESS))
    quantities = (PoseQuantity("alpha1_cos", "1", "min over rods of cos(rod vs platform normal)"),
                  PoseQuantity("alpha2_negcos", "1", "min over legs of -cos(arm vs rod)"),
                  PoseQuantity("rod_distance_paper", "m", "min rod-axis distance, coincident pairs excluded"),
                  PoseQuantity("rod_distance_all", "m", "min rod-axis distance over all 15 pairs"))
    symmetries = (MIRROR_Y,)

    def __init__(self, options: ModelOptions | None = None):
        self.options = as_options(options)

    def existence_rules(self) -> tuple:
        """The Hexa's existence, the one home of the rule that :class:`~hexa_sym.robots.hexa.design.Design`, the
        design arrays, the compiled evaluator (``hexa_exists`` in ``codegen/hexa_batch.c``) and IPOPT
        apply: positive lengths and density, 0 < θ_P < π, and r_P sin(θ_P/2) <= r_B (θ_B exists)."""
        def positive(k, name):
            what, unit = QUANTITIES[name]
            return ExistenceRule(name, lambda p: -p[k], f"{name} [{unit}] must be {what}, got {{{name}}}; give a "
                                 "value > 0", strict=True)
        theta = ("theta_P must lie strictly between 0 and 180 degrees (it is the angle between the two platform "
                 "joints of a pair), got {theta_P_deg:.10g}")
        return (*(positive(k, n) for k, n in ((0, "r_B"), (1, "r_P"), (3, "l1"), (4, "l2"), (6, "link_radius"),
                                              (7, "platform_thickness"), (5, "density"))),
                ExistenceRule("theta_P_pos", lambda p: -p[2], theta, strict=True),
                ExistenceRule("theta_P_max", lambda p: p[2] - math.pi, theta, strict=True),
                ExistenceRule("theta_B", lambda p: p[1] * ca.sin(p[2] / 2) - p[0],
                              "r_P*sin(theta_P/2) exceeds r_B = {r_B:.6g} m by {g:.3g} m, so theta_B does not exist "
                              "(the base joint pair must span the same chord as the platform pair); increase "
                              "r_B or decrease r_P or theta_P"))

    def quantity_floors(self, P: np.ndarray) -> np.ndarray:
        """Paper limits: α1 <= 90°, α2 >= 30°, rod distance >= 2 link radii (both distance columns)."""
        P = np.atleast_2d(np.asarray(P, float))
        n = len(P)
        return np.column_stack([np.full(n, math.cos(math.radians(90.0))), np.full(n, -math.cos(math.radians(30.0))),
                                2 * P[:, 6], 2 * P[:, 6]])

    def characteristic_length(self, p):
        return p[1]

    chain_points = 3

    def leg_points(self, x, R, p) -> ca.SX:
        """Per leg the base revolute joint B_i, the elbow (universal joint) U_i and the platform joint P_i
        (the model's own IK expressions, :func:`~hexa_sym.robots.hexa.model.kinematics_from`), (3, 18) SX.
        Where a leg does not reach, U_i is the clamped IK solution (the rod is then not l2 long)."""
        e = model.kinematics_from(x, R, model.design_geometry(p, self.options), self.options)
        return ca.horzcat(*[c for i in range(6) for c in (e.B[i], e.U[i], e.P[i])])

    def mechanism(self, p, q):
        """Platform, 6 arms (hinge at B_i, actuated, reading θ_i) and 6 rods (ball at U_i, closing at P_i), with
        the mass model's values (:func:`~hexa_sym.robots.hexa.model.design_geometry`): the arm's moment about
        its revolute axis is IM, the rod's are I_perp and I_ax about its centre. The arm's axial moment, which
        never enters the model (the arm turns about a perpendicular axis only), is the solid cylinder's."""
        from hexa_sym.errors import InvalidOptionError
        from hexa_sym.robots.mechanism import Inertial, Link, Mechanism, frame_from_z, numeric, scalar
        if self.options.inertia_frame != "RIRt":
            raise InvalidOptionError("the platform inertia R^T I R (inertia_frame='RtIR') is not a rigid body; "
                                     "describe the robot with inertia_frame='RIRt'")
        pd = ca.DM(np.asarray(p, float))
        q = np.asarray(q, float)
        R = numeric(model.rotation_matrix(*q[3:])).reshape(3, 3)
        g = model.design_geometry(pd, self.options)
        e = model.kinematics_from(ca.DM(q[:3]), ca.DM(R), g, self.options)
        v = {k: scalar(g[k]) for k in ("l1", "l2", "m_P", "I_Pa", "I_Pc", "m_a", "IM", "m_r", "I_perp", "I_ax")}
        r_link = float(pd[6])
        arm_perp = v["IM"] - v["m_a"] * v["l1"] ** 2 / 4     # about the arm's centre, perpendicular to it
        arm_in = Inertial(v["m_a"], np.array([v["l1"] / 2, 0, 0]),
                          np.array([v["m_a"] * r_link ** 2 / 2, arm_perp, arm_perp]))
        rod_in = Inertial(v["m_r"], np.array([0, 0, v["l2"] / 2]), np.array([v["I_perp"], v["I_perp"], v["I_ax"]]))
        theta = numeric(e.theta)
        ez = np.array([0.0, 0.0, 1.0])
        legs = []
        for i in range(6):
            B, U, P, ei = (numeric(a) for a in (e.B[i], e.U[i], e.P[i], g["e"][i]))
            xa = (U - B) / np.linalg.norm(U - B)
            ya = np.cross(ez, ei)
            Ra = np.column_stack([xa, ya, np.cross(xa, ya)])      # the hinge axis e_i x e_z is -y
            legs.append((Link("arm", B, Ra, "hinge", np.array([0.0, -1.0, 0.0]), float(theta[i]), True, arm_in,
                              np.array([v["l1"], 0, 0])),
                         Link("rod", U, frame_from_z(P - U), "ball", np.zeros(3), 0.0, False, rod_in,
                              np.array([0, 0, v["l2"]]), closes_at=np.array([0, 0, v["l2"]]))))
        return Mechanism(q[:3].copy(), R, Inertial(v["m_P"], np.zeros(3), np.array([v["I_Pa"], v["I_Pa"], v["I_Pc"]])),
                         np.array([numeric(a) for a in g["pp"]]), tuple(legs), r_link, float(pd[7]))

    def pose_expressions(self, x, R, p) -> PoseExpressions:
        g = model.design_geometry(p, self.options)
        e = model.kinematics_from(x, R, g, self.options)
        M, MJ = mass.mass_matrix_fast(e)
        pairs = [(i, j) for i in range(6) for j in range(i + 1, 6)]
        coincident = [set(c) for c in model.COINCIDENT_PAIRS]
        dist = {ij: segment_distance_sx(e.U[ij[0]], e.P[ij[0]], e.U[ij[1]], e.P[ij[1]]) for ij in pairs}
        quant = ca.vertcat(ca.mmin(e.cos_alpha1), ca.mmin(-e.cos_alpha2),
                           ca.mmin(ca.vertcat(*[d for ij, d in dist.items() if set(ij) not in coincident])),
                           ca.mmin(ca.vertcat(*dist.values())))
        return PoseExpressions(e.theta, e.reach, e.J, e.J_d, M, MJ, quant,
                               rows={"alpha1_cos": e.cos_alpha1, "alpha2_negcos": -e.cos_alpha2})


def hexa_model(options: ModelOptions | None = None) -> HexaModel:
    """The Hexa's contract model for ``options`` (one instance per options, so functions build once)."""
    return _hexa_model(as_options(options))


@functools.lru_cache(maxsize=None)
def _hexa_model(options: ModelOptions) -> HexaModel:
    return HexaModel(options)
