"""Pose arrays: validation and conversion."""
from __future__ import annotations

import numpy as np

from hexa_sym.errors import InvalidPoseError, PoseOutsideDomainError

#: A pose whose legs all reach is singular (indices NaN, not counted as reached) when 1/k_J or 1/k_M is
#: below this, or not finite. Why 1e-6: there the rounding of the matrices' entries moves 1/k by
#: ~eps·k ≈ 2e-10 relative (the compiled kernels and numpy's SVD add no more), so every backend flags
#: the same poses, except within rounding of the threshold; 1e-6 is five orders of
#: magnitude below the paper's floors (1/k_J ≥ 0.2, 1/k_M ≥ 0.04), so no design the paper's
#: constraints admit has such a pose; and a conditioning of 1e-6 means that some joint rate is a
#: million times the Cartesian rate producing it (no controllable motion).
SINGULAR_INV_K = 1e-6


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


def check_pose_domain(poses: np.ndarray, side=1) -> np.ndarray:
    """Refuse poses outside a robot's domain: the platform centre on the base plane or on the wrong side.

    One rule for every robot, from the contract's :attr:`~hexa_sym.robots.base.RobotModel.domain_side`:
    side +1 (the Hexa, the Gough–Stewart platform) needs the platform centre above the base plane, z > 0;
    side −1 (a robot hanging below its base, such as the Delta) needs it below, z < 0. On the plane or on
    the other side the inverse kinematics may still have formal solutions (the Hexa's θ = −198° at
    z = −0.3 m, a mirrored Gough–Stewart leg) that describe no real robot.

    Parameters
    ----------
    poses : (N, 6) [x, y, z (m), rx, ry, rz (rad)], as returned by :func:`as_poses`
    side : {+1, −1} or RobotModel
        The side of the base plane the platform must be on, or a model (its ``domain_side`` and its
        ``name``, for the message).

    Returns
    -------
    poses, unchanged

    Raises
    ------
    PoseOutsideDomainError
        naming the offending poses, the robot and its side.
    """
    who = f"the {side.name} model" if hasattr(side, "domain_side") else "the model"
    side = getattr(side, "domain_side", side)
    if side not in (1, -1):
        raise ValueError(f"domain side must be +1 (above the base plane) or -1 (below it), got {side!r}")
    z = poses[:, 2]
    bad = ~(z > 0.0) if side == 1 else ~(z < 0.0)
    if bad.any():
        idx = np.flatnonzero(bad)
        where, need, rel = ("below", "above", ">") if side == 1 else ("above", "below", "<")
        raise PoseOutsideDomainError(
            f"pose(s) {idx[:10].tolist()} have z = {z[idx[0]]:g} m, at or {where} the base plane: {who} needs "
            f"the platform {need} the base, z {rel} 0 m; give poses with z {rel} 0")
    return poses


def nonsingular(inv_kJ, inv_kM) -> np.ndarray:
    """True where both local indices are finite and at least :data:`SINGULAR_INV_K` (elementwise)."""
    with np.errstate(invalid="ignore"):
        return (np.isfinite(inv_kJ) & np.isfinite(inv_kM) & (inv_kJ >= SINGULAR_INV_K)
                & (inv_kM >= SINGULAR_INV_K))
