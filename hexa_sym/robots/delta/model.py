"""Clavel's Delta robot (3-DOF translational parallel robot): model (:data:`DELTA`) and design (:class:`Delta`).

Geometry (docs/robots/delta.md). Legs i = 0, 1, 2 sit at φ_i = 0°, 120°, 240°, with u_i = [cos φ_i,
sin φ_i, 0], t_i = [−sin φ_i, cos φ_i, 0], e_z = [0, 0, 1]. The actuated revolute joint i is at
A_i = r_B u_i with axis t_i; the arm of length l_A ends at the elbow E_i = A_i + l_A (cos θ_i u_i −
sin θ_i e_z) (θ_i = 0 horizontal pointing outward, θ_i > 0 turns it downward). The platform only
translates; its centre x = (x, y, z) lies below the base (z < 0) and forearm i, a parallelogram of two
rods of length l_B, joins E_i to C_i = x + r_P u_i, so |C_i − E_i| = l_B.

Inverse kinematics. With D_i = C_i − A_i, d_u = D_i·u_i, d_z = D_i·e_z, the closure |D_i − (E_i − A_i)|² =
l_B² reads d_u cos θ − d_z sin θ = K_i, K_i = (|D_i|² + l_A² − l_B²) / (2 l_A), i.e. ρ_i cos(θ + ψ_i) = K_i
with ρ_i = √(d_u² + d_z²), ψ_i = atan2(d_z, d_u). Of the two solutions θ = −ψ ± acos(K_i/ρ_i), the
elbow-out one (larger l_A cos θ) for d_z < 0 is θ_i = −ψ_i − acos(K_i/ρ_i). The leg reaches when
|K_i/ρ_i| <= 1; its reach margin is 1 − (K_i/ρ_i)² = sin² α_i (>= 0 where it reaches; 0 at the serial
singularity n_i·b_i = 0, where the two branches meet).

Jacobian. Differentiating |C_i − E_i|² = l_B²: n_i·(ẋ − b_i θ̇_i) = 0 with n_i = C_i − E_i and b_i =
∂E_i/∂θ_i = l_A (−sin θ_i u_i − cos θ_i e_z), so row i of J (θ̇ = J ẋ) is n_iᵀ / (n_i·b_i). Every
column is a translation: J_d = J and 1/k_J = 1/cond₂(J).

Mass model (density ρ, link radius r): the platform, a solid disk of radius r_P and the platform
thickness, translates (½ m_P |ẋ|²); arm i, a solid cylinder of length l_A, turns about t_i through A_i
(½ I_A θ̇_i², I_A = m_A (r²/4 + l_A²/3)); each forearm is two solid cylinders of length l_B, both moving
like the line E_i → C_i without spin about their own axis (centre velocity (Ė_i + ẋ)/2, angular velocity
n̂_i × (ẋ − Ė_i)/l_B, I_⊥ = m_B (3 r² + l_B²)/12). With Ė_i = b_i θ̇_i and θ̇ = J ẋ the kinetic energy
is ½ ẋᵀ M_X ẋ, M = J⁻ᵀ M_X J⁻¹ (T = ½ θ̇ᵀ M θ̇) and M J = J⁻ᵀ M_X.

Constraints over the workspace (:class:`DeltaLimits`, chosen in docs/robots/delta.md from the bound
survey): the reach margin; two passive-joint angles of each forearm, as per-pose quantities >= a floor:
``forearm_swing_cos`` (cosine of the angle between the forearm and the plane of its arm, the skew of the
parallelogram, which the rods' ball joints must take) and ``elbow_cos`` (cosine of the deviation of the
arm–forearm angle from 90°, |a_i × n̂_i|, keeping the elbow away from folding onto the arm and from
stretching straight); and the index floors.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hexa_sym.robots.base import MIRROR_Y, ExistenceRule, Parameter, PoseExpressions, PoseQuantity, RobotModel, Symmetry
from hexa_sym.robots.designs import ContractDesign, paper_mass
from hexa_sym.robots.hexa.design import ALUMINIUM_DENSITY, PAPER_LINK_RADIUS, PAPER_PLATFORM_THICKNESS

#: Leg angles φ_i [rad].
LEG_ANGLES = (0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0)
#: Half the spacing of a forearm's two rods, as a fraction of r_P (:meth:`DeltaModel.mechanism`): rod k of
#: leg i joins E_i + s_k h t_i to C_i + s_k h t_i, s = ±1, h = PARALLELOGRAM_HALF_WIDTH r_P. It never enters
#: hexa_sym's model (both rods move like the centre line); 0.5 keeps the three platform bars apart
#: (they would touch at h = r_P tan 60°).
PARALLELOGRAM_HALF_WIDTH = 0.5


@dataclass(frozen=True)
class DeltaLimits:
    """Limits of the Delta's passive-joint constraints [deg] (see docs/robots/delta.md for the choice)."""

    forearm_swing_max_deg: float = 40.0
    elbow_deviation_max_deg: float = 70.0


