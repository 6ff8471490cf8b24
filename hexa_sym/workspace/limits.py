"""Size limits of workspace grids and orientation rules, checked before anything is allocated.

A grid beyond reason (a typo such as ``cells:2000``, or an orientation rule ``gauss:5000``) would
otherwise run for minutes (a Gauss rule of n nodes costs O(n³) to build: 7 s for n = 1000) or exhaust the
memory before it fails. Two limits, each raisable by an environment variable:

* :data:`DEFAULT_MAX_NODES_PER_AXIS` nodes per axis of a position grid and per factor of an orientation
  rule (cos tilt, azimuth, torsion), ``$HEXA_SYM_MAX_NODES_PER_AXIS``;
* :data:`DEFAULT_MAX_POSES` poses per grid (positions × orientations), ``$HEXA_SYM_MAX_POSES``.

A request beyond a limit raises :class:`~hexa_sym.errors.GridSizeError` naming the size, the limit and
the variable that raises it.
"""
from __future__ import annotations

import os

from hexa_sym.errors import GridSizeError, InvalidOptionError

__all__ = ["MAX_POSES_ENV", "MAX_NODES_ENV", "DEFAULT_MAX_POSES", "DEFAULT_MAX_NODES_PER_AXIS", "max_poses",
           "max_nodes_per_axis", "check_nodes", "check_poses"]

#: Environment variable raising (or lowering) the largest number of poses of a grid.
MAX_POSES_ENV = "HEXA_SYM_MAX_POSES"
#: Environment variable raising (or lowering) the largest number of nodes per axis.
MAX_NODES_ENV = "HEXA_SYM_MAX_NODES_PER_AXIS"
#: Default largest number of poses of a grid (10⁷ poses: 480 MB of poses, hours of evaluation per design).
DEFAULT_MAX_POSES = 10 ** 7
#: Default largest number of nodes per axis (200: a 3-D grid of 8·10⁶ poses; a Gauss rule built in 0.2 s).
DEFAULT_MAX_NODES_PER_AXIS = 200


def _limit(env: str, default: int) -> int:
    text = os.environ.get(env, "").strip()
    if not text:
        return default
    try:
        v = int(text.replace("_", ""))
    except ValueError:
        v = 0
    if v < 1:
        raise InvalidOptionError(f"${env}={text!r} is not a positive integer; set it to the limit you want "
                                 f"(default {default}) or unset it")
    return v


def max_poses() -> int:
    """The largest number of poses of a grid: ``$HEXA_SYM_MAX_POSES`` or :data:`DEFAULT_MAX_POSES`."""
    return _limit(MAX_POSES_ENV, DEFAULT_MAX_POSES)


def max_nodes_per_axis() -> int:
    """The largest number of nodes per axis: ``$HEXA_SYM_MAX_NODES_PER_AXIS`` or the default (200)."""
    return _limit(MAX_NODES_ENV, DEFAULT_MAX_NODES_PER_AXIS)


def check_nodes(what: str, n: int) -> None:
    """Raise :class:`GridSizeError` if ``n`` nodes on one axis (``what`` names it) exceed the limit."""
    lim = max_nodes_per_axis()
    if n > lim:
        raise GridSizeError(f"{what} asks for {n} nodes per axis, more than the limit of {lim}; choose fewer "
                            f"nodes, or raise the limit with the environment variable {MAX_NODES_ENV}={n}")


def check_poses(what: str, n: int) -> None:
    """Raise :class:`GridSizeError` if a grid of ``n`` poses (``what`` names it) exceeds the limit."""
    lim = max_poses()
    if n > lim:
        raise GridSizeError(f"{what} has {n:,} poses, more than the limit of {lim:,}; choose a coarser grid or "
                            f"orientation rule, or raise the limit with the environment variable "
                            f"{MAX_POSES_ENV}={n}")
