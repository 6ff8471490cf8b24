"""Plain vectorised NumPy implementation of the Hexa model (docs/robots/hexa.md).

This module is a second, independent path through the model: it is written directly from the
specification, with no CasADi, and serves two purposes:

* a reference for tests of the symbolic / compiled model (point-for-point comparison), and
* the "plain vectorised numpy" performance baseline that the compiled evaluator must beat.

Everything is vectorised over designs and poses with broadcasting; the six legs are an array axis
as well, so there is no Python loop at all. Arrays carry a leading ``(n, N)`` shape (``n`` designs,
``N`` poses), followed by a leg axis of length 6 where relevant.

Parameter vectors follow :data:`hexa_sym.robots.hexa.design.PARAM_NAMES`:
``[r_B, r_P, theta_P (rad), l1, l2, density, link_radius, platform_thickness]``.
Poses are ``[x, y, z, rx, ry, rz]`` (m, rad) with ``R = Rz(rz) @ Ry(ry) @ Rx(rx)``.
"""
from __future__ import annotations

import logging

import numpy as np

from hexa_sym.errors import InvalidOptionError, InvalidPoseError
from oracles.hexa_numpy_mass import cross, mass_cartesian, mass_direct, mass_properties
from hexa_sym.robots.poses import nonsingular

__all__ = [
    "rotation_matrix", "numpy_geometry", "numpy_ik", "numpy_body_positions", "numpy_local",
]

logger = logging.getLogger(__name__)

#: Pair directions ψ_i of the arm planes (docs/robots/hexa.md#arm-planes) [rad].
PAIR_PSI = np.radians([0.0, 0.0, 120.0, 120.0, -120.0, -120.0])
#: Offsets of the joint angle pattern (docs/robots/hexa.md#geometry, eqs. 7 and 9): t_i = OFFSET_i + SIGN_i * t / 2.
_ANGLE_OFFSET = np.radians([0.0, 0.0, 120.0, 120.0, -120.0, -120.0])
_ANGLE_SIGN = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0])

_ARM_PLANES = ("pair", "radial")
_INERTIA_FRAMES = ("RIRt", "RtIR")
_MASS_ASSEMBLIES = ("direct", "cartesian")
_EYE6 = np.eye(6)


# ---------------------------------------------------------------------------------------- helpers
def rotation_matrix(rx, ry, rz) -> np.ndarray:
    """Rotation ``R = Rz(rz) @ Ry(ry) @ Rx(rx)`` (fixed-axis x, then y, then z).

    Parameters
    ----------
    rx, ry, rz : array_like, broadcastable to shape S
        Angles [rad].

    Returns
    -------
    R : ndarray, shape S + (3, 3)
    """
    rx, ry, rz = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (rx, ry, rz)))
    ca, sa = np.cos(rx), np.sin(rx)
    cb, sb = np.cos(ry), np.sin(ry)
    cc, sc = np.cos(rz), np.sin(rz)
    R = np.empty(rx.shape + (3, 3))
    R[..., 0, 0] = cc * cb
    R[..., 0, 1] = cc * sb * sa - sc * ca
    R[..., 0, 2] = cc * sb * ca + sc * sa
    R[..., 1, 0] = sc * cb
    R[..., 1, 1] = sc * sb * sa + cc * ca
    R[..., 1, 2] = sc * sb * ca - cc * sa
    R[..., 2, 0] = -sb
    R[..., 2, 1] = cb * sa
    R[..., 2, 2] = cb * ca
    return R


def _check_params(params) -> tuple[np.ndarray, bool]:
    P = np.asarray(params, dtype=float)
    single = P.ndim == 1
    if single:
        P = P[None, :]
    if P.ndim != 2 or P.shape[1] != 8:
        raise InvalidOptionError(
            "params must have shape (8,) or (n, 8) in the order [r_B, r_P, theta_P (rad), l1, l2, density, "
            f"link_radius, platform_thickness] (see Design.params()); got shape {np.shape(params)}")
    return P, single


