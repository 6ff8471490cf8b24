"""The Hexa design vector, its validation, derived geometry and mass properties.

Derivations: docs/robots/hexa.md#geometry and docs/robots/hexa.md#mass-model.

A design is γ = [r_B, r_P, θ_P, l1, l2] (metres, θ_P in degrees as the paper tabulates it) plus the
mass model (density, link radius, platform thickness; the paper's aluminium values by default).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, fields
from typing import Iterable, Mapping

import numpy as np

from hexa_sym.errors import InvalidDesignError
from hexa_sym.validators import as_finite_float

#: Names of the five structural design variables, in the order used by every array in hexa_sym.
DESIGN_VARIABLES: tuple[str, ...] = ("r_B", "r_P", "theta_P_deg", "l1", "l2")

#: Order of the numeric parameter vector fed to the symbolic / compiled functions (θ_P in radians).
PARAM_NAMES: tuple[str, ...] = (
    "r_B", "r_P", "theta_P", "l1", "l2", "density", "link_radius", "platform_thickness",
)
N_PARAMS = len(PARAM_NAMES)

#: Paper's bounds (docs/robots/hexa.md#constraints, eq. 65): lower and upper limit per design variable.
BOUNDS_LOWER = np.array([0.15, 0.10, 20.0, 0.15, 0.20])
BOUNDS_UPPER = np.array([0.30, 0.15, 120.0, 0.25, 0.45])

ALUMINIUM_DENSITY = 2700.0  # kg/m^3
PAPER_LINK_RADIUS = 0.01  # m
PAPER_PLATFORM_THICKNESS = 0.01  # m

_ALIASES = {"theta_p": "theta_P_deg", "theta_p_deg": "theta_P_deg", "r_b": "r_B", "r_p": "r_P",
            "rb": "r_B", "rp": "r_P", "thetap": "theta_P_deg"}


#: What each numeric design parameter is, and its unit, for the messages of :class:`Design` and of the
#: existence rules of the Hexa's contract (:meth:`hexa_sym.robots.hexa.contract.HexaModel.existence_rules`).
QUANTITIES: dict[str, tuple[str, str]] = {
    "r_B": ("a positive length (base radius)", "m"),
    "r_P": ("a positive length (platform radius)", "m"),
    "l1": ("a positive length (arm)", "m"),
    "l2": ("a positive length (rod)", "m"),
    "link_radius": ("a positive length (link radius)", "m"),
    "platform_thickness": ("a positive length (platform thickness)", "m"),
    "density": ("a positive density", "kg/m³"),
    "theta_P": ("an angle strictly between 0 and 180", "degrees"),
}


def _number(name: str, value) -> float:
    """``value`` as a finite float, refusing booleans, non-numbers, NaN and ±inf (message names ``name``)."""
    what, unit = QUANTITIES[name]
    msg = {"boolean": lambda v: f"{name} [{unit}] must be {what}, got the boolean {v!r}; give a number",
           "number": lambda v: f"{name} [{unit}] must be {what}, got {v!r}; give a number",
           "finite": lambda v: f"{name} [{unit}] must be {what} (finite), got {v}; give a finite number"}
    return as_finite_float(value, lambda kind, v: InvalidDesignError(msg[kind](v)))


def _contract():
    """The Hexa's robot contract (:class:`hexa_sym.robots.hexa.contract.HexaModel`), home of its existence rule."""
    from hexa_sym.robots.hexa.contract import hexa_model   # here: the contract is built on this module's constants
    return hexa_model()


