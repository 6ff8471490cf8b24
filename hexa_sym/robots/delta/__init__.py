"""Clavel's Delta robot: contract model (:data:`~hexa_sym.robots.delta.model.DELTA`) and design
(:class:`~hexa_sym.robots.delta.model.Delta`)."""
from hexa_sym.robots.delta.model import DELTA, Delta, DeltaLimits, DeltaModel

__all__ = ["DELTA", "Delta", "DeltaLimits", "DeltaModel"]