def _check_poses(poses) -> tuple[np.ndarray, bool]:
    X = np.asarray(poses, dtype=float)
    single = X.ndim == 1
    if single:
        X = X[None, :]
    if X.ndim != 2 or X.shape[1] != 6:
        raise InvalidPoseError(
            f"poses must have shape (6,) or (N, 6) as [x, y, z, rx, ry, rz] (m, rad); got shape {np.shape(poses)}")
    if not np.all(np.isfinite(X)):
        raise InvalidPoseError("poses contain non-finite values; give finite [x, y, z, rx, ry, rz]")
    return X, single


def _check_options(branch, arm_planes, inertia_frame=None) -> None:
    if branch not in (-1, 1):
        raise InvalidOptionError(f"branch must be -1 (working branch for z > 0) or +1, got {branch!r}")
    if arm_planes not in _ARM_PLANES:
        raise InvalidOptionError(f"arm_planes must be one of {_ARM_PLANES}, got {arm_planes!r}")
    if inertia_frame is not None and inertia_frame not in _INERTIA_FRAMES:
        raise InvalidOptionError(f"inertia_frame must be one of {_INERTIA_FRAMES}, got {inertia_frame!r}")


def _joint_angles(t: np.ndarray) -> np.ndarray:
    """Angle pattern t_i (docs/robots/hexa.md#geometry) for spacings ``t`` of shape (n,): returns (n, 6) [rad]."""
    return _ANGLE_OFFSET + _ANGLE_SIGN * (0.5 * t[:, None])


def _design_geometry(P: np.ndarray, arm_planes: str) -> dict:
    """Design-only geometry, shapes (n, 6, 3): base joints B, platform joints p (platform frame), arm planes e."""
    r_B, r_P, th_P = P[:, 0], P[:, 1], P[:, 2]
    with np.errstate(invalid="ignore"):
        # NaN (not an exception) when r_P sin(θ_P/2) > r_B: the design does not exist (docs/robots/hexa.md#geometry).
        th_B = 2.0 * np.arcsin(r_P * np.sin(0.5 * th_P) / r_B)
    tB = _joint_angles(th_B)
    tP = _joint_angles(th_P)
    zeros = np.zeros_like(tB)
    B = np.stack([np.cos(tB), np.sin(tB), zeros], axis=-1) * r_B[:, None, None]
    p = np.stack([np.cos(tP), np.sin(tP), zeros], axis=-1) * r_P[:, None, None]
    psi = np.broadcast_to(PAIR_PSI, tB.shape) if arm_planes == "pair" else tB
    e = np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], axis=-1)
    return {"theta_B": th_B, "B": B, "p": p, "e": e}


# ---------------------------------------------------------------------------------------- geometry / IK
def numpy_geometry(params, poses, *, branch: int = -1, arm_planes: str = "pair") -> dict:
    """Inverse kinematics and leg geometry, vectorised over designs and poses (docs/robots/hexa.md#inverse-kinematics).

    Parameters
    ----------
    params : array_like, shape (8,) or (n, 8)
        Design parameter vectors (see module docstring).
    poses : array_like, shape (6,) or (N, 6)
        Platform poses [x, y, z, rx, ry, rz] (m, rad).
    branch : {-1, +1}
        Sign s of the IK solution θ = atan2(b, a) + s acos(c / √(a² + b²)).
    arm_planes : {"pair", "radial"}
        Plane in which arm i swings: the pair plane ψ_i (default) or the radial plane through θ_Bi
        (docs/robots/hexa.md#arm-planes).

    Returns
    -------
    dict
        Always with shapes for ``(n, N)`` designs × poses (singleton axes are *not* squeezed here):

        ``R`` (1, N, 3, 3), ``x`` (1, N, 1, 3) platform centre [m], ``B`` (n, 1, 6, 3), ``e`` (n, 1, 6, 3),
        ``Rp`` (n, N, 6, 3) = R p_i [m], ``P`` (n, N, 6, 3) platform joints [m], ``theta`` (n, N, 6) [rad]
        (NaN for unreachable legs), ``U`` (n, N, 6, 3) universal joints [m], ``dU`` (n, N, 6, 3)
        ∂U_i/∂θ_i [m/rad], ``reach_leg`` (n, N, 6) bool, ``reachable`` (n, N) bool.
    """
    _check_options(branch, arm_planes)
    Pm, _ = _check_params(params)
    X, _ = _check_poses(poses)
    return _geometry(Pm, X, branch, arm_planes)


