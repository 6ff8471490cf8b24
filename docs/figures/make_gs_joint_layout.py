"""Draw docs/figures/gough_stewart_joint_layout.png: the Gough–Stewart platform's joints, top and side view.

Run from the repository root:  python docs/figures/make_gs_joint_layout.py
The design is illustrative (inside the problem's bounds); the joints come from hexa_sym's numpy model of
the platform (gs_joints), with the platform at the centre of the task workspace and R = I.
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hexa_sym import GoughStewart  # noqa: E402
from hexa_sym.robots.gough_stewart.numpy_model import gs_joints  # noqa: E402

OUT = Path(__file__).with_name("gough_stewart_joint_layout.png")
DESIGN = GoughStewart(r_B=0.30, r_P=0.20, theta_B_deg=20.0, theta_P_deg=100.0, l_min=0.30, l_max=0.55)
Z = 0.30


def main() -> None:
    B, p = (a[0] for a in gs_joints(DESIGN.params()))
    P = p + np.array([0.0, 0.0, Z])
    colours = ["C0", "C0", "C1", "C1", "C2", "C2"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 4.4), gridspec_kw={"width_ratios": [1, 1.1]})
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(DESIGN.r_B * np.cos(t), DESIGN.r_B * np.sin(t), "k-", lw=0.6)
    ax.plot(DESIGN.r_P * np.cos(t), DESIGN.r_P * np.sin(t), "k--", lw=0.6)
    for i in range(6):
        c = colours[i]
        ax.plot([B[i, 0], P[i, 0]], [B[i, 1], P[i, 1]], "-", color=c, lw=1.6)
        ax.plot(*B[i, :2], "s", color=c, ms=6)
        ax.plot(*P[i, :2], "^", color=c, ms=6)
        ax.annotate(f"B{i + 1}", B[i, :2], xytext=(1.13 * B[i, 0], 1.13 * B[i, 1]), ha="center", va="center",
                    fontsize=8)
        ax.annotate(f"P{i + 1}", P[i, :2], xytext=(0.78 * P[i, 0], 0.78 * P[i, 1]), ha="center", va="center",
                    fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("top view: base universal joints B (■), platform spherical joints P (▲)", fontsize=8)
    for i in range(6):
        c = colours[i]
        d = P[i] - B[i]
        u = d / np.linalg.norm(d)
        H = B[i] + DESIGN.l_min * u          # housing end (starts at B_i)
        S = P[i] - DESIGN.l_min * u          # piston start (ends at P_i)
        bx.plot([B[i, 0], H[0]], [B[i, 2], H[2]], "-", color=c, lw=3.0)
        bx.plot([S[0], P[i, 0]], [S[2], P[i, 2]], "-", color=c, lw=1.2)
        bx.plot(B[i, 0], B[i, 2], "s", color=c, ms=6)
        bx.plot(P[i, 0], P[i, 2], "^", color=c, ms=6)
    bx.plot([-DESIGN.r_B, DESIGN.r_B], [0, 0], "k-", lw=0.8)
    bx.plot([-DESIGN.r_P, DESIGN.r_P], [Z, Z], "k-", lw=2)
    bx.add_patch(plt.Rectangle((-0.05, 0.25), 0.1, 0.1, fill=False, ls=":", ec="0.4"))
    bx.text(0.0, 0.357, "workspace", ha="center", fontsize=7, color="0.4")
    bx.set_aspect("equal")
    bx.set_xlabel("x [m]")
    bx.set_ylabel("z [m]")
    bx.set_title(f"side view: housing (thick), piston (thin), l_min each; z = {Z} m", fontsize=8)
    fig.suptitle(f"Gough–Stewart joint layout: r_B = {DESIGN.r_B} m, r_P = {DESIGN.r_P} m, "
                 f"θ_B = {DESIGN.theta_B_deg:g}°, θ_P = {DESIGN.theta_P_deg:g}°, "
                 f"l ∈ [{DESIGN.l_min}, {DESIGN.l_max}] m", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
