"""Ablation of hexa_sym's Bees Algorithm ("moba"): each idea switched off in turn, beside moba-paper and NSGA-II.

Every run goes through :func:`hexa_sym.optimize` (the runner's budget rules, n_threads=1) on the paper's
Hexa problem (grid "paper", constraint mode "paper").  The score of a run is the hypervolume of its
archive front (:func:`hexa_sym.optim.runs.runner.hypervolume`, reference point ``REF_POINT``) divided by the
hypervolume of a reference front: the CSV given with ``--reference`` (columns eta_J, eta_M, e.g. the
output of ``hexa reference``), or else the non-dominated union of NSGA-II runs of 50,000 evaluations
(``--ref-seeds``) and every front of this study.

Runs are cached in ``OUT/ablation_runs/`` (one .npz per configuration, budget and seed), so the script
can be stopped and re-run; ``--fresh`` ignores the cache.

Usage::

    nice python studies/optimisers/ablation.py --seeds 10 --budgets 5000,20000

writes ``OUT/ablation.md``, ``OUT/ablation.csv`` and ``OUT/ablation.png`` (OUT defaults to this folder).
"""
from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import time
from pathlib import Path

import numpy as np

import hexa_sym as hx
from hexa_sym.optim.benchmark.metrics import REF_POINT, hypervolume
from hexa_sym.serialize import csv_text, package_versions

HERE = Path(__file__).resolve().parent

#: Rows of the target comparison (run with --seeds-main seeds).
MAIN = ("moba", "NSGA-II")

#: Table 1 sizes for the "sizes follow the budget: off" row (n, m, nsp as the paper; e sites get nep = nsp).
TABLE1_SIZES = {"n": 150, "m": 70, "e": 17, "nep": 30, "nsp": 30, "n_scouts": 80}

#: (label, algo, options, what the row shows)
CONFIGS = [
    ("moba", "moba", {}, "hexa_sym's Bees Algorithm, every idea on"),
    ("sites by rank", "moba", {"site_selection": "population"},
     "sites chosen as in the paper: by rank and crowding among the last sites and scouts"),
    ("sites by crowding", "moba", {"site_selection": "crowding"},
     "sites from the archive by crowding distance instead of HV contribution"),
    ("equal recruitment", "moba", {"recruitment": "equal"}, "the same bees spread evenly over the sites"),
    ("fixed radius", "moba", {"adapt": False}, "every search uses the initial radius (no per-site adaptation)"),
    ("no growth", "moba", {"grow": 1.0}, "radii only shrink (successful bees inherit the radius unchanged)"),
    ("no abandonment", "moba", {"abandon": False}, "stagnating sites stay selectable"),
    ("Table 1 sizes", "moba", TABLE1_SIZES, "the paper's population sizes at every budget"),
    ("moba-paper", "moba-paper", {}, "the paper's algorithm and Table 1 parameters"),
    ("NSGA-II", "nsga2", {}, "pymoo's NSGA-II (pop 100), archive of every evaluated point"),
]


def run_cached(cache: Path, label: str, algo: str, opts: dict, budget: int, seed: int, fresh: bool) -> dict:
    """Front (eta), evaluations and wall time of one run, from the cache when present."""
    f = cache / f"{label.replace(' ', '_')}-{budget}-{seed}.npz"
    if f.exists() and not fresh:
        z = np.load(f)
        return {"F": z["F"], "n_evals": int(z["n_evals"]), "wall": float(z["wall"])}
    res = hx.optimize(algo, budget=budget, seed=seed, n_threads=1, **opts)
    np.savez(f, F=res.F, n_evals=res.n_evals, wall=res.wall_time)
    return {"F": res.F, "n_evals": res.n_evals, "wall": res.wall_time}


def nondominated(F: np.ndarray) -> np.ndarray:
    import moocore
    F = np.asarray(F, float).reshape(-1, 2)
    return F[moocore.is_nondominated(-F, keep_weakly=False)] if len(F) else F


def reference(args, cache: Path, fronts: list[np.ndarray]) -> tuple[np.ndarray, str]:
    if args.reference:
        import csv
        with open(args.reference) as fh:
            rows = list(csv.DictReader(fh))
        F = np.array([[float(r["eta_J"]), float(r["eta_M"])] for r in rows])
        return nondominated(F), f"the front in {Path(args.reference).name} ({len(F)} points)"
    extra = [run_cached(cache, "NSGA-II", "nsga2", {}, 50000, 1000 + s, args.fresh)["F"]
             for s in range(args.ref_seeds)]
    F = nondominated(np.vstack(extra + fronts))
    return F, (f"the non-dominated union of {args.ref_seeds} NSGA-II runs of 50,000 evaluations "
               f"(seeds 1000-{999 + args.ref_seeds}) and every front of this study ({len(F)} points)")


