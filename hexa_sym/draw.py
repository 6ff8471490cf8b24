"""Static pictures (matplotlib): a robot in 3-D at a pose, and a front's scatter (docs/export.md).

Both are generic over the robot contract: the drawing asks the contract for the joints of every leg
(:meth:`~hexa_sym.robots.base.RobotModel.joint_positions`) and draws the base polygon (through the base
joints), each leg as a polyline through its joints, and the platform polygon (through the platform joints)
with the platform frame's axes. No pyplot: figures are :class:`matplotlib.figure.Figure` objects, safe in
threads and without a display.
"""
from __future__ import annotations

import io
import itertools
import logging
import math
from pathlib import Path

import numpy as np

from hexa_sym.errors import InvalidDesignError
from hexa_sym.robots import get_robot, robot_of
from hexa_sym.robots.poses import as_poses

log = logging.getLogger(__name__)

__all__ = ["robot_figure", "save_robot_figure", "front_figure", "front_png_bytes"]

_LEG_COLOUR = "#444444"
_BASE_COLOUR = "#9a9a9a"
_PLATFORM_COLOUR = "#1f77b4"
_AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")


def _model_and_params(design, options=None):
    name = robot_of(design)
    if name is None or isinstance(design, (list, tuple)):
        raise InvalidDesignError(f"a drawing takes one design object of a registered robot (e.g. hexa_sym.Design or "
                                 f"hexa_sym.GoughStewart), got {type(design).__name__}")
    return get_robot(name).model(options), np.asarray(design.params(), float)


def _polygon(points, centre, R):
    """``points`` (n, 3) ordered by their angle about ``centre`` in the plane of R's first two axes."""
    local = (points - centre) @ R
    order = np.argsort(np.arctan2(local[:, 1], local[:, 0]), kind="stable")
    return points[order]


def robot_figure(design, pose=None, *, options=None, ax=None):
    """Draw ``design`` in 3-D at ``pose``: base, legs with their joints, platform and its frame.

    Parameters
    ----------
    design : a design object of a registered robot (:class:`hexa_sym.Design`, :class:`hexa_sym.GoughStewart`, ...)
    pose : (6,) array_like, optional
        [x, y, z (m), rx, ry, rz (rad)]; default the robot's workspace centre with R = I.
    options : model options (the Hexa's IK branch and arm planes), optional
    ax : a 3-D matplotlib Axes, optional
        Draw into it; by default a new figure is made.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the drawing (legs that do not reach the pose are drawn dashed, at the clamped
        solution of the inverse kinematics).
    """
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    model, p = _model_and_params(design, options)
    q = model.default_pose() if pose is None else as_poses(pose)[0]
    pts = model.joint_positions(p, q)[0]                       # (n_legs, chain_points, 3)
    out = model.functions()["full"](q, p)
    reach = np.asarray(out[1], float).ravel()
    R = np.asarray(model.functions()["pose"](q), float).ravel()[3:].reshape(3, 3, order="F")
    if ax is None:
        fig = Figure(figsize=(6.0, 5.4))
        ax = fig.add_subplot(projection="3d")
    fig = ax.figure
    base = _polygon(pts[:, 0], np.zeros(3), np.eye(3))
    plat = _polygon(pts[:, -1], q[:3], R)
    ax.add_collection3d(Poly3DCollection([base], facecolor=_BASE_COLOUR, edgecolor="k", alpha=0.35, lw=0.8))
    ax.add_collection3d(Poly3DCollection([plat], facecolor=_PLATFORM_COLOUR, edgecolor="k", alpha=0.45, lw=0.8))
    for i, leg in enumerate(pts):
        ls = "-" if reach[i] >= 0 else "--"
        ax.plot(leg[:, 0], leg[:, 1], leg[:, 2], ls=ls, color=_LEG_COLOUR, lw=2.0)
        ax.scatter(*leg[0], marker="s", s=22, color="k", depthshade=False)
        if len(leg) > 2:
            ax.scatter(leg[1:-1, 0], leg[1:-1, 1], leg[1:-1, 2], marker="o", s=18, color="#ff7f0e", depthshade=False)
        ax.scatter(*leg[-1], marker="o", s=18, color=_PLATFORM_COLOUR, depthshade=False)
        ax.text(*(leg[0] * 1.12), str(i + 1), fontsize=8)
    size = 0.35 * max(np.linalg.norm(pts[:, -1] - q[:3], axis=1).max(), 1e-3)
    for k in range(3):
        a = q[:3] + size * R[:, k]
        ax.plot([q[0], a[0]], [q[1], a[1]], [q[2], a[2]], color=_AXIS_COLOURS[k], lw=1.5)
    every = np.vstack([pts.reshape(-1, 3), base])
    lo, hi = every.min(axis=0), every.max(axis=0)
    mid, half = (lo + hi) / 2, 0.55 * (hi - lo).max()
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    reached = "" if (reach >= 0).all() else f"; legs {[int(i) + 1 for i in np.flatnonzero(reach < 0)]} do not reach"
    ax.set_title(f"{model.name} at x, y, z = {q[0]:.3f}, {q[1]:.3f}, {q[2]:.3f} m, rx, ry, rz = "
                 f"{', '.join(f'{math.degrees(a):.1f}' for a in q[3:])} deg{reached}", fontsize=8)
    return fig


