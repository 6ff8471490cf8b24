"""Draw docs/figures/hexa_joint_layout.png: the Hexa's joint layout, top and side view.

Run from the repository root:  python docs/figures/make_joint_layout.py
The design is illustrative (θ_P = 50°, so the six platform joints are visibly apart); the geometry comes
from hexa_sym's numpy model (numpy_geometry), at the centre of the paper's workspace with R = I.
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hexa_sym import Design  # noqa: E402
from hexa_sym.robots.hexa.numpy_model import numpy_geometry  # noqa: E402

OUT = Path(__file__).with_name("hexa_joint_layout.png")
DESIGN = Design(r_B=0.20, r_P=0.12, theta_P_deg=50.0, l1=0.22, l2=0.40)
POSE = np.array([0.0, 0.0, 0.30, 0.0, 0.0, 0.0])


def main() -> None:
    g = numpy_geometry(DESIGN.params(), POSE)
    B, U, P, e = g["B"][0, 0], g["U"][0, 0], g["P"][0, 0], g["e"][0, 0]
    colours = ["C0", "C0", "C1", "C1", "C2", "C2"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 4.4), gridspec_kw={"width_ratios": [1, 1.1]})
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(DESIGN.r_B * np.cos(t), DESIGN.r_B * np.sin(t), "k-", lw=0.6)
    ax.plot(DESIGN.r_P * np.cos(t), DESIGN.r_P * np.sin(t), "k--", lw=0.6)
    for i in range(6):
        c = colours[i]
        ax.plot([B[i, 0], U[i, 0]], [B[i, 1], U[i, 1]], "-", color=c, lw=2.5)
        ax.plot([U[i, 0], P[i, 0]], [U[i, 1], P[i, 1]], "-", color=c, lw=1.0)
        ax.plot(*B[i, :2], "s", color=c, ms=6)
        ax.plot(*U[i, :2], "o", color=c, ms=4, mfc="white")
        ax.plot(*P[i, :2], "^", color=c, ms=6)
        ax.annotate(f"B{i + 1}", B[i, :2], xytext=(1.14 * B[i, 0], 1.14 * B[i, 1]), ha="center", va="center",
                    fontsize=8)
        ax.annotate(f"P{i + 1}", P[i, :2], xytext=(0.72 * P[i, 0], 0.72 * P[i, 1]), ha="center", va="center",
                    fontsize=8)
    for k, psi in enumerate((0, 120, -120)):
        ps = np.radians(psi)
        i = 2 * k
        mid = (B[i] + B[i + 1]) / 2
        ax.annotate("", xy=mid[:2] + 0.06 * np.array([np.cos(ps), np.sin(ps)]), xytext=mid[:2],
                    arrowprops=dict(arrowstyle="->", color="0.3"))
        ax.text(*(mid[:2] + 0.085 * np.array([np.cos(ps), np.sin(ps)])), f"e (ψ={psi}°)", fontsize=7,
                ha="center", va="center", color="0.3")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("top view: base joints B (■), universal U (○), platform P (▲)", fontsize=8)
    for i in range(6):
        c = colours[i]
        bx.plot([B[i, 0], U[i, 0]], [B[i, 2], U[i, 2]], "-", color=c, lw=2.5)
        bx.plot([U[i, 0], P[i, 0]], [U[i, 2], P[i, 2]], "-", color=c, lw=1.0)
        bx.plot(B[i, 0], B[i, 2], "s", color=c, ms=6)
        bx.plot(U[i, 0], U[i, 2], "o", color=c, ms=4, mfc="white")
        bx.plot(P[i, 0], P[i, 2], "^", color=c, ms=6)
    bx.plot([-DESIGN.r_B, DESIGN.r_B], [0, 0], "k-", lw=0.8)
    bx.plot([-DESIGN.r_P, DESIGN.r_P], [POSE[2], POSE[2]], "k-", lw=2)
    bx.add_patch(plt.Rectangle((-0.05, 0.25), 0.1, 0.1, fill=False, ls=":", ec="0.4"))
    bx.text(0.0, 0.357, "workspace", ha="center", fontsize=7, color="0.4")
    bx.set_aspect("equal")
    bx.set_xlabel("x [m]")
    bx.set_ylabel("z [m]")
    bx.set_title("side view (arms thick, rods thin), platform at z = 0.30 m", fontsize=8)
    fig.suptitle(f"Hexa joint layout: r_B = {DESIGN.r_B} m, r_P = {DESIGN.r_P} m, θ_P = {DESIGN.theta_P_deg:g}° "
                 f"(θ_B = {DESIGN.theta_B_deg:.1f}°), l1 = {DESIGN.l1} m, l2 = {DESIGN.l2} m", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
