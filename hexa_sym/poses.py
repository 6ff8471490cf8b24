"""Pose arrays: validation and conversion."""
from __future__ import annotations

import numpy as np

from .errors import InvalidPoseError


def as_poses(poses) -> np.ndarray:
    """Validate poses as an (N, 6) float array [x, y, z (m), rx, ry, rz (rad)].

    A single pose of shape (6,) is accepted and returned as (1, 6).
    """
    if np.asarray(poses).dtype == bool:
        raise InvalidPoseError("poses must be numbers, got booleans; give an (N, 6) array of x, y, z [m], rx, ry, "
                               "rz [rad]")
    try:
        a = np.asarray(poses, dtype=float)
    except (TypeError, ValueError):
        raise InvalidPoseError("poses must be numbers: an (N, 6) array of x, y, z [m], rx, ry, rz [rad]") from None
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 6:
        raise InvalidPoseError(
            f"poses must have shape (N, 6) [x, y, z, rx, ry, rz] (metres, radians); got shape {np.shape(poses)}")
    if a.shape[0] == 0:
        raise InvalidPoseError("poses is empty: give at least one pose")
    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        raise InvalidPoseError(f"pose(s) {np.flatnonzero(bad)[:10].tolist()} contain NaN or infinite values")
    return a
