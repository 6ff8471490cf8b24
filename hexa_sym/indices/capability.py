"""Orientation capability of a design: the largest tilt and torsion it reaches at each position.

A pose is *admissible* when it meets every constraint of the robot's constraint set
(:mod:`hexa_sym.indices.constraints`) on its own: the design exists, the pose is reachable and not
singular, 1/κ_J and 1/κ_M are above their floors, the joint angle limits hold and the links keep their
clearance (of the mode). :func:`pose_constraints` gives the normalised constraint values of every pose of
any robot by the same rule the optimisers use for a whole grid (the scans and maps below default to the
Hexa's paper workspace).

Largest tilt
    At a position p, θ*(p) is the largest tilt θ such that every tilt up to θ is admissible in every
    azimuth: the azimuths are sampled densely (``n_azimuth``, default 36, every 10°) at torsion 0. The
    tilt is scanned on a ladder of ``step_deg`` and the first failing step is bisected (``n_bisect``
    halvings, ~0.01° for the defaults), which assumes at most one crossing inside one step.
Largest torsion range
    σ*(p) is the largest σ such that the level platform turned by every torsion in [−σ, σ] is
    admissible (the same ladder and bisection, checking +σ and −σ). It is given at every position.

Both are NaN where the level pose itself is not admissible, and capped at ``tilt_max_deg`` /
``torsion_max_deg``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexa_sym.errors import InvalidOptionError
from hexa_sym.indices import GlobalIndices, design_array, design_rows, entry_model, evaluator, resolve_robot
from hexa_sym.indices.constraints import constraint_set
from hexa_sym.robots import get_robot
from hexa_sym.workspace.orientation import orientation_poses
from hexa_sym.robots.hexa.paper import WORKSPACE_CENTRE, WORKSPACE_HALF_SIDE


def pose_constraints(design, poses, *, mode: str = "paper", limits=None,
                     options=None, backend: str = "compiled", robot: str | None = None) -> np.ndarray:
    """Normalised constraint values of one design at every pose, as if each pose were a grid of its own.

    Parameters
    ----------
    design : a design object, or array_like of ``robot``'s variables (the Hexa: (5,) [r_B, r_P,
        theta_P_deg, l1, l2])
    poses : (N, 6) [x, y, z (m), rx, ry, rz (rad)]
    mode, limits : the robot's constraint mode and limits (the Hexa's by default)
    robot : registry name, optional (a design object names its own; arrays default to "hexa")

    Returns
    -------
    G : (N, k) ≤ 0 where satisfied, the columns of the robot's constraint set for ``mode``
    """
    entry = get_robot(resolve_robot(design, robot))
    model = entry_model(entry, options)
    P, valid = design_rows(design, model, entry)
    if len(P) != 1:
        raise InvalidOptionError(f"pose_constraints takes one design, got {len(P)}")
    cs = constraint_set(entry)
    cs.check(mode, limits if entry.constraints is None else None, entry.name)
    ev = evaluator(entry, model, backend)
    pq = ev.pose_quantities(P, np.asarray(poses, float).reshape(-1, 6))
    per_pose = {k: np.asarray(v).reshape(-1, 1) for k, v in pq.items()}       # N one-pose grids
    n = len(per_pose["reachable"])
    ix = GlobalIndices(**ev.reduce(per_pose, np.ones(1)), valid=np.repeat(valid, n), grid="pose", robot=entry.name)
    X = np.repeat(design_array(design, entry, len(model.variables)), n, axis=0)
    return cs.matrix(model, ix, X, np.repeat(P, n, axis=0), mode, limits)


def design_x(design) -> np.ndarray:
    """The design variables of a design object, or a vector of them, (n_vars,) (kept for compatibility)."""
    return design.as_array() if hasattr(design, "as_array") else np.asarray(design, float).ravel()


def _largest(check, M: int, step: float, top: float, n_bisect: int) -> np.ndarray:
    """Per position the largest v ≤ top such that check passes on the ladder 0, step, 2·step, … up to v,
    refined by bisection inside the first failing step.

    ``check(values (m,), idx (m,))`` → (m,) bool for the positions ``idx`` at the values.
    """
    every = np.arange(M)
    ok0 = check(np.zeros(M), every)
    lo = np.zeros(M)
    hi = np.full(M, np.nan)
    alive = ok0.copy()
    for v in np.minimum(np.arange(1, int(np.ceil(top / step)) + 1) * step, top):
        idx = np.flatnonzero(alive)
        if idx.size == 0:
            break
        ok = check(np.full(idx.size, v), idx)
        hi[idx[~ok]] = v
        lo[idx[ok]] = v
        alive[idx[~ok]] = False
    idx = np.flatnonzero(np.isfinite(hi))
    a, b = lo[idx], hi[idx]
    for _ in range(n_bisect if idx.size else 0):
        mid = (a + b) / 2
        ok = check(mid, idx)
        a, b = np.where(ok, mid, a), np.where(ok, b, mid)
    lo[idx] = a
    return np.where(ok0, lo, np.nan)


@dataclass(frozen=True)
class CapabilityMaps:
    """Largest tilt and torsion range over (x, y) grids at a few z planes.

    Attributes
    ----------
    x, y : (nx,), (ny,) [m];  z : (nz,) [m]
    tilt_deg : (nz, nx, ny) largest tilt reachable in every azimuth [deg] (NaN: level pose not admissible)
    torsion_deg : (nz, nx, ny) largest torsion range ±σ at the level platform [deg]
    mode : constraint mode
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    tilt_deg: np.ndarray
    torsion_deg: np.ndarray
    mode: str


