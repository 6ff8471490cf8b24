"""What the design classes of contract robots share (the Gough–Stewart platform's, the Delta's): checked
numbers, the existence rule of the robot's model, arrays, mappings and ``name=value`` strings.

A design class is a frozen dataclass whose fields are its model's design variables then mass
properties, in user units, with the class attributes ``model`` (the :class:`~hexa_sym.robots.base.RobotModel`)
and ``label`` (the robot's name in messages). Mappings and strings accept ``theta_B`` for a field
``theta_B_deg``: angles are given in degrees under the paper's symbol.
"""
from __future__ import annotations

from dataclasses import fields

import numpy as np

from hexa_sym.errors import InvalidDesignError
from hexa_sym.robots.base import Parameter
from hexa_sym.robots.hexa.design import (ALUMINIUM_DENSITY, PAPER_LINK_RADIUS, PAPER_PLATFORM_THICKNESS,
                                         parse_assignments)
from hexa_sym.validators import as_finite_float


def paper_mass(links: str) -> tuple:
    """The mass properties of a robot built like the paper's Hexa (aluminium, 0.01 m link radius, 0.01 m
    platform disk), as the model's fixed :class:`~hexa_sym.robots.base.Parameter` rows; ``links`` names
    the cylinders the link radius is of (for the descriptions)."""
    return (Parameter("density", "kg/m^3", ALUMINIUM_DENSITY, ALUMINIUM_DENSITY, ALUMINIUM_DENSITY,
                      "density of every body"),
            Parameter("link_radius", "m", PAPER_LINK_RADIUS, PAPER_LINK_RADIUS, PAPER_LINK_RADIUS,
                      f"radius of the {links} cylinders"),
            Parameter("platform_thickness", "m", PAPER_PLATFORM_THICKNESS, PAPER_PLATFORM_THICKNESS,
                      PAPER_PLATFORM_THICKNESS, "thickness of the platform disk"))


def check_number(name: str, unit: str, value) -> float:
    """``value`` as a finite float, else :class:`InvalidDesignError` naming the parameter and its unit."""
    msg = {"boolean": lambda v: f"{name} must be a number in {unit}, got the boolean {v!r}",
           "number": lambda v: f"{name} must be a number in {unit}, got {v!r}",
           "finite": lambda v: f"{name} must be finite (in {unit}), got {v}"}
    return as_finite_float(value, lambda kind, v: InvalidDesignError(msg[kind](v)))


def _short(name: str) -> str:
    return name[:-4] if name.endswith("_deg") else name


class ContractDesign:
    """Mixin of a contract robot's design dataclass (see the module docstring)."""

    model = None
    label = ""

    def __post_init__(self) -> None:
        for par in self.model.parameters:
            object.__setattr__(self, par.name, check_number(par.name, par.unit, getattr(self, par.name)))
        self.model.check_params(self.params())

    def as_array(self) -> np.ndarray:
        """The design variables in user units, in the model's order, shape (n_vars,)."""
        return np.array([getattr(self, v.name) for v in self.model.variables])

    def mass_properties(self) -> dict:
        """The mass properties by name (density [kg/m^3], link radius and platform thickness [m])."""
        return {m.name: getattr(self, m.name) for m in self.model.mass}

    def params(self) -> np.ndarray:
        """The model parameter vector (angles in radians), shape (n_params,)."""
        return self.model.params(self.as_array(), **self.mass_properties())[0]

    @classmethod
    def from_array(cls, x, **mass):
        """From the design variables in user units (model order) and optional mass properties by name."""
        x = list(np.asarray(x, float).ravel()) if not isinstance(x, (list, tuple)) else list(x)
        names = [v.name for v in cls.model.variables]
        if len(x) != len(names):
            raise InvalidDesignError(f"a {cls.label} design array needs {len(names)} values "
                                     f"[{', '.join(names)}], got {len(x)}")
        return cls(*x, **mass)

    @classmethod
    def from_mapping(cls, values):
        """From parameter names (``theta_B`` for ``theta_B_deg``, in degrees; mass properties optional)."""
        known = {f.name for f in fields(cls)}
        kwargs = {}
        for key, val in values.items():
            name = key if key in known else (key + "_deg" if key + "_deg" in known else None)
            if name is None:
                expected = ", ".join(_short(v.name) for v in cls.model.variables)
                raise InvalidDesignError(f"unknown {cls.label} design parameter {key!r}; expected {expected} "
                                         f"(and optionally {', '.join(m.name for m in cls.model.mass)})")
            kwargs[name] = val
        missing = [_short(v.name) for v in cls.model.variables if v.name not in kwargs]
        if missing:
            raise InvalidDesignError(f"missing {cls.label} design parameter(s): " + ", ".join(missing))
        return cls(**kwargs)

    @classmethod
    def parse(cls, text: str):
        """Parse ``"name=value,..."`` (the command line's ``--design``; angles in degrees)."""
        return cls.from_mapping(parse_assignments(text))
