"""The study's tables: table2.csv/.md, and the fronts it plots as CSV."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from hexa_sym.robots.hexa.paper import TABLE2
from hexa_sym.serialize import atomic_write_text, csv_text
from hexa_sym.study.compute import front_positions


def table2_rows(moba, t2) -> tuple[list[dict], list[dict]]:
    pos = front_positions(len(moba.F))
    ours = []
    for o, p in pos:
        i = o - 1
        row = TABLE2[TABLE2[:, 0] == p][0]
        ours.append({"table": "our_front", "point": o, "paper_point": p,
                     "eta_J": moba.F[i, 0], "eta_M": moba.F[i, 1],
                     **{n: moba.X[i, j] for j, n in enumerate(("r_B", "r_P", "theta_P_deg", "l1", "l2"))},
                     "eta_J_printed": row[1], "eta_M_printed": row[2],
                     "dev_eta_J_pct": (moba.F[i, 0] / row[1] - 1) * 100,
                     "dev_eta_M_pct": (moba.F[i, 1] / row[2] - 1) * 100})
    paper = []
    for k, p in enumerate(t2["point"]):
        paper.append({"table": "paper_reevaluated", "point": int(p), "paper_point": int(p),
                      "eta_J": t2["eta_J"][k], "eta_M": t2["eta_M"][k],
                      **{n: t2["X"][k, j] for j, n in enumerate(("r_B", "r_P", "theta_P_deg", "l1", "l2"))},
                      "eta_J_printed": t2["eta_J_printed"][k], "eta_M_printed": t2["eta_M_printed"][k],
                      "dev_eta_J_pct": t2["dev_J_pct"][k], "dev_eta_M_pct": t2["dev_M_pct"][k]})
    return ours, paper


_CSV_COLS = ("table", "point", "paper_point", "eta_J", "eta_M", "r_B", "r_P", "theta_P_deg", "l1", "l2",
             "eta_J_printed", "eta_M_printed", "dev_eta_J_pct", "dev_eta_M_pct")


def write_tables(out: Path, ours: list[dict], paper: list[dict], n_front: int, written: list[Path]):
    p = out / "table2.csv"
    with p.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=_CSV_COLS)
        w.writeheader()
        for r in ours + paper:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], (float, np.floating)) else r[k]) for k in _CSV_COLS})
    written.append(p)
    lines = [
        "# Table 2 — selected points of the Pareto front",
        "",
        f"## (a) This work: first, middle and last points of our MOBA front ({n_front} points, numbered by "
        "decreasing η_M as in the paper)",
        "",
        "| pt | η_J | η_M | r_B (m) | r_P (m) | θ_P (°) | l1 (m) | l2 (m) | paper pt | paper η_J | paper η_M |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in ours:
        lines.append(f"| {r['point']} | {r['eta_J']:.4f} | {r['eta_M']:.4f} | {r['r_B']:.4f} | {r['r_P']:.4f} | "
                     f"{r['theta_P_deg']:.4f} | {r['l1']:.4f} | {r['l2']:.4f} | {r['paper_point']} | "
                     f"{r['eta_J_printed']:.4f} | {r['eta_M_printed']:.4f} |")
    lines += [
        "",
        "## (b) The paper's nine designs re-evaluated by hexa_sym (3×3×3-node grid, paper mode)",
        "",
        "| pt | r_B (m) | r_P (m) | θ_P (°) | l1 (m) | l2 (m) | η_J printed | η_J ours | Δ (%) | η_M printed | "
        "η_M ours | Δ (%) |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in paper:
        lines.append(f"| {r['point']} | {r['r_B']:.4f} | {r['r_P']:.4f} | {r['theta_P_deg']:.4f} | {r['l1']:.4f} | "
                     f"{r['l2']:.4f} | {r['eta_J_printed']:.4f} | {r['eta_J']:.5f} | {r['dev_eta_J_pct']:+.3f} | "
                     f"{r['eta_M_printed']:.4f} | {r['eta_M']:.5f} | {r['dev_eta_M_pct']:+.3f} |")
    lines.append("")
    p = out / "table2.md"
    p.write_text("\n".join(lines), encoding="utf-8")
    written.append(p)




#: Columns of the front CSVs: the design, then its global indices (paper grid, the study's mode).
FRONT_CSV_COLUMNS = ("r_B", "r_P", "theta_P_deg", "l1", "l2", "eta_J", "eta_M")
#: Columns of ``table2_reevaluated.csv``.
TABLE2_CSV_COLUMNS = ("point", "r_B", "r_P", "theta_P_deg", "l1", "l2", "eta_J", "eta_M", "eta_J_printed",
                      "eta_M_printed")


def write_fronts(out: Path, fronts: dict, t2: dict, written: list[Path]) -> None:
    """Write the fronts the figures plot as CSV (exact doubles), so they can be reused.

    Parameters
    ----------
    out : Path
        The study folder.
    fronts : dict of str to OptimizeResult
        File stem -> result; each gets ``STEM.csv`` with :data:`FRONT_CSV_COLUMNS`, one row per front point
        (``X`` (k, 5) [m, m, deg, m, m] and ``F`` (k, 2) [η_J, η_M], sorted by decreasing η_M).
    t2 : dict
        :func:`~hexa_sym.study.compute.table2_reevaluated`; written as ``table2_reevaluated.csv``
        (:data:`TABLE2_CSV_COLUMNS`).
    written : list of Path
        Appended with the files written.
    """
    for stem, res in fronts.items():
        rows = np.hstack([res.X, res.F]).tolist() if len(res.F) else []
        p = out / f"{stem}.csv"
        atomic_write_text(p, csv_text(FRONT_CSV_COLUMNS, rows))
        written.append(p)
    rows = [[int(pt), *t2["X"][k], t2["eta_J"][k], t2["eta_M"][k], t2["eta_J_printed"][k], t2["eta_M_printed"][k]]
            for k, pt in enumerate(t2["point"])]
    p = out / "table2_reevaluated.csv"
    atomic_write_text(p, csv_text(TABLE2_CSV_COLUMNS, rows))
    written.append(p)
