"""The study's figures (matplotlib, one style)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hexa_sym.indices.constraints import ConstraintLimits
from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER
from hexa_sym.plotstyle import TABLE2_PRINTED, TABLE2_REEVALUATED
from hexa_sym.serialize import atomic_savefig
from hexa_sym.study.config import COLORS, COLUMN_WIDTH, PARAMS, PLANES


def mpl():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out: Path, stem: str, written: list[Path]) -> None:
    for ext in ("png", "pdf"):
        p = out / f"{stem}.{ext}"
        atomic_savefig(fig, p)            # never a truncated file (Ctrl-C halfway)
        written.append(p)
    mpl().close(fig)


def _plot_front_layers(ax, moba, eps, t2, *, label_points=True):
    if eps is not None and len(eps.F):
        Fe = eps.F[np.argsort(eps.F[:, 0])]
        ax.plot(Fe[:, 0], Fe[:, 1], "-D", color=COLORS["eps"], lw=0.7, ms=1.6, zorder=2,
                label=f"ε-IPOPT reference ({len(Fe)} pts)")
    ax.plot(moba.F[:, 0], moba.F[:, 1], "o", color=COLORS["moba"], ms=2.2, mew=0, alpha=0.85, zorder=3,
            label=f"MOBA, this work ({len(moba.F)} pts)")
    ax.plot(t2["eta_J_printed"], t2["eta_M_printed"], **TABLE2_PRINTED, zorder=4, label="Table 2, printed")
    ax.plot(t2["eta_J"], t2["eta_M"], **TABLE2_REEVALUATED, zorder=5, label="Table 2, re-evaluated")
    if label_points:
        for p, ej, em in zip(t2["point"], t2["eta_J_printed"], t2["eta_M_printed"]):
            off = {1: (1, -10), 60: (5, 2), 120: (5, 2)}.get(int(p))
            if off is not None:
                ax.annotate(str(p), (ej, em), xytext=off, textcoords="offset points", fontsize=6.5,
                            color=COLORS["paper"])


def fig_front(out, moba, eps, t2, written):
    plt = mpl()
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH, 2.6))
    _plot_front_layers(ax, moba, eps, t2)
    ax.set_xlabel(r"kinematic index $\eta_J$ [–]")
    ax.set_ylabel(r"dynamic index $\eta_M$ [–]")
    ax.legend(loc="lower left")
    ax.set_title("Pareto front, paper mode, 3³-node grid")
    _save(fig, out, "fig06_pareto_front", written)


def fig_params(out, moba, eps, t2, written):
    plt = mpl()
    for j, stem, label in PARAMS:
        fig, axs = plt.subplots(1, 2, figsize=(COLUMN_WIDTH, 1.9), sharey=True)
        for ax, k, xl in ((axs[0], 0, r"$\eta_J$ [–]"), (axs[1], 1, r"$\eta_M$ [–]")):
            if eps is not None and len(eps.F):
                o = np.argsort(eps.F[:, k])
                ax.plot(eps.F[o, k], eps.X[o, j], "-D", color=COLORS["eps"], lw=0.7, ms=1.6, label="ε-IPOPT")
            ax.plot(moba.F[:, k], moba.X[:, j], "o", color=COLORS["moba"], ms=2.2, mew=0, alpha=0.85,
                    label="MOBA")
            ax.plot(t2["eta_J_printed"] if k == 0 else t2["eta_M_printed"], t2["X"][:, j],
                    **TABLE2_PRINTED, label="Table 2, printed")
            ax.axhline(BOUNDS_UPPER[j], color="0.4", lw=0.6, ls="--")
            ax.set_xlabel(xl)
            ax.tick_params(axis="x", labelrotation=0)
            ax.locator_params(axis="x", nbins=4)
        lo = min(np.nanmin(moba.X[:, j]), np.nanmin(t2["X"][:, j]))
        hi = max(np.nanmax(moba.X[:, j]), np.nanmax(t2["X"][:, j]), BOUNDS_UPPER[j])
        pad = 0.08 * max(hi - lo, 1e-3 * (BOUNDS_UPPER[j] - BOUNDS_LOWER[j]))
        axs[0].set_ylim(lo - pad, hi + pad)
        axs[0].set_ylabel(label)
        axs[0].legend(loc="best")
        fig.tight_layout(w_pad=0.4)
        _save(fig, out, stem, written)


def fig_maps(out, maps, key, stem, label, design_label, written):
    plt = mpl()
    from matplotlib.ticker import MaxNLocator
    t = maps["t"] * 1000.0
    V = maps[key]
    vmin, vmax = float(np.nanmin(V)), float(np.nanmax(V))
    fig, axs = plt.subplots(1, 3, figsize=(COLUMN_WIDTH, 1.75), sharey=True)
    levels = np.linspace(vmin, vmax, 15)
    cs = None
    for k, (ax, z) in enumerate(zip(axs, PLANES)):
        v = V[k]
        cs = ax.contourf(t, t, v.T, levels=levels, cmap="viridis")
        ax.contour(t, t, v.T, levels=levels[::2], colors="white", linewidths=0.25, alpha=0.6)
        imax = np.unravel_index(np.nanargmax(v), v.shape)
        imin = np.unravel_index(np.nanargmin(v), v.shape)
        ax.plot(t[imax[0]], t[imax[1]], "^", color="white", mec="black", mew=0.4, ms=3.5, clip_on=False,
                zorder=5)
        ax.plot(t[imin[0]], t[imin[1]], "v", color="black", mec="white", mew=0.4, ms=3.5, clip_on=False,
                zorder=5)
        ax.set_aspect("equal")
        ax.grid(False)
        ax.set_title(f"z = {z:.2f} m\nmean {np.nanmean(v):.4f}", fontsize=6.5)
        ax.set_xticks([-40, 0, 40])
        ax.set_yticks([-40, 0, 40])
        ax.set_xlabel("x [mm]")
    axs[0].set_ylabel("y [mm]")
    cb = fig.colorbar(cs, ax=axs, orientation="horizontal", fraction=0.07, pad=0.32, aspect=40)
    cb.set_label(f"{label}   ({design_label}; ▲ max, ▼ min)", fontsize=6.5)
    cb.ax.tick_params(labelsize=6)
    cb.locator = MaxNLocator(6)
    cb.update_ticks()
    _save(fig, out, stem, written)


def fig_refinement(out, ref, written):
    plt = mpl()
    from matplotlib.lines import Line2D
    fig, axs = plt.subplots(1, 2, figsize=(COLUMN_WIDTH, 2.15), sharex=True)
    colours = ("#9467bd", COLORS["moba"], "#ff7f0e")
    for ax, key, lab in ((axs[0], "eta_J", r"$\eta_J$"), (axs[1], "eta_M", r"$\eta_M$")):
        R = ref["reference"][key]
        for i, (p, col) in enumerate(zip(ref["points"], colours)):
            dn = (ref["nodes"][key][:, i] / R[i] - 1) * 100
            dc = (ref["cells"][key][:, i] / R[i] - 1) * 100
            ax.plot(ref["nodes"]["n"], dn, "o-", color=col, ms=2.4, lw=0.8)
            ax.plot(ref["cells"]["n"], dc, "s--", color=col, ms=2.2, lw=0.7, mfc="none")
            if i == 1:
                j3 = ref["nodes"]["n"].index(3)
                ax.annotate("paper", (3, dn[j3]), xytext=(10, -12), textcoords="offset points", fontsize=6,
                            arrowprops=dict(arrowstyle="-", lw=0.5, color="0.3"))
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_xscale("log")
        ax.set_xticks([1, 3, 10, 30])
        ax.set_xticklabels(["1", "3", "10", "30"])
        ax.set_xlabel("points per axis n")
        ax.set_ylabel(f"{lab} − converged [%]")
    handles = [Line2D([], [], color=c, lw=0.8, label=f"Table 2 pt {p}") for p, c in zip(ref["points"], colours)]
    handles += [Line2D([], [], color="0.3", marker="o", ms=2.4, lw=0.8, label="n³ nodes"),
                Line2D([], [], color="0.3", marker="s", mfc="none", ms=2.2, lw=0.7, ls="--",
                       label="n³ cell centres")]
    fig.tight_layout(w_pad=0.6, rect=(0, 0.16, 1, 1))
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=6, columnspacing=1.0,
               bbox_to_anchor=(0.5, 0.0), title=f"converged integral: {ref['reference_grid']} Gauss rule",
               title_fontsize=6)
    _save(fig, out, "fig14_grid_refinement", written)


def fig_realistic(out, moba, eps, real, real_eps, written):
    plt = mpl()
    from matplotlib.ticker import MaxNLocator
    fig, axs = plt.subplots(1, 2, figsize=(COLUMN_WIDTH, 2.0))
    ax = axs[0]
    for r, e, col, ecol, lab in ((moba, eps, COLORS["moba"], COLORS["eps"], "paper mode"),
                                  (real, real_eps, COLORS["real"], COLORS["real_eps"], "realistic")):
        if e is not None and len(e.F):
            o = np.argsort(e.F[:, 0])
            ax.plot(e.F[o, 0], e.F[o, 1], "-D", color=ecol, lw=0.7, ms=1.6, label=f"{lab}, ε-IPOPT")
        if r is not None and len(r.F):
            ax.plot(r.F[:, 0], r.F[:, 1], "o", color=col, ms=2.0, mew=0, alpha=0.85, label=f"{lab}, MOBA")
    ax.set_xlabel(r"$\eta_J$ [–]")
    ax.set_ylabel(r"$\eta_M$ [–]")
    ax.xaxis.set_major_locator(MaxNLocator(3))
    handles, labels = ax.get_legend_handles_labels()
    ax = axs[1]
    for r, e, col, ecol in ((moba, eps, COLORS["moba"], COLORS["eps"]), (real, real_eps, COLORS["real"], COLORS["real_eps"])):
        if e is not None and len(e.F):
            o = np.argsort(e.F[:, 0])
            ax.plot(e.F[o, 0], e.X[o, 2], "-D", color=ecol, lw=0.7, ms=1.6)
        if r is not None and len(r.F):
            ax.plot(r.F[:, 0], r.X[:, 2], "o", color=col, ms=2.0, mew=0, alpha=0.85)
    # the realistic mode's platform-joint spacing limit s: 2 r_P sin((120° − θ_P)/2) ≥ s, at r_P's upper bound
    s_min = ConstraintLimits().min_joint_spacing
    th_max = 120.0 - 2 * math.degrees(math.asin(s_min / (2 * BOUNDS_UPPER[1])))
    ax.axhline(th_max, color="0.4", lw=0.6, ls=":")
    ax.text(0.03, (th_max - 107.0) / 14.5 + 0.05, f"joint spacing {s_min * 1e3:.0f} mm\nat $r_P$ = "
            f"{BOUNDS_UPPER[1]:g} m", transform=ax.transAxes, fontsize=5.5, va="bottom", color="0.25")
    ax.set_ylim(107.0, 121.5)
    ax.set_xlabel(r"$\eta_J$ [–]")
    ax.set_ylabel(r"$\theta_P$ [°]")
    ax.xaxis.set_major_locator(MaxNLocator(3))
    fig.tight_layout(w_pad=1.5, rect=(0, 0.12, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=6, bbox_to_anchor=(0.5, 0.0))
    _save(fig, out, "fig15_realistic_front", written)


