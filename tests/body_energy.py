"""Independent kinetic-energy check of a Hexa mass matrix (test helper, not a test module).

The check uses neither the Jacobian nor the mass matrix. The platform is moved along a straight
twist through a pose X0,

    x(t) = x0 + t v,        R(t) = expm([ω×] t) R0    (Rodrigues),

the inverse kinematics is solved at t = ±h, and every velocity is taken by central finite
differences of body positions and orientations:

* platform: centre velocity, and ω from Ṙ Rᵀ; energy ½ m v² + ½ ω_bᵀ I_body ω_b with ω_b = Rᵀ ω
  (body-frame angular velocity, so no world-frame inertia convention is involved);
* arm i: centre velocity by differences of B_i + l1/2 (cos θ e + sin θ e_z), angular velocity
  θ̇_i a_i, central inertia of a solid cylinder (I_⊥ = m(3r² + l²)/12 about any perpendicular axis,
  I_ax = m r²/2 about its own axis) -- deliberately *not* the eq.-32 "IM" formula;
* rod i: centre velocity by differences of (U_i + P_i)/2, angular velocity n × ṅ from the
  differenced rod direction n (no spin about the rod axis), inertia I_⊥(I − n nᵀ) + I_ax n nᵀ.

The sum T is then compared with ½ θ̇ᵀ M θ̇ for whatever implementation of M is under test;
θ̇ comes from differencing the IK, so the comparison is of M alone.

Joint angles come from :func:`oracles.hexa_numpy.numpy_ik` unless another IK is passed, and body
positions from :func:`oracles.hexa_numpy.numpy_body_positions` (plain geometry of
docs/robots/hexa.md#geometry).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from oracles.hexa_numpy import numpy_body_positions, numpy_ik, rotation_matrix

__all__ = ["skew", "vee", "rodrigues", "euler_from_matrix", "pose_from_xR", "moved_pose",
           "body_energies_fd", "kinetic_energy_fd", "model_energy"]


def skew(w) -> np.ndarray:
    """[w×], (3, 3), for w of shape (3,)."""
    wx, wy, wz = np.asarray(w, dtype=float)
    return np.array([[0.0, -wz, wy], [wz, 0.0, -wx], [-wy, wx, 0.0]])


def vee(S) -> np.ndarray:
    """Vector of the skew-symmetric part of a (3, 3) matrix, (3,)."""
    A = 0.5 * (np.asarray(S) - np.asarray(S).T)
    return np.array([A[2, 1], A[0, 2], A[1, 0]])


def rodrigues(w) -> np.ndarray:
    """expm([w×]) for a rotation vector w of shape (3,) [rad], (3, 3)."""
    w = np.asarray(w, dtype=float)
    th = np.linalg.norm(w)
    K = skew(w)
    if th < 1e-8:
        # Taylor series; exact to round-off for the tiny steps used in finite differences.
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + np.sin(th) / th * K + (1.0 - np.cos(th)) / th ** 2 * K @ K


def euler_from_matrix(R) -> np.ndarray:
    """(rx, ry, rz) with R = Rz(rz) Ry(ry) Rx(rx), away from |ry| = 90° [rad], (3,)."""
    R = np.asarray(R, dtype=float)
    ry = -np.arcsin(np.clip(R[2, 0], -1.0, 1.0))
    rx = np.arctan2(R[2, 1], R[2, 2])
    rz = np.arctan2(R[1, 0], R[0, 0])
    return np.array([rx, ry, rz])


def pose_from_xR(x, R) -> np.ndarray:
    """Pose vector [x, y, z, rx, ry, rz] from a position (3,) and a rotation (3, 3)."""
    pose = np.concatenate([np.asarray(x, dtype=float), euler_from_matrix(R)])
    if not np.allclose(rotation_matrix(*pose[3:]), R, rtol=0.0, atol=1e-13):
        raise ValueError("rotation too close to gimbal lock (|ry| = 90 deg) for an Euler pose")
    return pose


def moved_pose(pose0, twist, t) -> np.ndarray:
    """Pose after moving for time t along a world-frame twist [v; ω] from pose0.

    x(t) = x0 + t v and R(t) = expm([ω×] t) R0 (rotation applied on the left, i.e. ω is the
    world-frame angular velocity, Ṙ = [ω×] R).
    """
    pose0 = np.asarray(pose0, dtype=float)
    twist = np.asarray(twist, dtype=float)
    R = rodrigues(twist[3:] * t) @ rotation_matrix(*pose0[3:])
    return pose_from_xR(pose0[:3] + t * twist[:3], R)


def _mass_properties(params) -> dict:
    r_B, r_P, th_P, l1, l2, rho, r, t = (float(v) for v in np.asarray(params, dtype=float))
    m_P = rho * np.pi * r_P ** 2 * t
    m_a = rho * np.pi * r ** 2 * l1
    m_r = rho * np.pi * r ** 2 * l2
    cyl = lambda m, l: (m * (3 * r ** 2 + l ** 2) / 12.0, m * r ** 2 / 2.0)  # (I_perp, I_axial) of a rod
    return {"m_P": m_P, "I_P": np.diag([m_P * (3 * r_P ** 2 + t ** 2) / 12.0] * 2 + [m_P * r_P ** 2 / 2.0]),
            "m_a": m_a, "I_a": cyl(m_a, l1), "m_r": m_r, "I_r": cyl(m_r, l2)}


def _cylinder_inertia(I_perp_ax, u) -> np.ndarray:
    I_perp, I_ax = I_perp_ax
    uu = np.outer(u, u)
    return I_perp * (np.eye(3) - uu) + I_ax * uu


def body_energies_fd(params, pose, twist, h: float = 1e-6, *, branch: int = -1, arm_planes: str = "pair",
                     ik: Callable | None = None) -> tuple[dict, np.ndarray]:
    """Kinetic energy of every body by finite differences along a platform twist.

    Parameters
    ----------
    params : array_like, shape (8,)
        Design parameters as :meth:`hexa_sym.robots.hexa.design.Design.params` (θ_P in rad).
    pose : array_like, shape (6,)
        Pose X0 = [x, y, z, rx, ry, rz] (m, rad).
    twist : array_like, shape (6,)
        Platform twist [v (m/s); ω (rad/s)], world frame.
    h : float
        Time step of the central differences [s].
    branch, arm_planes
        Passed to the IK (see :func:`oracles.hexa_numpy.numpy_ik`); arm_planes also sets the body geometry.
    ik : callable, optional
        ``ik(params, poses) -> theta`` with poses (k, 6) and theta (k, 6) [rad], to use another
        implementation's IK. Defaults to :func:`numpy_ik` with ``branch`` and ``arm_planes``.

    Returns
    -------
    energies : dict
        ``"platform"`` float, ``"arms"`` (6,), ``"rods"`` (6,) and ``"total"`` float [J].
    theta_dot : ndarray, shape (6,)
        Joint rates by central differences of the IK [rad/s].
    """
    params = np.asarray(params, dtype=float)
    if ik is None:
        def ik(p, X):
            return numpy_ik(p, X, branch=branch, arm_planes=arm_planes)
    poses = np.array([moved_pose(pose, twist, -h), moved_pose(pose, twist, 0.0), moved_pose(pose, twist, h)])
    theta = np.asarray(ik(params, poses), dtype=float).reshape(3, 6)
    if not np.all(np.isfinite(theta)):
        raise ValueError("the pose or its neighbours are not reachable; choose another pose")
    bodies = [numpy_body_positions(params, poses[k], theta[k], arm_planes=arm_planes) for k in range(3)]
    d = lambda key: (bodies[2][key] - bodies[0][key]) / (2.0 * h)
    mp = _mass_properties(params)
    theta_dot = (theta[2] - theta[0]) / (2.0 * h)
    mid = bodies[1]

    # Platform: ω from Ṙ Rᵀ, energy in body coordinates.
    v_P = d("x")
    w = vee(d("R") @ mid["R"].T)
    w_b = mid["R"].T @ w
    T_platform = 0.5 * mp["m_P"] * v_P @ v_P + 0.5 * w_b @ mp["I_P"] @ w_b

    v_a = d("arm_centre")
    T_arms = np.empty(6)
    T_rods = np.empty(6)
    n_dot = d("rod_dir")
    v_r = d("rod_centre")
    for i in range(6):
        w_a = theta_dot[i] * mid["axis"][i]
        I_a = _cylinder_inertia(mp["I_a"], mid["arm_dir"][i])
        T_arms[i] = 0.5 * mp["m_a"] * v_a[i] @ v_a[i] + 0.5 * w_a @ I_a @ w_a
        n = mid["rod_dir"][i]
        w_r = np.cross(n, n_dot[i])
        I_r = _cylinder_inertia(mp["I_r"], n)
        T_rods[i] = 0.5 * mp["m_r"] * v_r[i] @ v_r[i] + 0.5 * w_r @ I_r @ w_r
    total = T_platform + T_arms.sum() + T_rods.sum()
    return {"platform": T_platform, "arms": T_arms, "rods": T_rods, "total": total}, theta_dot


def kinetic_energy_fd(params, pose, twist, h: float = 1e-6, **kwargs) -> tuple[float, np.ndarray]:
    """Total kinetic energy of all bodies by finite differences, and the joint rates.

    Same parameters as :func:`body_energies_fd`.

    Returns
    -------
    T_bodies : float
        Σ ½ m v² + ½ ωᵀ I ω over platform, arms and rods [J].
    theta_dot : ndarray, shape (6,)
        Joint rates [rad/s]; compare ``T_bodies`` with ``0.5 * theta_dot @ M @ theta_dot``.
    """
    energies, theta_dot = body_energies_fd(params, pose, twist, h, **kwargs)
    return float(energies["total"]), theta_dot


def model_energy(M, theta_dot) -> float:
    """½ θ̇ᵀ M θ̇ for a (6, 6) mass matrix [kg m²] and joint rates (6,) [rad/s]."""
    theta_dot = np.asarray(theta_dot, dtype=float)
    return float(0.5 * theta_dot @ np.asarray(M, dtype=float) @ theta_dot)