def max_tilt(design, positions, *, mode: str = "paper", limits=None,
             n_azimuth: int = 36, tilt_max_deg: float = 40.0, step_deg: float = 2.5, n_bisect: int = 8,
             options=None, backend: str = "compiled") -> np.ndarray:
    """Largest tilt [deg] admissible in every azimuth at each position (M, 3) [m]; (M,) (module docstring)."""
    pos = _positions(positions)
    _check_ladder(n_azimuth, tilt_max_deg, step_deg, n_bisect)
    az = 2 * np.pi * np.arange(n_azimuth) / n_azimuth
    kw = dict(mode=mode, limits=limits, options=options, backend=backend)

    def check(values, idx):
        return _ring_ok(design, pos[idx], np.radians(values), az, kw)

    return _largest(check, len(pos), step_deg, tilt_max_deg, n_bisect)


def max_torsion(design, positions, *, mode: str = "paper", limits=None,
                torsion_max_deg: float = 120.0, step_deg: float = 2.5, n_bisect: int = 8, options=None,
                backend: str = "compiled") -> np.ndarray:
    """Largest σ [deg] with the level platform admissible for every torsion in [−σ, σ]; (M,)."""
    pos = _positions(positions)
    _check_ladder(1, torsion_max_deg, step_deg, n_bisect)
    kw = dict(mode=mode, limits=limits, options=options, backend=backend)

    def check(values, idx):
        s = np.radians(values)
        zero = np.zeros(2 * len(idx))
        ang = np.column_stack([zero, zero, np.column_stack([s, -s]).ravel()])
        return _each_ok(design, np.repeat(pos[idx], 2, axis=0), ang, kw).reshape(-1, 2).all(axis=1)

    return _largest(check, len(pos), step_deg, torsion_max_deg, n_bisect)


def _ring_ok(design, pos: np.ndarray, tilt: np.ndarray, az: np.ndarray, kw) -> np.ndarray:
    """(m,) every azimuth admissible at tilt[i] for position pos[i]."""
    A = len(az)
    p = np.repeat(pos, A, axis=0)
    ang = np.column_stack([np.repeat(tilt, A), np.tile(az, len(pos)), np.zeros(len(p))])
    return _each_ok(design, p, ang, kw).reshape(-1, A).all(axis=1)


def _each_ok(design, positions: np.ndarray, angles: np.ndarray, kw) -> np.ndarray:
    """(m,) admissible pose by pose for positions (m, 3) and tilt/azimuth/torsion rows (m, 3)."""
    poses = np.column_stack([positions, orientation_poses(angles)])
    return np.all(pose_constraints(design, poses, **kw) <= 0, axis=1)


def _positions(positions) -> np.ndarray:
    pos = np.asarray(positions, float)
    if pos.ndim == 1:
        pos = pos[None, :]
    if pos.ndim != 2 or pos.shape[1] != 3 or not np.isfinite(pos).all():
        raise InvalidOptionError(f"positions must be a finite (M, 3) array of x, y, z [m], got shape {pos.shape}")
    return pos


def _check_ladder(n_azimuth, top, step, n_bisect):
    if int(n_azimuth) < 1 or not (0 < step <= top) or int(n_bisect) < 0:
        raise InvalidOptionError(f"capability scan needs n_azimuth ≥ 1, 0 < step_deg ≤ max and n_bisect ≥ 0; "
                                 f"got {n_azimuth}, {step}, {top}, {n_bisect}")


def capability_maps(design, *, n: int = 15, z_planes=(0.25, 0.30, 0.35), centre=WORKSPACE_CENTRE,
                    half_side: float = WORKSPACE_HALF_SIDE, mode: str = "paper",
                    limits=None, **scan) -> CapabilityMaps:
    """:func:`max_tilt` and :func:`max_torsion` on an n×n (x, y) grid over the workspace square at each z.

    ``**scan`` goes to both scans (n_azimuth, tilt_max_deg / torsion_max_deg, step_deg, n_bisect, backend).
    """
    c = np.asarray(centre, float)
    x = c[0] + np.linspace(-half_side, half_side, n)
    y = c[1] + np.linspace(-half_side, half_side, n)
    z = np.asarray(z_planes, float).ravel()
    Z, X, Y = np.meshgrid(z, x, y, indexing="ij")
    pos = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    tilt_kw = {k: v for k, v in scan.items() if k != "torsion_max_deg"}
    tors_kw = {k: v for k, v in scan.items() if k not in ("tilt_max_deg", "n_azimuth")}
    t = max_tilt(design, pos, mode=mode, limits=limits, **tilt_kw).reshape(Z.shape)
    s = max_torsion(design, pos, mode=mode, limits=limits, **tors_kw).reshape(Z.shape)
    return CapabilityMaps(x, y, z, t, s, mode)
