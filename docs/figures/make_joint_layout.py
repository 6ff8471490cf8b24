"""Draw the joint-layout figures of the robots, top and side view, into docs/figures/:
hexa_joint_layout.png, gough_stewart_joint_layout.png and delta_joint_layout.png.

Run from the repository root:  python docs/figures/make_joint_layout.py
The designs are illustrative: the Hexa at θ_P = 50°, so that its six platform joints are visibly apart,
the Gough–Stewart platform inside its problem's bounds. The joints come from each robot's contract model
(``RobotModel.joint_positions``, from ``leg_points``) with the platform at the centre of its task workspace
and R = I (the Delta's below the base).
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hexa_sym import Delta, Design, GoughStewart  # noqa: E402
from hexa_sym.robots import DELTA, GOUGH_STEWART, hexa_model  # noqa: E402

HERE = Path(__file__).parent
HEXA = Design(r_B=0.20, r_P=0.12, theta_P_deg=50.0, l1=0.22, l2=0.40)
GS = GoughStewart(r_B=0.30, r_P=0.20, theta_B_deg=20.0, theta_P_deg=100.0, l_min=0.30, l_max=0.55)
DELTA_DESIGN = Delta(r_B=0.20, r_P=0.10, l_A=0.30, l_B=0.45)
Z = 0.30                                    # platform height, the centre of the workspace [m]
COLOURS = ["C0", "C0", "C1", "C1", "C2", "C2"]


def _figure(r_B: float, r_P: float):
    """Figure with the top view (base and platform circles drawn) and the side view axes."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 4.4), gridspec_kw={"width_ratios": [1, 1.1]})
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(r_B * np.cos(t), r_B * np.sin(t), "k-", lw=0.6)
    ax.plot(r_P * np.cos(t), r_P * np.sin(t), "k--", lw=0.6)
    return fig, ax, bx


def _top_joints(ax, i: int, B, P, out: float, inner: float, U=None) -> None:
    """Base (■), optional middle (○) and platform (▲) joint i in the top view, B and P labelled."""
    c = COLOURS[i]
    ax.plot(*B[i, :2], "s", color=c, ms=6)
    if U is not None:
        ax.plot(*U[i, :2], "o", color=c, ms=4, mfc="white")
    ax.plot(*P[i, :2], "^", color=c, ms=6)
    ax.annotate(f"B{i + 1}", B[i, :2], xytext=(out * B[i, 0], out * B[i, 1]), ha="center", va="center", fontsize=8)
    ax.annotate(f"P{i + 1}", P[i, :2], xytext=(inner * P[i, 0], inner * P[i, 1]), ha="center", va="center",
                fontsize=8)


