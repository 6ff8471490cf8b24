"""``HexaProblem``: :class:`~hexa_sym.problems.robot_problem.RobotProblem` for the Hexa, with the Hexa's
former signature (kept for compatibility; pickled 0.2 run checkpoints name this class).

Variables x = [r_B, r_P, theta_P_deg, l1, l2] within the paper's bounds; constraints of the Hexa's modes
(:mod:`hexa_sym.robots.hexa.constraints`); the compiled assembly (``hexa_eval_problem``) through the
Hexa's fast evaluator.
"""
from __future__ import annotations

from hexa_sym.problems.robot_problem import ASSEMBLIES, RobotProblem

__all__ = ["HexaProblem", "ASSEMBLIES"]


class HexaProblem(RobotProblem):
    """Maximise (η_J, η_M) of the Hexa over [r_B, r_P, θ_P (deg), l1, l2] (:class:`RobotProblem` of "hexa").

    Parameters
    ----------
    grid, backend, n_threads, xl, xu, executor, chunk_size, assembly : as :class:`RobotProblem`
    mode : {"paper", "realistic"} constraint mode (:mod:`hexa_sym.robots.hexa.constraints`)
    limits : ConstraintLimits, optional
    options : model options (dict or ModelOptions)
    """

    def __init__(self, grid="paper", mode="paper", limits=None, options=None, backend: str = "compiled",
                 n_threads: int = 1, xl=None, xu=None, executor=None, chunk_size: int | None = None,
                 assembly: str = "compiled"):
        super().__init__("hexa", grid=grid, backend=backend, n_threads=n_threads, xl=xl, xu=xu, executor=executor,
                         chunk_size=chunk_size, mode=mode, limits=limits, options=options, assembly=assembly)

    def __setstate__(self, state):
        state.setdefault("robot", "hexa")       # a checkpoint of hexa_sym 0.2 (before the one problem class)
        super().__setstate__(state)