def _geometry(Pm: np.ndarray, X: np.ndarray, branch: int, arm_planes: str) -> dict:
    g = _design_geometry(Pm, arm_planes)
    l1 = Pm[:, 3][:, None, None]
    l2 = Pm[:, 4][:, None, None]
    R = rotation_matrix(X[:, 3], X[:, 4], X[:, 5])[None]                 # (1, N, 3, 3)
    x = X[None, :, None, :3]                                              # (1, N, 1, 3)
    B = g["B"][:, None]                                                   # (n, 1, 6, 3)
    e = g["e"][:, None]                                                   # (n, 1, 6, 3)
    Rp = g["p"][:, None] @ np.swapaxes(R, -1, -2)                        # (n, N, 6, 3): rows (R p_i)ᵀ
    P = x + Rp
    d = P - B
    a = np.einsum("...k,...k->...", d, e)
    b = d[..., 2]
    c = (np.einsum("...k,...k->...", d, d) + l1 ** 2 - l2 ** 2) / (2.0 * l1)
    rho = np.hypot(a, b)
    with np.errstate(invalid="ignore", divide="ignore"):
        reach_leg = np.abs(c) <= rho          # False for NaN (non-existent design) as well
        theta = np.arctan2(b, a) + branch * np.arccos(c / rho)
    theta = np.where(reach_leg, theta, np.nan)
    ct, st = np.cos(theta), np.sin(theta)
    U = B + l1[..., None] * (ct[..., None] * e)
    U[..., 2] += l1 * st
    dU = l1[..., None] * (-st[..., None] * e)
    dU[..., 2] += l1 * ct
    return {"theta_B": g["theta_B"], "R": R, "x": x, "B": B, "e": e, "p": g["p"], "Rp": Rp, "P": P,
            "theta": theta, "U": U, "dU": dU, "reach_leg": reach_leg, "reachable": reach_leg.all(axis=-1)}


def numpy_ik(params, poses, *, branch: int = -1, arm_planes: str = "pair") -> np.ndarray:
    """Joint angles θ (docs/robots/hexa.md#inverse-kinematics).

    Parameters
    ----------
    params : array_like, shape (8,) or (n, 8)
    poses : array_like, shape (6,) or (N, 6)
    branch, arm_planes : see :func:`numpy_geometry`

    Returns
    -------
    theta : ndarray, shape (n, N, 6), with leading axes dropped where the input was 1-D [rad]
        NaN for unreachable legs.
    """
    _check_options(branch, arm_planes)
    Pm, sp = _check_params(params)
    X, sx = _check_poses(poses)
    th = _geometry(Pm, X, branch, arm_planes)["theta"]
    return _squeeze(th, sp, sx)


def numpy_body_positions(params, pose, theta, *, arm_planes: str = "pair") -> dict:
    """Positions and orientations of every body for one design, one pose and given joint angles.

    Used by the finite-difference kinetic-energy check (``tests/body_energy.py``); θ is an input so
    that the check can also feed joint angles from another implementation.

    Parameters
    ----------
    params : array_like, shape (8,)
    pose : array_like, shape (6,)
        [x, y, z, rx, ry, rz] (m, rad).
    theta : array_like, shape (6,)
        Joint angles [rad].
    arm_planes : {"pair", "radial"}

    Returns
    -------
    dict
        ``x`` (3,) platform centre [m]; ``R`` (3, 3) platform rotation; ``B``, ``U``, ``P`` (6, 3) joint
        positions [m]; ``e`` (6, 3) arm-plane directions; ``axis`` (6, 3) revolute axes
        a_i = e_i × e_z = [sin ψ_i, −cos ψ_i, 0], oriented so that ∂U_i/∂θ_i = a_i × (U_i − B_i); ``arm_centre`` (6, 3) [m];
        ``arm_dir`` (6, 3) unit B→U; ``rod_centre`` (6, 3) [m]; ``rod_dir`` (6, 3) unit U→P.
    """
    _check_options(-1, arm_planes)
    Pm, _ = _check_params(params)
    if Pm.shape[0] != 1:
        raise InvalidOptionError("numpy_body_positions takes a single design, params of shape (8,)")
    X, _ = _check_poses(pose)
    theta = np.asarray(theta, dtype=float).reshape(6)
    g = _design_geometry(Pm, arm_planes)
    l1 = Pm[0, 3]
    B, p, e = g["B"][0], g["p"][0], g["e"][0]
    R = rotation_matrix(*X[0, 3:])
    x = X[0, :3].copy()
    P = x + p @ R.T
    ez = np.array([0.0, 0.0, 1.0])
    arm_dir = np.cos(theta)[:, None] * e + np.sin(theta)[:, None] * ez
    U = B + l1 * arm_dir
    axis = np.stack([e[:, 1], -e[:, 0], np.zeros(6)], axis=-1)     # [sin ψ, −cos ψ, 0]
    L = P - U
    return {"x": x, "R": R, "B": B, "U": U, "P": P, "e": e, "axis": axis,
            "arm_centre": B + 0.5 * l1 * arm_dir, "arm_dir": arm_dir,
            "rod_centre": 0.5 * (U + P), "rod_dir": L / np.linalg.norm(L, axis=-1, keepdims=True)}