def save_robot_figure(design, path, pose=None, *, options=None) -> Path:
    """:func:`robot_figure` written to ``path`` (its format from the suffix: .png, .pdf, .svg); returns ``path``."""
    fig = robot_figure(design, pose, options=options)
    path = Path(path)
    fig.savefig(path, dpi=150)
    log.info("wrote %s", path)
    return path


def _label(name: str) -> str:
    from hexa_sym.plotstyle import ETA_J_LABEL, ETA_M_LABEL
    return {"eta_J": ETA_J_LABEL, "eta_M": ETA_M_LABEL}.get(name, name)


def front_figure(F, names=("eta_J", "eta_M"), title: str = ""):
    """Scatter of a front's objective values: one panel for 2 objectives (the points joined in the order of
    the first), every pair for more.

    Parameters
    ----------
    F : (n, k) array_like
        Objective values of the front's designs (k >= 2; n may be 0).
    names : sequence of k str
        Objective names (``eta_J`` and ``eta_M`` get the package's axis labels).
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure
    F = np.asarray(F, float).reshape(len(F), -1) if len(F) else np.zeros((0, len(names)))
    k = F.shape[1]
    if k < 2 or len(names) != k:
        raise ValueError(f"a front figure needs k >= 2 objectives and k names, got {k} columns and {len(names)} names")
    pairs = list(itertools.combinations(range(k), 2))
    fig = Figure(figsize=(4.8 * min(len(pairs), 3), 4.0 * math.ceil(len(pairs) / 3)))
    for n, (a, b) in enumerate(pairs):
        ax = fig.add_subplot(math.ceil(len(pairs) / 3), min(len(pairs), 3), n + 1)
        order = np.argsort(F[:, a], kind="stable")
        ax.plot(F[order, a], F[order, b], "o-" if k == 2 else "o", ms=3.5, lw=0.6, color=_PLATFORM_COLOUR)
        ax.set_xlabel(_label(names[a]))
        ax.set_ylabel(_label(names[b]))
        ax.grid(alpha=0.3)
        if not len(F):
            ax.text(0.5, 0.5, "empty front", transform=ax.transAxes, ha="center")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def front_png_bytes(F, names=("eta_J", "eta_M"), title: str = "") -> bytes:
    """:func:`front_figure` as PNG bytes (for an atomic write)."""
    buf = io.BytesIO()
    front_figure(F, names, title).savefig(buf, format="png", dpi=120)
    return buf.getvalue()
