"""Robots as plug-ins: the robot contract (:mod:`.base`) and the robots that implement it."""
from .base import MIRROR_Y, ExistenceRule, Parameter, PoseExpressions, PoseQuantity, RobotModel, Symmetry
from .gough_stewart import GOUGH_STEWART, GoughStewart, GoughStewartLimits, GoughStewartModel
from .hexa import HexaModel, hexa_model

__all__ = ["RobotModel", "Parameter", "ExistenceRule", "Symmetry", "PoseQuantity", "PoseExpressions",
           "MIRROR_Y", "GOUGH_STEWART", "GoughStewart", "GoughStewartModel", "GoughStewartLimits",
           "HexaModel", "hexa_model"]