@dataclass(frozen=True)
class Design:
    """One Hexa structure.

    Parameters
    ----------
    r_B, r_P : float
        Base and platform radius [m].
    theta_P_deg : float
        Angular spacing of a joint pair on the platform [deg], in (0, 180).
    l1, l2 : float
        Arm and rod length [m].
    density : float
        Material density of every body [kg/m^3] (aluminium by default).
    link_radius : float
        Radius of the solid cylinders modelling arms and rods [m].
    platform_thickness : float
        Thickness of the solid disk modelling the platform [m].

    Raises
    ------
    InvalidDesignError
        (a ``ValueError``) naming the offending parameter when a length is not positive and finite,
        θ_P is outside (0°, 180°), or r_P·sin(θ_P/2) > r_B so that θ_B does not exist.
    """

    r_B: float
    r_P: float
    theta_P_deg: float
    l1: float
    l2: float
    density: float = ALUMINIUM_DENSITY
    link_radius: float = PAPER_LINK_RADIUS
    platform_thickness: float = PAPER_PLATFORM_THICKNESS

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _number("theta_P" if f.name == "theta_P_deg" else f.name,
                                                     getattr(self, f.name)))
        _contract().check_params(self.params())       # raises quoting the broken existence rule

    # ------------------------------------------------------------------ derived geometry
    @property
    def theta_P(self) -> float:
        """θ_P in radians."""
        return math.radians(self.theta_P_deg)

    @property
    def theta_B(self) -> float:
        """θ_B in radians, from equal chords on base and platform (docs/robots/hexa.md#geometry, eq. 2)."""
        return 2.0 * math.asin(min(1.0, self.r_P * math.sin(self.theta_P / 2.0) / self.r_B))

    @property
    def theta_B_deg(self) -> float:
        return math.degrees(self.theta_B)

    # ------------------------------------------- mass properties (docs/robots/hexa.md#mass-model)
    @property
    def platform_mass(self) -> float:
        return self.density * math.pi * self.r_P ** 2 * self.platform_thickness

    @property
    def platform_inertia_body(self) -> np.ndarray:
        """Inertia of the platform disk about its centre in its own frame [kg m^2], (3, 3)."""
        m, r, t = self.platform_mass, self.r_P, self.platform_thickness
        a = m * (3 * r ** 2 + t ** 2) / 12.0
        return np.diag([a, a, m * r ** 2 / 2.0])

    @property
    def arm_mass(self) -> float:
        return self.density * math.pi * self.link_radius ** 2 * self.l1

    @property
    def arm_inertia_about_axis(self) -> float:
        """IM of eq. 32: arm inertia about the motor axis [kg m^2]."""
        m, r, l = self.arm_mass, self.link_radius, self.l1
        return m * (3 * r ** 2 + l ** 2) / 12.0 + m * l ** 2 / 4.0

    @property
    def rod_mass(self) -> float:
        return self.density * math.pi * self.link_radius ** 2 * self.l2

    @property
    def rod_inertia(self) -> tuple[float, float]:
        """(I_perp, I_axial) of a rod about its centre [kg m^2]."""
        m, r, l = self.rod_mass, self.link_radius, self.l2
        return m * (3 * r ** 2 + l ** 2) / 12.0, m * r ** 2 / 2.0

    # ------------------------------------------------------------------ conversions
    def as_array(self) -> np.ndarray:
        """The five design variables [r_B, r_P, theta_P_deg, l1, l2], shape (5,)."""
        return np.array([self.r_B, self.r_P, self.theta_P_deg, self.l1, self.l2])

    def params(self) -> np.ndarray:
        """Parameter vector of the symbolic functions (order :data:`PARAM_NAMES`, θ_P in rad), (8,)."""
        return np.array([self.r_B, self.r_P, self.theta_P, self.l1, self.l2,
                         self.density, self.link_radius, self.platform_thickness])

    def replace(self, **changes) -> "Design":
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return Design(**values)

    @classmethod
    def from_array(cls, x: Iterable[float], **mass) -> "Design":
        x = list(x)
        if len(x) != 5:
            raise InvalidDesignError(
                f"a design array needs 5 values [r_B, r_P, theta_P_deg, l1, l2], got {len(x)}")
        return cls(*x, **mass)

    @classmethod
    def from_mapping(cls, values: Mapping[str, float]) -> "Design":
        known = {f.name for f in fields(cls)}
        kwargs = {}
        given_as: dict[str, str] = {}
        for key, val in values.items():
            name = key if key in known else _ALIASES.get(str(key).lower(), key)
            if name not in known:
                raise InvalidDesignError(
                    f"unknown design parameter {key!r}; expected r_B, r_P, theta_P, l1, l2 "
                    f"(and optionally density, link_radius, platform_thickness)")
            if name in kwargs:
                raise InvalidDesignError(f"design parameter {given_as[name]} is given twice (also as {key}); "
                                         "give each parameter once")
            kwargs[name] = val
            given_as[name] = key
        missing = [n for n in DESIGN_VARIABLES if n not in kwargs]
        if missing:
            raise InvalidDesignError("missing design parameter(s): " + ", ".join(
                "theta_P" if m == "theta_P_deg" else m for m in missing))
        return cls(**kwargs)

    @classmethod
    def parse(cls, text: str) -> "Design":
        """Parse ``"r_B=0.19,r_P=0.15,theta_P=120,l1=0.25,l2=0.42"`` (θ_P in degrees)."""
        return cls.from_mapping(parse_assignments(text))

    @staticmethod
    def params_array(designs) -> tuple[np.ndarray, np.ndarray]:
        """(params (n, 8), valid (n,)) of designs (:func:`design_params_array`), the rows the indices use."""
        return design_params_array(designs)