def _squeeze(a: np.ndarray, single_design: bool, single_pose: bool) -> np.ndarray:
    if single_design and single_pose:
        return a[0, 0]
    if single_design:
        return a[0]
    if single_pose:
        return a[:, 0]
    return a


# ---------------------------------------------------------------------------------------- full model
def numpy_local(params, poses, *, branch: int = -1, arm_planes: str = "pair",
                inertia_frame: str = "RIRt", mass_assembly: str = "direct") -> dict:
    """Kinematics, mass matrix and local indices of the Hexa (docs/robots/hexa.md), vectorised.

    Parameters
    ----------
    params : array_like, shape (8,) or (n, 8)
        Design parameter vectors ``[r_B, r_P, theta_P (rad), l1, l2, density, link_radius,
        platform_thickness]`` (m, rad, kg/m³), as :meth:`hexa_sym.robots.hexa.design.Design.params`.
    poses : array_like, shape (N, 6) or (6,)
        Platform poses ``[x, y, z, rx, ry, rz]`` (m, rad), ``R = Rz(rz) Ry(ry) Rx(rx)``.
    branch : {-1, +1}
        IK branch s (docs/robots/hexa.md#inverse-kinematics); -1 is the working branch for a platform above the base.
    arm_planes : {"pair", "radial"}
        Arm i swings in the pair plane ψ_i (default) or in the radial plane through θ_Bi
        (docs/decisions.md#arm-planes).
    inertia_frame : {"RIRt", "RtIR"}
        World-frame platform inertia R I Rᵀ (correct, default) or the paper's literal Rᵀ I R
        (docs/decisions.md#inertia-frame).
    mass_assembly : {"direct", "cartesian"}
        How M is computed: body by body as docs/robots/hexa.md#mass-model writes it (default), or the
        algebraically identical
        Cartesian regrouping of :func:`oracles.hexa_numpy_mass.mass_cartesian` (about twice as fast; equal to round-off).

    Returns
    -------
    dict of ndarray
        Leading shape ``(n, N)``; the design axis is dropped when ``params`` is 1-D and the pose axis
        when ``poses`` is 1-D.

        ``theta`` (..., 6) joint angles [rad]; ``J_X`` (..., 6, 6) [m]; ``J_q`` (..., 6), the diagonal of
        J_q [m²/rad]; ``J`` (..., 6, 6) with θ̇ = J [v; ω]; ``J_d`` (..., 6, 6) homogenised Jacobian
        [J_T, J_R / r_P], in rad/m; ``M`` (..., 6, 6) joint-space mass matrix [kg m²]; ``MJ`` (..., 6, 6);
        ``inv_kJ``, ``inv_kM`` (...,) reciprocal 2-norm condition numbers of J_d and M J;
        ``reachable`` (...,) bool, every leg reachable; ``singular`` (...,) bool, reachable but J_q or J_X
        singular, or 1/k_J or 1/k_M below :data:`hexa_sym.robots.poses.SINGULAR_INV_K`.

        Where a pose is not reachable (or a design does not exist), every matrix and both indices are
        NaN and ``reachable`` is False; ``theta`` is NaN for the unreachable legs. Singular poses get
        NaN indices and matrices as well.

    Notes
    -----
    M is assembled as ``M = Qᵀ Q + IM·I₆`` where Q stacks, per pose, the weighted velocity maps of the
    platform and of the six rods (42 × 6): √m G_v for translations and √I·(frame)·G_ω for rotations, so
    that Qᵀ Q reproduces Σ m G_vᵀ G_v + G_ωᵀ I G_ω term by term
    (docs/robots/hexa.md#regrouped-form). The rod angular velocity
    of eq. 39 is perpendicular to the rod, so the rod's axial inertia does not enter and
    G_ωrᵀ I_r G_ωr = I_⊥ G_ωrᵀ G_ωr exactly.
    """
    _check_options(branch, arm_planes, inertia_frame)
    if mass_assembly not in _MASS_ASSEMBLIES:
        raise InvalidOptionError(f"mass_assembly must be one of {_MASS_ASSEMBLIES}, got {mass_assembly!r}")
    Pm, sp = _check_params(params)
    X, sx = _check_poses(poses)
    g = _geometry(Pm, X, branch, arm_planes)

    r_P = Pm[:, 1]
    lam = g["P"] - g["U"]                                         # λ_i = L_i, (n, N, 6, 3)
    J_X = np.concatenate([lam, cross(g["Rp"], lam)], axis=-1)          # rows [λᵀ, (R p × λ)ᵀ]
    J_q = np.einsum("...k,...k->...", lam, g["dU"])                # (n, N, 6)

    reachable = g["reachable"]
    ok = reachable & np.all(J_q != 0.0, axis=-1)
    # Replace poses without a model by harmless stand-ins so that stacked linear algebra never sees
    # NaN or a singular matrix; they are NaN-ed again at the end.
    J_X_s = np.where(ok[..., None, None], J_X, _EYE6)
    J_q_s = np.where(ok[..., None], J_q, 1.0)
    J_X_inv, ok = _stack_inv(J_X_s, ok)

    J = J_X_s / J_q_s[..., :, None]                                # J = J_q⁻¹ J_X
    J_d = J.copy()
    J_d[..., 3:] /= r_P[:, None, None, None]

    # ---- mass matrix (docs/robots/hexa.md#mass-model)
    mass = mass_properties(Pm)
    if mass_assembly == "direct":
        M = mass_direct(mass, g, lam, J_X_inv * J_q_s[..., None, :], inertia_frame)  # J⁻¹ = J_X⁻¹ J_q
    else:
        M = mass_cartesian(mass, g, lam, J_q_s, J_X_inv, inertia_frame)
    MJ = M @ J

    # Poses without a model carry NaN through the mass terms (from θ); the SVD must not see them.
    okm = ok[..., None, None]
    s_J = np.linalg.svd(np.where(okm, J_d, _EYE6), compute_uv=False)
    s_M = np.linalg.svd(np.where(okm, MJ, _EYE6), compute_uv=False)
    inv_kJ = s_J[..., -1] / s_J[..., 0]
    inv_kM = s_M[..., -1] / s_M[..., 0]
    ok &= nonsingular(inv_kJ, inv_kM)

    singular = reachable & ~ok
    bad = ~ok
    out = {"theta": g["theta"], "J_X": J_X, "J_q": J_q, "J": J, "J_d": J_d, "M": M, "MJ": MJ,
           "inv_kJ": inv_kJ, "inv_kM": inv_kM}
    if bad.any():
        for key in ("J_X", "J_q", "J", "J_d", "M", "MJ", "inv_kJ", "inv_kM"):
            a = out[key]
            a[bad] = np.nan
    out["reachable"] = reachable
    out["singular"] = singular
    return {k: _squeeze(v, sp, sx) for k, v in out.items()}


def _stack_inv(A: np.ndarray, ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of a stack of 6×6 matrices; exactly singular members are flagged, not raised."""
    try:
        return np.linalg.inv(A), ok
    except np.linalg.LinAlgError:
        s = np.linalg.svd(A, compute_uv=False)
        sing = ~(s[..., -1] > 6.0 * np.finfo(float).eps * s[..., 0])
        logger.debug("%d rank-deficient J_X matrices in a stack of %d", int(sing.sum()), sing.size)
        ok = ok & ~sing
        return np.linalg.inv(np.where(ok[..., None, None], A, _EYE6)), ok
