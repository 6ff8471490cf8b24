"""The problem suite for optimiser research: named, documented, vectorised pymoo problems.

``NAMES`` lists the problems and ``get(name)`` builds one. Every problem maximises (η_J, η_M) (pymoo
minimises [−η_J, −η_M]) under inequality constraints ``G <= 0``, evaluates a whole population in one
call, and carries ``name``, ``robot``, ``description``, ``var_names``, ``constraint_names``, ``grid``
and ``ref_point`` (the hypervolume reference point in minimised objectives). Its reference front is
:func:`hexa_sym.reference_front` with ``problem=name``.

``"hexa-paper"``
    The Hexa in the paper's constraint mode on the paper grid (:class:`hexa_sym.problems.hexa_problem.HexaProblem`).
``"hexa-realistic"``
    The Hexa in the realistic constraint mode (all 15 rod pairs, joint spacing) on the paper grid.
``"gough-stewart"``
    The 6-UPS Gough–Stewart platform (:mod:`hexa_sym.robots.gough_stewart.model`) on the same task, the
    Hexa's workspace cube on the paper grid, within its surveyed bounds, with the floors 1/k_J >= 0.2
    and 1/k_M >= 0.025 (the value that plays the role of the Hexa's 0.04; see the robot's docs).
``"delta"``
    Clavel's Delta robot (:mod:`hexa_sym.robots.delta.model`) on its task, the Hexa's cube mirrored below
    the base (grid ``"paper@z=-0.3"``), forearm swing <= 40°, elbow within 70° of square, 1/k_J >= 0.2
    and 1/k_M >= 0.6 (see the robot's docs).
``"hexa-6d"``, ``"gough-stewart-6d"``
    The same two robots on the 6-D task workspace (the cube with tilt <= 10° and torsion ±15°), listed
    when the installed :func:`hexa_sym.make_grid` knows the task grid ``"hexa-6d"``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexa_sym.errors import InvalidOptionError

__all__ = ["NAMES", "ProblemSpec", "PROBLEMS", "get", "spec", "run_settings"]


@dataclass(frozen=True)
class ProblemSpec:
    """One named problem.

    Attributes
    ----------
    name : suite name (``get(name)``, ``--problem``)
    robot : registry name of the robot (:data:`hexa_sym.robots.ROBOTS`)
    grid : workspace grid spec (:func:`hexa_sym.make_grid`)
    mode : the Hexa's constraint mode ("paper" or "realistic"); None for another robot
    ref_point : (2,) hypervolume reference point in minimised objectives (−η_J, −η_M)
    description : one paragraph for docs and ``--help``
    """

    name: str
    robot: str
    grid: str
    mode: str | None
    ref_point: tuple[float, float]
    description: str


#: Hexa reference point of every Hexa problem (:data:`hexa_sym.optim.runs.runner.REF_POINT`'s value).
_HEXA_REF = (-0.40, -0.060)
#: Gough–Stewart reference point: just worse than the nadir of its optimised fronts (η_J 0.30, η_M 0.030),
#: as the Hexa's is (see studies/robot_comparison/README.md).
_GS_REF = (-0.30, -0.030)
#: Delta reference point, likewise just worse than the nadir of its optimised fronts (docs/robots/delta.md).
_DELTA_REF = (-0.60, -0.80)


def _specs() -> dict[str, ProblemSpec]:
    out = {
        "hexa-paper": ProblemSpec("hexa-paper", "hexa", "paper", "paper", _HEXA_REF,
                                  "The Hexa, paper constraint mode (rod clearance without the three pairs "
                                  "that coincide at theta_P = 120 deg), paper grid."),
        "hexa-realistic": ProblemSpec("hexa-realistic", "hexa", "paper", "realistic", _HEXA_REF,
                                      "The Hexa, realistic constraint mode (all 15 rod pairs, joint spacing "
                                      ">= 0.03 m), paper grid."),
        "gough-stewart": ProblemSpec("gough-stewart", "gough-stewart", "paper", None, _GS_REF,
                                     "The 6-UPS Gough-Stewart platform on the Hexa's task (paper grid), "
                                     "joint angles <= 45 deg, legs 2 link radii apart, 1/k_J >= 0.2, "
                                     "1/k_M >= 0.025."),
        "delta": ProblemSpec("delta", "delta", "paper@z=-0.3", None, _DELTA_REF,
                             "Clavel's Delta robot on the Hexa's cube mirrored below the base (paper@z=-0.3), "
                             "forearm swing <= 40 deg, elbow within 70 deg of square, 1/k_J >= 0.2, "
                             "1/k_M >= 0.6."),
    }
    from hexa_sym.workspace import make_grid
    try:
        make_grid("hexa-6d")
    except (InvalidOptionError, ValueError, TypeError):
        return out
    out["hexa-6d"] = ProblemSpec("hexa-6d", "hexa", "hexa-6d", "paper", _HEXA_REF,
                                 "hexa-paper on the 6-D task workspace: tilt <= 10 deg, torsion +-15 deg.")
    out["gough-stewart-6d"] = ProblemSpec("gough-stewart-6d", "gough-stewart", "hexa-6d", None, _GS_REF,
                                          "gough-stewart on the 6-D task workspace: tilt <= 10 deg, "
                                          "torsion +-15 deg.")
    return out


PROBLEMS: dict[str, ProblemSpec] = _specs()
NAMES: tuple[str, ...] = tuple(PROBLEMS)


def spec(name: str) -> ProblemSpec:
    """The :class:`ProblemSpec` of ``name``; an unknown name is an InvalidOptionError listing :data:`NAMES`."""
    if not isinstance(name, str) or name not in PROBLEMS:
        raise InvalidOptionError(f"unknown problem {name!r}; choose one of {', '.join(NAMES)}")
    return PROBLEMS[name]


def get(name: str, *, grid=None, backend: str = "compiled", n_threads: int = 1, executor=None,
        chunk_size: int | None = None):
    """Build the named problem.

    Parameters
    ----------
    name : one of :data:`NAMES`
    grid : optional grid spec overriding the problem's own (e.g. a finer quadrature of the same task)
    backend : {"compiled", "casadi"}
    n_threads : threads of the Hexa's compiled evaluator
    executor : distributed.Client, optional
        Evaluate every population on its Dask workers, whatever the robot (docs/distributed.md).
    chunk_size : int, optional
        Designs per Dask task (default: two chunks per worker thread).

    Returns
    -------
    pymoo.core.problem.Problem
        :class:`~hexa_sym.problems.hexa_problem.HexaProblem` or :class:`~hexa_sym.problems.robot_problem.RobotProblem`,
        with the attributes listed in the module docstring.
    """
    s = spec(name)
    g = s.grid if grid is None else grid
    from hexa_sym.problems.robot_problem import RobotProblem
    problem = RobotProblem(s.robot, grid=g, backend=backend, n_threads=n_threads, executor=executor,
                           chunk_size=chunk_size, mode=s.mode)
    problem.name = s.name
    problem.description = s.description
    problem.ref_point = np.array(s.ref_point)
    return problem


def run_settings(name: str, grid=None, mode=None) -> tuple:
    """(grid, mode) of an optimiser run on problem ``name``: the problem's grid unless ``grid`` is given,
    and its constraint mode (None for another robot than the Hexa).

    Raises
    ------
    InvalidOptionError
        an unknown name; a ``mode`` that contradicts the problem's.
    """
    s = spec(name)
    if mode is not None and mode != s.mode and not (mode == "paper" and s.mode is None):
        raise InvalidOptionError(f"problem {name!r} sets its constraints (mode {s.mode!r}); do not give "
                                 f"mode={mode!r} with it")
    return (s.grid if grid is None else grid), s.mode
