"""Configuration of the paper study: figure names, plot style, study sizes (FULL, QUICK)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


from hexa_sym.errors import InvalidOptionError
from hexa_sym.validators import is_int

#: Figure file stems, in the order they are written.
FIGURES = ("fig06_pareto_front", "fig07_r_B", "fig08_r_P", "fig09_theta_P", "fig10_l1", "fig11_l2",
           "fig12_inv_kJ_planes", "fig13_inv_kM_planes", "fig14_grid_refinement", "fig15_realistic_front")

#: Column width of a two-column paper [in]; every figure is this wide.
COLUMN_WIDTH = 3.5

#: The one style of every figure (matplotlib rcParams, applied with ``rc_context``).
STYLE: dict[str, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 6.5,
    "legend.frameon": False,
    "legend.handlelength": 1.6,
    "axes.linewidth": 0.6,
    "axes.grid": True,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.35,
    "lines.linewidth": 1.0,
    "lines.markersize": 3.0,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.major.size": 2.5,
    "ytick.major.size": 2.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "mathtext.fontset": "dejavusans",
    "savefig.dpi": 200,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
    "figure.dpi": 100,
    "pdf.fonttype": 42,
}

#: Colours / markers used consistently: MOBA, ε-IPOPT, the paper's printed points, the paper's designs
#: re-evaluated, the realistic-mode front.
COLORS = {"moba": "#1f77b4", "eps": "black", "paper": "#d62728", "reeval": "#d62728", "real": "#2ca02c",
      "real_eps": "#145214"}

#: Design parameters of Figs. 7–11: (column of X, file stem, axis label).
PARAMS = (
    (0, "fig07_r_B", r"$r_B$ [m]"),
    (1, "fig08_r_P", r"$r_P$ [m]"),
    (2, "fig09_theta_P", r"$\theta_P$ [°]"),
    (3, "fig10_l1", r"$l_1$ [m]"),
    (4, "fig11_l2", r"$l_2$ [m]"),
)

PLANES = (0.25, 0.30, 0.35)
HALF = 0.05


@dataclass(frozen=True)
class StudyConfig:
    """Sizes of one study run.

    Attributes
    ----------
    budget : evaluation cap of the paper-mode MOBA run (it stops earlier at ``n_nondominated``)
    n_nondominated : MOBA stops once its archive holds this many non-dominated designs (the paper: 120)
    eps_levels, eps_sweep : ε-IPOPT reference front (levels per sweep; "eta_M" or "both")
    realistic_budget, realistic_eps_levels : the same for the realistic-mode front (Fig. 15)
    map_n : nodes per axis of each plane of Figs. 12–13 (odd, so the centre is a node)
    refine_nodes, refine_cells : grid sizes n of Fig. 14 (n³ nodes; n³ cell centres)
    reference_grid : the converged integral of Fig. 14
    moba : extra MOBA options for :func:`hexa_sym.optim.optimize` (none: the paper's Table 1)
    """

    budget: int = 200_000
    n_nondominated: int = 120
    eps_levels: int = 25
    eps_sweep: str = "both"
    realistic_budget: int = 120_000
    realistic_eps_levels: int = 20
    map_n: int = 41
    refine_nodes: tuple[int, ...] = (2, 3, 4, 5, 7, 9, 11, 15, 21, 31, 41)
    refine_cells: tuple[int, ...] = (1, 2, 3, 4, 6, 8, 11, 16, 24, 32)
    reference_grid: str = "gauss:20"
    moba: dict = field(default_factory=dict)

    def __post_init__(self):
        for f in ("budget", "n_nondominated", "eps_levels", "realistic_budget", "realistic_eps_levels",
                  "map_n"):
            v = getattr(self, f)
            if not is_int(v, 1):
                raise InvalidOptionError(f"study option {f} must be a positive integer, got {v!r}")
        if self.eps_levels < 2 or self.realistic_eps_levels < 2:
            raise InvalidOptionError("eps_levels and realistic_eps_levels must be at least 2")
        if self.map_n < 3 or self.map_n % 2 == 0:
            raise InvalidOptionError(f"map_n must be odd and at least 3 (the centre must be a node), got "
                                     f"{self.map_n}")
        if self.eps_sweep not in ("eta_M", "both"):
            raise InvalidOptionError(f"eps_sweep must be 'eta_M' or 'both', got {self.eps_sweep!r}")
        if 3 not in self.refine_nodes:
            raise InvalidOptionError("refine_nodes must include 3 (the paper's grid)")


#: Paper-size run: Table 1 MOBA until 120 non-dominated designs (capped), fine maps, 25-level ε sweeps.
FULL = StudyConfig()
#: Well under two minutes on two cores: the same paper-mode MOBA rule (it stops at 120 designs, ~52,000
#: evaluations), fewer ε levels, a smaller realistic-mode budget, coarser maps and refinement.
QUICK = StudyConfig(budget=60_000, eps_levels=8, eps_sweep="eta_M", realistic_budget=30_000,
                    realistic_eps_levels=6, map_n=31, refine_nodes=(2, 3, 5, 7, 11, 15, 21, 31),
                    refine_cells=(1, 2, 4, 8, 16, 32), reference_grid="gauss:16")