def _finish(fig, ax, bx, r_B: float, r_P: float, top: str, side: str, title: str, out: Path, z: float = Z) -> None:
    """Axes frames, base and platform (at height z) in the side view, the workspace box, titles; save."""
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(top, fontsize=8)
    bx.plot([-r_B, r_B], [0, 0], "k-", lw=0.8)
    bx.plot([-r_P, r_P], [z, z], "k-", lw=2)
    bx.add_patch(plt.Rectangle((-0.05, z - 0.05), 0.1, 0.1, fill=False, ls=":", ec="0.4"))
    bx.text(0.0, z + (0.057 if z > 0 else -0.068), "workspace", ha="center", fontsize=7, color="0.4")
    bx.set_aspect("equal")
    bx.set_xlabel("x [m]")
    bx.set_ylabel("z [m]")
    bx.set_title(side, fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


def hexa_layout(out: Path) -> None:
    d = HEXA
    pts = hexa_model().joint_positions(d.params(), [0.0, 0.0, Z, 0.0, 0.0, 0.0])[0]   # leg, (B, U, P), xyz
    B, U, P = pts[:, 0], pts[:, 1], pts[:, 2]
    fig, ax, bx = _figure(d.r_B, d.r_P)
    for i in range(6):
        c = COLOURS[i]
        ax.plot([B[i, 0], U[i, 0]], [B[i, 1], U[i, 1]], "-", color=c, lw=2.5)
        ax.plot([U[i, 0], P[i, 0]], [U[i, 1], P[i, 1]], "-", color=c, lw=1.0)
        _top_joints(ax, i, B, P, 1.14, 0.72, U)
    for k, psi in enumerate((0, 120, -120)):
        ps = np.radians(psi)
        mid = (B[2 * k] + B[2 * k + 1]) / 2
        ax.annotate("", xy=mid[:2] + 0.06 * np.array([np.cos(ps), np.sin(ps)]), xytext=mid[:2],
                    arrowprops=dict(arrowstyle="->", color="0.3"))
        ax.text(*(mid[:2] + 0.085 * np.array([np.cos(ps), np.sin(ps)])), f"e (ψ={psi}°)", fontsize=7,
                ha="center", va="center", color="0.3")
    for i in range(6):
        c = COLOURS[i]
        bx.plot([B[i, 0], U[i, 0]], [B[i, 2], U[i, 2]], "-", color=c, lw=2.5)
        bx.plot([U[i, 0], P[i, 0]], [U[i, 2], P[i, 2]], "-", color=c, lw=1.0)
        bx.plot(B[i, 0], B[i, 2], "s", color=c, ms=6)
        bx.plot(U[i, 0], U[i, 2], "o", color=c, ms=4, mfc="white")
        bx.plot(P[i, 0], P[i, 2], "^", color=c, ms=6)
    _finish(fig, ax, bx, d.r_B, d.r_P, "top view: base joints B (■), universal U (○), platform P (▲)",
            f"side view (arms thick, rods thin), platform at z = {Z:.2f} m",
            f"Hexa joint layout: r_B = {d.r_B} m, r_P = {d.r_P} m, θ_P = {d.theta_P_deg:g}° "
            f"(θ_B = {d.theta_B_deg:.1f}°), l1 = {d.l1} m, l2 = {d.l2} m", out)


def gough_stewart_layout(out: Path) -> None:
    d = GS
    pts = GOUGH_STEWART.joint_positions(d.params(), [0.0, 0.0, Z, 0.0, 0.0, 0.0])[0]  # leg, (B, P), xyz
    B, P = pts[:, 0], pts[:, 1]
    fig, ax, bx = _figure(d.r_B, d.r_P)
    for i in range(6):
        ax.plot([B[i, 0], P[i, 0]], [B[i, 1], P[i, 1]], "-", color=COLOURS[i], lw=1.6)
        _top_joints(ax, i, B, P, 1.13, 0.78)
    for i in range(6):
        c = COLOURS[i]
        u = (P[i] - B[i]) / np.linalg.norm(P[i] - B[i])
        H = B[i] + d.l_min * u          # housing end (starts at B_i)
        S = P[i] - d.l_min * u          # piston start (ends at P_i)
        bx.plot([B[i, 0], H[0]], [B[i, 2], H[2]], "-", color=c, lw=3.0)
        bx.plot([S[0], P[i, 0]], [S[2], P[i, 2]], "-", color=c, lw=1.2)
        bx.plot(B[i, 0], B[i, 2], "s", color=c, ms=6)
        bx.plot(P[i, 0], P[i, 2], "^", color=c, ms=6)
    _finish(fig, ax, bx, d.r_B, d.r_P, "top view: base universal joints B (■), platform spherical joints P (▲)",
            f"side view: housing (thick), piston (thin), l_min each; z = {Z} m",
            f"Gough–Stewart joint layout: r_B = {d.r_B} m, r_P = {d.r_P} m, θ_B = {d.theta_B_deg:g}°, "
            f"θ_P = {d.theta_P_deg:g}°, l ∈ [{d.l_min}, {d.l_max}] m", out)


def delta_layout(out: Path) -> None:
    d, z = DELTA_DESIGN, -0.30
    pts = DELTA.joint_positions(d.params(), [0.0, 0.0, z, 0.0, 0.0, 0.0])[0]          # leg, (A, E, C), xyz
    fig, ax, bx = _figure(d.r_B, d.r_P)
    colours = ["C0", "C1", "C2"]
    for i, (A, E, C) in enumerate(pts):
        c = colours[i]
        for view, (a, b) in ((ax, (0, 1)), (bx, (0, 2))):
            view.plot([A[a], E[a]], [A[b], E[b]], "-", color=c, lw=2.5)
            view.plot([E[a], C[a]], [E[b], C[b]], "-", color=c, lw=1.0)
            view.plot(A[a], A[b], "s", color=c, ms=6)
            view.plot(E[a], E[b], "o", color=c, ms=4, mfc="white")
            view.plot(C[a], C[b], "^", color=c, ms=6)
        u = A[:2] / np.linalg.norm(A[:2])
        t = np.array([-u[1], u[0]])
        ax.annotate("", xy=A[:2] + 0.06 * t, xytext=A[:2], arrowprops=dict(arrowstyle="->", color="0.3"))
        ax.text(*(A[:2] + 0.08 * t), f"t{i + 1}", fontsize=7, ha="center", va="center", color="0.3")
        ax.annotate(f"A{i + 1}", A[:2], xytext=1.25 * A[:2] - 0.02 * t, ha="center", va="center", fontsize=8)
        ax.annotate(f"E{i + 1}", E[:2], xytext=E[:2] + 0.035 * u, ha="center", va="center", fontsize=8)
        ax.annotate(f"C{i + 1}", C[:2], xytext=0.55 * C[:2], ha="center", va="center", fontsize=8)
    _finish(fig, ax, bx, d.r_B, d.r_P, "top view: actuated joints A (■) with axes t, elbows E (○), platform C (▲)",
            f"side view (arms thick, forearms thin), platform at z = {z:.2f} m", f"Delta joint layout: r_B = "
            f"{d.r_B} m, r_P = {d.r_P} m, l_A = {d.l_A} m, l_B = {d.l_B} m (elbow-out branch)", out, z=z)


def main() -> None:
    hexa_layout(HERE / "hexa_joint_layout.png")
    gough_stewart_layout(HERE / "gough_stewart_joint_layout.png")
    delta_layout(HERE / "delta_joint_layout.png")


if __name__ == "__main__":
    main()
