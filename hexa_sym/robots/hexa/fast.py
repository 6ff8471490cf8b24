"""The Hexa's offers to the generic layers: its hand-tuned evaluator and its constraint modes.

The registry entry (:data:`hexa_sym.robots.ROBOTS`) names these factories; the indices, the problems
and the CLI use them because the entry offers them, never by the robot's name:

- :func:`fast_evaluator`, the hand-tuned compiled evaluator (:class:`hexa_sym.compiled.evaluator.Evaluator`,
  the C of ``codegen/hexa_batch.c`` and the condition kernels), which has the interface of the generic
  :class:`hexa_sym.compiled.generic.RobotEvaluator` and is bitwise what the studies and Table 2 use;
- :func:`constraint_set`, the constraint modes ``"paper"`` and ``"realistic"`` of
  :mod:`hexa_sym.indices.constraints` (with their :class:`~hexa_sym.indices.constraints.ConstraintLimits`).
"""
from __future__ import annotations


def fast_evaluator(model, backend: str = "compiled"):
    """The Hexa's hand-tuned evaluator for ``model`` (a :class:`~hexa_sym.robots.hexa.contract.HexaModel`,
    whose ``options`` select the model options), shared per (options, backend)."""
    from hexa_sym.compiled.evaluator import get_evaluator
    return get_evaluator(model.options, backend)


def constraint_set():
    """The Hexa's constraint modes (:class:`hexa_sym.indices.constraints.HexaConstraints`)."""
    from hexa_sym.indices.constraints import HexaConstraints
    return HexaConstraints()