def leg_frame(i: int) -> tuple[ca.DM, ca.DM]:
    """(u_i, t_i) of leg i, (3,) DM each."""
    phi = LEG_ANGLES[i]
    return ca.DM([math.cos(phi), math.sin(phi), 0.0]), ca.DM([-math.sin(phi), math.cos(phi), 0.0])


class DeltaModel(RobotModel):
    """The Delta robot as a :class:`~hexa_sym.robots.base.RobotModel` (see the module docstring)."""

    name = "delta"
    variables = (
        Parameter("r_B", "m", 0.10, 0.30, 0.20, "radius of the circle of the actuated joints"),
        Parameter("r_P", "m", 0.03, 0.15, 0.05, "radius of the circle of the platform joints"),
        Parameter("l_A", "m", 0.10, 0.40, 0.20, "arm length"),
        Parameter("l_B", "m", 0.20, 0.60, 0.40, "forearm (parallelogram rod) length"),
    )
    mass = paper_mass("arm and rod")
    quantities = (
        PoseQuantity("forearm_swing_cos", "1", "min over legs of cos(angle between forearm and its arm's plane)"),
        PoseQuantity("elbow_cos", "1", "min over legs of cos(deviation of the arm-forearm angle from 90 deg)"),
    )
    symmetries = (Symmetry("mirror_y", MIRROR_Y.pose_sign, (0, 2, 1), True),)
    n_legs = 3
    n_dof = 3
    translational = True
    chain_points = 3
    domain_side = -1
    workspace_centre = (0.0, 0.0, -0.3)
    #: 1/k_J and 1/k_M floors: the Hexa's 0.2, and the 1/k_M floor by the Gough–Stewart's rule (the same
    #: share of otherwise feasible designs removed as the Hexa's 0.04 removes; docs/robots/delta.md).
    index_floors = (0.2, 0.6)

    def __init__(self, limits: DeltaLimits | None = None):
        self.limits = limits or DeltaLimits()

    # ------------------------------------------------------------------ existence
    def existence_rules(self) -> tuple:
        rules = [ExistenceRule(v.name, (lambda k: lambda p: -p[k])(k), f"{v.name} must be a positive length in metres",
                               strict=True) for k, v in enumerate(self.variables)]
        rules += [
            ExistenceRule("density", lambda p: -p[4], "density must be positive (kg/m^3)", strict=True),
            ExistenceRule("link_radius", lambda p: -p[5], "link_radius must be a positive length in metres",
                          strict=True),
            ExistenceRule("platform_thickness", lambda p: -p[6],
                          "platform_thickness must be a positive length in metres", strict=True),
        ]
        return tuple(rules)

    def quantity_floors(self, P: np.ndarray) -> np.ndarray:
        n = len(np.atleast_2d(np.asarray(P, float)))
        lim = self.limits
        out = np.empty((n, 2))         # (filled in place: optimisers call this on every population)
        out[:] = [math.cos(math.radians(lim.forearm_swing_max_deg)), math.cos(math.radians(lim.elbow_deviation_max_deg))]
        return out

    # ------------------------------------------------------------------ model
    def characteristic_length(self, p):
        """Unused (J has no rotational columns, J_d = J); the arm length, for completeness."""
        return p[2]

    @staticmethod
    def inverse_kinematics(x, p) -> tuple[list, list]:
        """(θ_i, reach margin_i) of the three legs at platform position x (3,) SX, elbow-out branch."""
        r_B, r_P, l_A, l_B = p[0], p[1], p[2], p[3]
        theta, reach = [], []
        for i in range(3):
            u, _ = leg_frame(i)
            D = x + (r_P - r_B) * u
            du, dz = ca.dot(D, u), D[2]
            K = (ca.dot(D, D) + l_A ** 2 - l_B ** 2) / (2 * l_A)
            c = K / ca.sqrt(du ** 2 + dz ** 2)
            reach.append(1 - c ** 2)
            theta.append(-ca.atan2(dz, du) - ca.acos(ca.fmax(ca.fmin(c, 1), -1)))
        return theta, reach

    def _joints(self, x, p, theta):
        """(A_i, E_i, C_i, b_i) of the three legs for joint angles theta."""
        r_B, r_P, l_A = p[0], p[1], p[2]
        ez = ca.DM([0.0, 0.0, 1.0])
        out = []
        for i in range(3):
            u, _ = leg_frame(i)
            A = r_B * u
            E = A + l_A * (ca.cos(theta[i]) * u - ca.sin(theta[i]) * ez)
            b = l_A * (-ca.sin(theta[i]) * u - ca.cos(theta[i]) * ez)
            out.append((A, E, x + r_P * u, b))
        return out

    @staticmethod
    def masses(p) -> tuple:
        """(m_P, m_A, I_A, m_B, I_perp) of the mass model (module docstring): the platform disk's mass, the arm's
        mass and moment about its hinge axis t_i through A_i (the cylinder's end), one rod's mass and its
        moment about a perpendicular axis through its centre."""
        r_P, l_A, l_B, rho, r, t_plat = p[1], p[2], p[3], p[4], p[5], p[6]
        m_A = rho * math.pi * r ** 2 * l_A
        m_B = rho * math.pi * r ** 2 * l_B
        return (rho * math.pi * r_P ** 2 * t_plat, m_A, m_A * (r ** 2 / 4 + l_A ** 2 / 3), m_B,
                m_B * (3 * r ** 2 + l_B ** 2) / 12)

    def mechanism(self, p, q):
        """Platform, 3 arms (hinge at A_i about t_i, actuated, reading θ_i) and per leg the parallelogram's two
        rods (each a ball joint on the arm at E_i ± h t_i, closing at C_i ± h t_i on the platform, with h =
        :data:`PARALLELOGRAM_HALF_WIDTH` r_P), with the mass model's values (:meth:`masses`).

        The offset rods move exactly like the centre line E_i → C_i of the mass model: a point of the arm
        on its hinge axis's direction from E_i moves like E_i (the arm turns about t_i), a point of the
        translating platform moves like C_i, so each rod has the centre velocity (Ė_i + ẋ)/2 and the
        angular velocity n̂_i × (ẋ − Ė_i)/l_B of the model, and the same kinetic energy. The offset is what
        holds the platform's rotation in a simulator (with both rods on the centre line, three ball joints
        would leave it free). The rods' axial moment (the solid cylinder's, never entering M) spins freely
        through the ball joints; the arm's axial moment never enters (it turns about t_i only)."""
        from hexa_sym.robots.mechanism import Inertial, Link, Mechanism, frame_from_z, numeric, scalar
        p = np.asarray(p, float)
        q = np.asarray(q, float)
        pd = ca.DM(p)
        r_B, r_P, l_A, l_B, r_link, t_plat = p[0], p[1], p[2], p[3], p[5], p[6]
        m_P, m_A, I_A, m_B, I_perp = (scalar(v) for v in self.masses(pd))
        theta = [scalar(t) for t in self.inverse_kinematics(ca.DM(q[:3]), pd)[0]]
        h = PARALLELOGRAM_HALF_WIDTH * r_P
        arm_perp = I_A - m_A * l_A ** 2 / 4                      # about the arm's centre, perpendicular to it
        arm_in = Inertial(m_A, np.array([l_A / 2, 0, 0]), np.array([m_A * r_link ** 2 / 2, arm_perp, arm_perp]))
        rod_in = Inertial(m_B, np.array([0, 0, l_B / 2]), np.array([I_perp, I_perp, m_B * r_link ** 2 / 2]))
        ez = np.array([0.0, 0.0, 1.0])
        legs = []
        for i in range(3):
            u, t = (numeric(a) for a in leg_frame(i))
            A = r_B * u
            xa = math.cos(theta[i]) * u - math.sin(theta[i]) * ez
            E, C = A + l_A * xa, q[:3] + r_P * u
            Ra = np.column_stack([xa, t, np.cross(xa, t)])        # the hinge axis t_i is the frame's y
            F = frame_from_z(C - E)
            rods = tuple(Link(f"rod{k + 1}", E + s * h * t, F, "ball", np.zeros(3), 0.0, False, rod_in,
                              np.array([0, 0, l_B]), closes_at=np.array([0, 0, l_B]), closes_to=r_P * u + s * h * t,
                              parent=0) for k, s in enumerate((1.0, -1.0)))
            legs.append((Link("arm", A, Ra, "hinge", np.array([0.0, 1.0, 0.0]), theta[i], True, arm_in,
                              np.array([l_A, 0, 0])), *rods))
        I_disk = m_P * (3 * r_P ** 2 + t_plat ** 2) / 12                # the solid disk's (never enters M)
        disk = Inertial(m_P, np.zeros(3), np.array([I_disk, I_disk, m_P * r_P ** 2 / 2]))
        return Mechanism(q[:3].copy(), np.eye(3), disk, np.array([r_P * numeric(leg_frame(i)[0]) for i in range(3)]),
                         tuple(legs), float(r_link), float(t_plat))

    def leg_points(self, x, R, p):
        theta, _ = self.inverse_kinematics(x, p)
        return ca.horzcat(*[ca.horzcat(A, E, C) for A, E, C, _ in self._joints(x, p, theta)])

    def pose_expressions(self, x, R, p) -> PoseExpressions:
        l_A, l_B = p[2], p[3]
        theta, reach = self.inverse_kinematics(x, p)
        legs = self._joints(x, p, theta)
        xd = ca.SX.sym("xd", 3)                      # ẋ, only to form the kinetic energy
        m_P, m_A, I_A, m_B, I_perp = self.masses(p)
        T = 0.5 * m_P * ca.dot(xd, xd)
        rows, swing, elbow = [], [], []
        for i, (A, E, C, b) in enumerate(legs):
            _, t = leg_frame(i)
            n = C - E
            row = n.T / ca.dot(n, b)
            rows.append(row)
            thd = ca.mtimes(row, xd)
            Ed = b * thd
            vc = (Ed + xd) / 2
            nh = n / l_B
            w = ca.cross(nh, xd - Ed) / l_B          # no spin about the rod axis
            T = T + 0.5 * I_A * thd ** 2 + 2 * (0.5 * m_B * ca.dot(vc, vc) + 0.5 * I_perp * ca.dot(w, w))
            nn = n / ca.norm_2(n)
            swing.append(ca.sqrt(1 - ca.dot(nn, t) ** 2))
            elbow.append(ca.norm_2(ca.cross((E - A) / l_A, nn)))
        J = ca.vertcat(*rows)
        M_X = ca.hessian(T, xd)[0]
        MJ = ca.solve(J.T, M_X)
        M = ca.solve(J.T, MJ.T).T                    # J⁻ᵀ M_X J⁻¹ (M_X symmetric)
        quant = ca.vertcat(ca.mmin(ca.vertcat(*swing)), ca.mmin(ca.vertcat(*elbow)))
        return PoseExpressions(ca.vertcat(*theta), ca.vertcat(*reach), J, J, M, MJ, quant,
                               rows={"forearm_swing_cos": ca.vertcat(*swing), "elbow_cos": ca.vertcat(*elbow)})


#: The Delta model with the default limits (one instance, so its functions are built once).
DELTA = DeltaModel()


@dataclass(frozen=True)
class Delta(ContractDesign):
    """One Delta robot (see :mod:`hexa_sym.robots.delta.model` for the model).

    Parameters
    ----------
    r_B : float
        Radius of the circle of the actuated joints A_i [m].
    r_P : float
        Radius of the circle of the platform joints C_i [m].
    l_A : float
        Arm length [m].
    l_B : float
        Forearm (parallelogram rod) length [m].
    density : float
        Density of every body [kg/m^3] (aluminium by default).
    link_radius : float
        Radius of the arm and rod cylinders [m].
    platform_thickness : float
        Thickness of the platform disk [m].

    Raises
    ------
    InvalidDesignError
        A value that is not a finite number, or a design that breaks the existence rule (every length
        and mass property positive).
    """

    r_B: float
    r_P: float
    l_A: float
    l_B: float
    density: float = ALUMINIUM_DENSITY
    link_radius: float = PAPER_LINK_RADIUS
    platform_thickness: float = PAPER_PLATFORM_THICKNESS

    model = DELTA
    label = "Delta"