def plot(path: Path, table: dict, budgets: list[int]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = [c[0] for c in CONFIGS if c[0] in table]
    fig, axes = plt.subplots(1, len(budgets), figsize=(5.2 * len(budgets), 4.4), sharey=True, squeeze=False)
    for ax, b in zip(axes[0], budgets):
        for i, lab in enumerate(labels):
            gap = np.maximum(1.0 - table[lab][b]["ratios"], 1e-7)
            ax.plot(gap, np.full(len(gap), i), "o", color="#1f77b4" if lab != "NSGA-II" else "#d62728",
                    alpha=0.5, ms=4, mew=0)
            ax.plot(np.median(gap), i, "|", color="black", ms=14, mew=2)
        ax.set_xscale("log")
        ax.set_title(f"{b:,} evaluations")
        ax.set_xlabel("1 − HV / HV(reference)   (left is better)")
        ax.grid(True, which="both", axis="x", alpha=0.3)
    axes[0][0].set_yticks(range(len(labels)), labels)
    axes[0][0].invert_yaxis()
    fig.suptitle("Bees Algorithm ablation: each idea switched off in turn (dots: seeds, bar: median)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 of the ablation rows (default 5)")
    ap.add_argument("--seeds-main", type=int, default=10,
                    help="seeds 0..N-1 of the moba and NSGA-II rows, the target comparison (default 10)")
    ap.add_argument("--budgets", default="5000,20000")
    ap.add_argument("--only", default=None, help="comma-separated labels to run (default: all)")
    ap.add_argument("--reference", default=None, help="CSV with eta_J, eta_M columns (e.g. hexa reference)")
    ap.add_argument("--ref-seeds", type=int, default=3)
    ap.add_argument("--out", default=str(HERE))
    ap.add_argument("--fresh", action="store_true", help="ignore cached runs")
    args = ap.parse_args(argv)
    out = Path(args.out)
    cache = out / "ablation_runs"
    cache.mkdir(parents=True, exist_ok=True)
    budgets = [int(b) for b in args.budgets.split(",")]
    only = None if args.only is None else set(args.only.split(","))
    configs = [c for c in CONFIGS if only is None or c[0] in only]
    load0, t0 = os.getloadavg(), time.time()
    runs = {}
    n_seeds = {c[0]: args.seeds_main if c[0] in MAIN else args.seeds for c in configs}
    for label, algo, opts, _ in sorted(configs, key=lambda c: c[0] not in MAIN):
        for b in budgets:
            for s in range(n_seeds[label]):
                runs[label, b, s] = run_cached(cache, label, algo, opts, b, s, args.fresh)
            print(f"{label:18s} {b:6d}: done {n_seeds[label]} seeds ({time.time() - t0:.0f} s)", flush=True)
    ref, ref_text = reference(args, cache, [r["F"] for r in runs.values()])
    hv_ref = hypervolume(ref)
    table: dict = {}
    rows = []
    for label, algo, opts, _ in configs:
        table[label] = {}
        for b in budgets:
            rs = [runs[label, b, s] for s in range(n_seeds[label])]
            ratios = np.array([hypervolume(r["F"]) / hv_ref for r in rs])
            table[label][b] = {"ratios": ratios, "n_seeds": len(rs), "n_front": np.median([len(r["F"]) for r in rs]),
                               "n_evals": max(r["n_evals"] for r in rs),
                               "wall": np.median([r["wall"] for r in rs])}
            rows += [[label, b, s, r["n_evals"], len(r["F"]), hypervolume(r["F"]) / hv_ref, r["wall"]]
                     for s, r in enumerate(rs)]
    (out / "ablation.csv").write_text(csv_text(["config", "budget", "seed", "n_evals", "n_front", "hv_ratio",
                                                "wall_time_s"], rows))
    plot(out / "ablation.png", table, budgets)
    load1 = os.getloadavg()
    write_md(out / "ablation.md", configs, table, budgets, args, ref_text, hv_ref, load0, load1, time.time() - t0)
    print((out / "ablation.md").read_text())
    return 0


def write_md(path, configs, table, budgets, args, ref_text, hv_ref, load0, load1, elapsed) -> None:
    ver = package_versions()
    head = "| configuration | what changes | seeds | " + " | ".join(
        f"{b:,} median | {b:,} worst | {b:,} front | {b:,} time [s]" for b in budgets) + " |"
    sep = "|---|---|---:|" + "---:|---:|---:|---:|" * len(budgets)
    lines = [
        "# Bees Algorithm ablation",
        "",
        "Hypervolume of each run's archive front divided by the reference front's (1 = as good as the "
        "reference), seeds 0, 1, … (count in the table), on the paper's Hexa problem "
        "(grid `paper`, constraint mode `paper`). Each `moba` row below the first switches one idea off; "
        "`moba-paper` and NSGA-II are the yardsticks. Front = median number of points; time = median wall "
        "time of one run (n_threads = 1).",
        "",
        head, sep,
    ]
    for label, _, _, what in configs:
        cells = []
        for b in budgets:
            t = table[label][b]
            cells.append(f"{np.median(t['ratios']):.5f} | {t['ratios'].min():.5f} | {int(t['n_front'])} | "
                         f"{t['wall']:.1f}")
        lines.append(f"| {label} | {what} | {table[label][budgets[0]]['n_seeds']} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "![ablation](ablation.png)",
        "",
        "## How it was produced",
        "",
        f"- Command: `nice python studies/optimisers/ablation.py --seeds {args.seeds} --seeds-main "
        f"{args.seeds_main} --budgets "
        f"{','.join(map(str, budgets))}`" + (f" --reference {Path(args.reference).name}" if args.reference else ""),
        f"- Reference front: {ref_text}; HV = {hv_ref:.9g} with reference point (η_J, η_M) = "
        f"({-REF_POINT[0]:.2f}, {-REF_POINT[1]:.3f}).",
        f"- Machine: {platform.machine()}, {os.cpu_count()} CPUs, {platform.platform()}; Python "
        f"{platform.python_version()}; " + ", ".join(f"{k} {v}" for k, v in ver.items() if v) + ".",
        f"- Load average (1, 5, 15 min) of the last invocation at start {tuple(round(x, 1) for x in load0)}, "
        f"at end {tuple(round(x, 1) for x in load1)} (runs computed by earlier invocations come from the "
        "cache). The machine was shared, so wall times are indicative only; the HV ratios do not depend "
        "on the load.",
        f"- Generated {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC in {elapsed / 60:.0f} min "
        "(cached runs are not recomputed).",
        "- Per-run numbers: `ablation.csv`.",
        "",
    ]
    path.write_text("\n".join(lines))


if __name__ == "__main__":
    raise SystemExit(main())
