"""Robots as plug-ins: the robot contract (:mod:`.base`) and the robots that implement it.

:data:`ROBOTS` is the one registry of robot names: every ``robot=`` argument of the package (indices,
constraints, problems, the CLI's ``--robot``) is checked against it by :func:`get_robot`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from hexa_sym.robots.base import MIRROR_Y, ExistenceRule, Parameter, PoseExpressions, PoseQuantity, RobotModel, Symmetry
from hexa_sym.robots.delta.model import DELTA, Delta, DeltaModel
from hexa_sym.robots.gough_stewart.model import GOUGH_STEWART, GoughStewart, GoughStewartLimits, GoughStewartModel
from hexa_sym.robots.hexa.contract import HexaModel, hexa_model


@dataclass(frozen=True)
class RobotEntry:
    """One registered robot.

    Attributes
    ----------
    name : registry name (the ``robot=`` / ``--robot`` value)
    design : the design class (``Design``, ``GoughStewart`` or ``Delta``); ``design.parse(text)`` reads a design string
    model : ``model(options=None) -> RobotModel``, the robot's contract model
    example : a design string of a design that reaches its task grid (``model().task_grid``; the C bundle's
        example)
    hand_tuned : True for the Hexa, whose indices go through its own hand-tuned evaluator
    """

    name: str
    design: type
    model: Callable[..., RobotModel]
    example: str
    hand_tuned: bool = False


def _hexa_design():
    from hexa_sym.robots.hexa.design import Design
    return Design


ROBOTS: dict[str, RobotEntry] = {
    "hexa": RobotEntry("hexa", _hexa_design(), hexa_model, "r_B=0.1912,r_P=0.1498,theta_P=119.9891,l1=0.25,l2=0.4162",
                       hand_tuned=True),
    "gough-stewart": RobotEntry("gough-stewart", GoughStewart, lambda options=None: GOUGH_STEWART,
                                "r_B=0.27,r_P=0.28,theta_B=85,theta_P=12,l_min=0.26,l_max=0.44"),
    "delta": RobotEntry("delta", Delta, lambda options=None: DELTA, "r_B=0.2,r_P=0.1,l_A=0.3,l_B=0.45"),
}


def get_robot(name: str) -> RobotEntry:
    """The registry entry of ``name``.

    Raises
    ------
    InvalidOptionError
        (a ``ValueError``) listing the valid names when ``name`` is not registered.
    """
    from hexa_sym.errors import InvalidOptionError
    if not isinstance(name, str) or name not in ROBOTS:
        raise InvalidOptionError(f"unknown robot {name!r}; choose one of {', '.join(ROBOTS)}")
    return ROBOTS[name]


def robot_of(design) -> str | None:
    """Registry name of a design object (or of a list of them, all of one robot), else None."""
    items = design if isinstance(design, (list, tuple)) and design else [design]
    for entry in ROBOTS.values():
        if all(isinstance(d, entry.design) for d in items):
            return entry.name
    return None


__all__ = ["ROBOTS", "RobotEntry", "get_robot", "robot_of", "RobotModel", "Parameter", "ExistenceRule",
           "Symmetry", "PoseQuantity", "PoseExpressions", "MIRROR_Y", "GOUGH_STEWART", "GoughStewart",
           "GoughStewartModel", "GoughStewartLimits", "HexaModel", "hexa_model", "DELTA", "Delta", "DeltaModel"]