def parse_assignments(text: str) -> dict[str, float]:
    """``"name=value,name=value"`` (``,`` or ``;`` separated) -> {name: float}; the design-string syntax
    of every robot. Raises :class:`InvalidDesignError` on an item without ``=``, a name given twice or a
    non-numeric value."""
    values: dict[str, float] = {}
    for item in filter(None, (s.strip() for s in re.split(r"[,;]", text))):
        if "=" not in item:
            raise InvalidDesignError(f"design item {item!r} is not of the form name=value; e.g. r_B=0.19")
        key, val = (s.strip() for s in item.split("=", 1))
        if key in values:
            raise InvalidDesignError(f"design parameter {key} is given twice; give each parameter once")
        try:
            values[key] = float(val)
        except ValueError:
            raise InvalidDesignError(f"design parameter {key} has a non-numeric value {val!r}; give a "
                                     "number") from None
    return values


def design_params_array(designs, **mass) -> tuple[np.ndarray, np.ndarray]:
    """Turn designs into a parameter matrix.

    Parameters
    ----------
    designs : Design, sequence of Design, or array_like (n, 5) of [r_B, r_P, theta_P_deg, l1, l2]

    Returns
    -------
    params : ndarray (n, 8)
        Rows of :data:`PARAM_NAMES` (NaN rows where a design is invalid).
    valid : ndarray (n,) of bool
        False where an array row does not describe a valid design.
    """
    if isinstance(designs, Design):
        return designs.params()[None, :], np.array([True])
    if isinstance(designs, (list, tuple)) and designs and all(isinstance(d, Design) for d in designs):
        return np.array([d.params() for d in designs]), np.ones(len(designs), bool)
    raw = np.asarray(designs)
    if raw.dtype == bool:
        raise InvalidDesignError("designs must be numbers [r_B, r_P, theta_P_deg, l1, l2], got an array of "
                                 "booleans")
    try:
        X = np.asarray(designs, dtype=float)
    except (TypeError, ValueError):
        raise InvalidDesignError("designs must be a Design, a list of Designs or an (n, 5) array of numbers "
                                 "[r_B, r_P, theta_P_deg, l1, l2]") from None
    if X.ndim == 1:
        X = X[None, :]
    if X.ndim != 2 or X.shape[1] != 5:
        raise InvalidDesignError(
            f"designs must be a Design, a list of Designs or an (n, 5) array [r_B, r_P, theta_P_deg, l1, l2]; "
            f"got an array of shape {X.shape}")
    Design(0.2, 0.1, 90.0, 0.2, 0.3, **mass)    # validates the mass model once, raising if bad
    hexa = _contract()
    P = hexa.params(X, **mass)
    valid = hexa.params_valid(P)                # the rule of Design, vectorised (thousands of rows per call)
    P[~valid] = np.nan
    return P, valid
