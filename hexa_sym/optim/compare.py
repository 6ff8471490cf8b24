"""Compare the optimisers at equal evaluation budgets over seeds (hypervolume, IGD+, evaluations, time).

:func:`compare` runs every optimiser of ``algos`` for every seed through :func:`hexa_sym.optim.runner.optimize`
(each run in its own resumable run directory ``out/runs/<algo>-seed<seed>``; the deterministic "eps-ipopt"
runs once, in ``out/runs/eps-ipopt``), then scores every final front against the *union reference front*,
the non-dominated union of all final fronts of this comparison.

Indicators (both from moocore, in pymoo's minimised objectives f = (−η_J, −η_M))
------------------------------------------------------------------------------
* **Hypervolume** ``hv``: :func:`moocore.hypervolume` of the raw objectives with the fixed reference point
  :data:`hexa_sym.optim.runner.REF_POINT` (−0.40, −0.060), the same as in every run's history, so the numbers
  are comparable across comparisons and with the Table 2 row. ``hv_rel`` = hv / hv(union reference front).
  (A per-objective affine normalisation would multiply all hypervolumes by one constant, so the ratios do not
  depend on it.)
* **IGD+** ``igd_plus``: :func:`moocore.igd_plus` after normalising every objective by the union reference
  front's range, z = (f − ideal) / (nadir − ideal), ideal and nadir taken over the union reference front
  (an objective of zero range is left unscaled). IGD+ = 0 means the front weakly dominates the whole reference
  front; 1 is of the order of the front's extent.

Outputs in ``out``: ``compare.csv`` (one row per algo × seed), ``compare.md`` (mean ± std per algo, plus the
paper's Table 2 points re-evaluated by our model and the union reference front as reference rows, and the
targets of the comparison), ``reference_front.csv``, ``fronts.png`` (fronts overlaid with the Table 2 points)
and ``hv_vs_evals.png`` (hypervolume against evaluations, median and min–max band over the seeds).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

import moocore
import numpy as np

from ..distributed import run_tasks
from ..serialize import csv_text
from ..errors import InvalidOptionError
from ..paper import TABLE2
from ..problem import HexaProblem
from .result import OptimizeResult
from .runner import ALGOS, DEFAULT_BUDGET, MANIFEST, REF_POINT, _atomic_write_text, hypervolume, optimize

__all__ = ["compare", "CompareResult", "igd_plus", "union_front", "COMPARE_COLUMNS"]

log = logging.getLogger(__name__)

COMPARE_COLUMNS = ("algo", "seed", "n_evals", "wall_time", "n_gen", "n_front", "hv", "hv_rel", "igd_plus",
                   "best_eta_J", "best_eta_M", "run_dir")

_LABELS = {"moba": "MOBA", "nsga2": "NSGA-II", "eps-ipopt": "ε-IPOPT"}
_COLORS = {"moba": "tab:blue", "nsga2": "tab:orange", "eps-ipopt": "tab:green"}


@dataclass
class CompareResult:
    """Outcome of :func:`compare`.

    Attributes
    ----------
    rows : one dict per algo × seed (keys :data:`COMPARE_COLUMNS`)
    summary : one dict per algo: n_runs and mean/std/min/max of n_evals, wall_time, n_front, hv, hv_rel,
        igd_plus
    reference_front : (k, 2) union reference front as positive (η_J, η_M), sorted by decreasing η_M
    table2 : the paper's Table 2 points re-evaluated by our model: ``F`` (9, 2) positive, ``feasible`` (9,),
        ``hv``, ``hv_rel``, ``igd_plus``
    union_hv : hypervolume of the union reference front
    normalisation : ``ideal`` and ``nadir`` (minimised objectives) used for IGD+
    results : {(algo, seed): OptimizeResult}
    files : {name: path} of the files written
    """

    rows: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    reference_front: np.ndarray
    table2: dict[str, Any]
    union_hv: float
    normalisation: dict[str, np.ndarray]
    results: dict[tuple[str, int | None], OptimizeResult] = field(repr=False, default_factory=dict)
    files: dict[str, Path] = field(default_factory=dict)


def union_front(fronts: Iterable[np.ndarray]) -> np.ndarray:
    """Non-dominated distinct union of fronts given as positive (η_J, η_M), sorted by decreasing η_M."""
    F = [np.asarray(f, float).reshape(-1, 2) for f in fronts]
    F = np.vstack(F) if F else np.zeros((0, 2))
    if len(F) == 0:
        return F
    F = F[moocore.is_nondominated(-F, keep_weakly=False)]
    return F[np.lexsort((F[:, 0], -F[:, 1]))]


def _normaliser(ref_front_eta: np.ndarray):
    f = -np.asarray(ref_front_eta, float).reshape(-1, 2)
    ideal, nadir = f.min(axis=0), f.max(axis=0)
    span = np.where(nadir - ideal > 0, nadir - ideal, 1.0)
    return ideal, nadir, span


def igd_plus(front_eta: np.ndarray, ref_front_eta: np.ndarray) -> float:
    """IGD+ (moocore) of a front against a reference front, both positive (η_J, η_M), normalised as stated
    in the module docstring (by the reference front's ideal–nadir range). ``inf`` for an empty front."""
    front = np.asarray(front_eta, float).reshape(-1, 2)
    if len(front) == 0:
        return math.inf
    ideal, _, span = _normaliser(ref_front_eta)
    z = (-front - ideal) / span
    zr = (-np.asarray(ref_front_eta, float).reshape(-1, 2) - ideal) / span
    return float(moocore.igd_plus(z, ref=zr))


def _seeds(seeds) -> list[int]:
    if isinstance(seeds, (int, np.integer)):
        seeds = range(int(seeds))
    out = [int(s) for s in seeds]
    if not out:
        raise InvalidOptionError("compare needs at least one seed")
    if len(set(out)) != len(out):
        raise InvalidOptionError(f"duplicate seeds in {out}")
    return out


def _stats(v) -> dict[str, float]:
    a = np.asarray([x for x in v if x is not None and np.isfinite(x)], float)
    if a.size == 0:
        return {"mean": math.nan, "std": math.nan, "min": math.nan, "max": math.nan, "median": math.nan}
    return {"mean": float(a.mean()), "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
            "min": float(a.min()), "max": float(a.max()), "median": float(np.median(a))}


def run_or_resume(algo: str, budget: int, run_dir, **args) -> OptimizeResult:
    """One run of a comparison: started in ``run_dir``, or resumed there if it holds a manifest.

    The unit of work of :func:`compare` (a Dask task when compare has an executor): a task retried after
    its worker died resumes the run from its last checkpoint and ends with the same front.
    """
    rd = Path(run_dir)
    if (rd / MANIFEST).exists():
        log.info("compare: %s exists, resuming (returns at once if finished)", rd)
        return optimize(algo, budget, resume=rd, **args)
    log.info("compare: running %s", rd.name)
    return optimize(algo, budget, out=rd, **args)


def _run_all(algos, seed_list, budget, runs_dir: Path, options, executor, **kw) -> dict:
    keys, jobs = [], []
    for algo in algos:
        for seed in ([None] if algo == "eps-ipopt" else seed_list):
            name = "eps-ipopt" if seed is None else f"{algo}-seed{seed}"
            args = dict(kw, **options.get(algo, {}))
            if seed is not None:
                args["seed"] = seed
            if executor is not None:
                args["progress"] = False       # a worker's bars would go to its own stderr
            keys.append((algo, seed))
            rd = runs_dir / name if executor is None else (runs_dir / name).resolve()   # workers' cwd differs
            jobs.append(dict(args, algo=algo, budget=budget, run_dir=str(rd)))
    names = [Path(j["run_dir"]).name for j in jobs]
    out = run_tasks(executor, run_or_resume, jobs, names, progress=kw.get("progress", False) and
                    executor is not None, desc="compare", logger=log)
    results = dict(zip(keys, out))
    for name, res in zip(names, out):
        log.info("compare: %s: front %d, %d evals, HV %.6g, %.1f s", name, len(res.F), res.n_evals,
                 hypervolume(res.F), res.wall_time)
    return results


def compare(budget: int = DEFAULT_BUDGET, seeds=range(10), algos=ALGOS, out="compare", grid="paper",
            mode="paper", n_threads: int = 1, backend: str = "compiled",
            options: Mapping[str, Mapping[str, Any]] | None = None, progress: bool = False,
            plots: bool = True, executor=None) -> CompareResult:
    """Run ``algos`` × ``seeds`` at an equal evaluation budget and score them (see module docstring).

    Parameters
    ----------
    budget : int
        Evaluation budget of every run ("eps-ipopt" records its own count).
    seeds : int or iterable of int
        Seeds of the stochastic optimisers (an int K means ``range(K)``).
    algos : sequence of {"moba", "nsga2", "eps-ipopt"}
    out : path
        Output folder; run directories go to ``out/runs/``. Re-running with the same ``out`` skips finished
        runs and resumes interrupted ones (a run whose manifest disagrees with the arguments is an error).
    grid, mode, n_threads, backend
        As in :func:`hexa_sym.optim.runner.optimize`.
    options : {algo: {option: value}}, optional
        Per-optimiser options passed to :func:`optimize` (e.g. ``{"moba": {"n_nondominated": 120}}``).
    progress : bool
        Progress bars (stderr).
    plots : bool
        Write ``fronts.png`` and ``hv_vs_evals.png``.
    executor : distributed.Client, optional
        Run every (algo, seed) as one Dask task on this client's workers (:mod:`hexa_sym.distributed`;
        the same fronts as local runs). ``out`` must be on a file system the workers share.

    Returns
    -------
    CompareResult
    """
    algos = tuple(algos)
    bad = [a for a in algos if a not in ALGOS]
    if bad or not algos:
        raise InvalidOptionError(f"unknown algo(s) {bad} for compare; choose from {', '.join(ALGOS)}")
    if len(set(algos)) != len(algos):
        raise InvalidOptionError(f"duplicate algos in {algos}")
    options = {k: dict(v) for k, v in (options or {}).items()}
    extra = sorted(set(options) - set(algos))
    if extra:
        raise InvalidOptionError(f"options given for algos not compared: {', '.join(extra)}")
    seed_list = _seeds(seeds)
    if out is None:
        raise InvalidOptionError("compare needs an output folder (out)")
    out = Path(out)
    runs_dir = out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)

    results = _run_all(algos, seed_list, budget, runs_dir, options, executor, grid=grid, mode=mode,
                       backend=backend, n_threads=n_threads, progress=progress)

    # ------------------------------------------------------------------ reference and indicators
    ref_front = union_front(r.F for r in results.values())
    union_hv = hypervolume(ref_front)
    ideal, nadir, _ = _normaliser(ref_front) if len(ref_front) else (np.full(2, np.nan),) * 3
    problem = HexaProblem(grid=grid, mode=mode, backend=backend, n_threads=n_threads)
    F2, G2, _ = problem.evaluate_designs(TABLE2[:, 3:])
    F2 = -F2
    feas2 = (G2 <= 0).all(axis=1)
    t2 = {"F": F2, "feasible": feas2, "hv": hypervolume(F2[feas2]),
          "igd_plus": igd_plus(F2[feas2], ref_front) if len(ref_front) else math.nan}
    t2["hv_rel"] = t2["hv"] / union_hv if union_hv > 0 else math.nan
    if not feas2.all():
        log.warning("compare: Table 2 points %s are infeasible in mode %r; left out of their HV/IGD+",
                    TABLE2[~feas2, 0].astype(int).tolist(), mode)

    rows = []
    for (algo, seed), r in results.items():
        hv = hypervolume(r.F)
        rows.append({"algo": algo, "seed": "" if seed is None else seed, "n_evals": r.n_evals,
                     "wall_time": r.wall_time, "n_gen": r.info.get("n_gen", len(r.history)),
                     "n_front": len(r.F), "hv": hv, "hv_rel": hv / union_hv if union_hv > 0 else math.nan,
                     "igd_plus": igd_plus(r.F, ref_front) if len(ref_front) else math.nan,
                     "best_eta_J": float(r.F[:, 0].max()) if len(r.F) else math.nan,
                     "best_eta_M": float(r.F[:, 1].max()) if len(r.F) else math.nan,
                     "run_dir": r.info.get("run_dir", "")})
    summary = []
    for algo in algos:
        rs = [row for row in rows if row["algo"] == algo]
        s = {"algo": algo, "n_runs": len(rs)}
        for k in ("n_evals", "wall_time", "n_front", "hv", "hv_rel", "igd_plus"):
            s[k] = _stats([row[k] for row in rs])
        summary.append(s)

    cres = CompareResult(rows, summary, ref_front, t2, union_hv, {"ideal": ideal, "nadir": nadir}, results)
    cres.files["compare.csv"] = _writecsv_text(out / "compare.csv", rows)
    cres.files["reference_front.csv"] = out / "reference_front.csv"
    _atomic_write_text(out / "reference_front.csv", csv_text(("eta_J", "eta_M"), ref_front.tolist()))
    cres.files["compare.md"] = out / "compare.md"
    _atomic_write_text(out / "compare.md", _markdown(cres, budget, seed_list, grid, mode))
    if plots:
        cres.files["fronts.png"] = _plot_fronts(out / "fronts.png", cres, algos)
        cres.files["hv_vs_evals.png"] = _plot_hv(out / "hv_vs_evals.png", cres, algos, budget)
    return cres


# ------------------------------------------------------------------------------------------ writing
def _writecsv_text(path: Path, rows: list[dict]) -> Path:
    _atomic_write_text(path, csv_text(COMPARE_COLUMNS, [[r[k] for k in COMPARE_COLUMNS] for r in rows]))
    return path


def _pm(s: dict, fmt: str) -> str:
    if not np.isfinite(s["mean"]):
        return "–"
    return f"{s['mean']:{fmt}} ± {s['std']:{fmt}}"


def _markdown(c: CompareResult, budget: int, seeds: list[int], grid, mode) -> str:
    ref = REF_POINT
    lines = [
        f"# Optimiser comparison (budget {budget} evaluations, grid {grid!r}, mode {mode!r})",
        "",
        f"Seeds: {', '.join(map(str, seeds))} (ε-IPOPT is deterministic and runs once). Hypervolume (moocore) "
        f"in minimised objectives (−η_J, −η_M) with the fixed reference point ({ref[0]:g}, {ref[1]:g}), i.e. "
        f"the area dominated above η_J = {-ref[0]:g}, η_M = {-ref[1]:g}; HV/HV_ref is relative to the union "
        "reference front (the non-dominated union of all final fronts below). IGD+ (moocore) against the "
        "union reference front after normalising each objective by that front's ideal–nadir range. "
        "Mean ± sample std over the runs; wall time in seconds.",
        "",
        "| optimiser | runs | evaluations | wall time [s] | front size | hypervolume | HV / HV_ref | IGD+ |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in c.summary:
        lines.append(f"| {_LABELS.get(s['algo'], s['algo'])} | {s['n_runs']} | {_pm(s['n_evals'], '.0f')} | "
                     f"{_pm(s['wall_time'], '.1f')} | {_pm(s['n_front'], '.1f')} | {_pm(s['hv'], '.5e')} | "
                     f"{_pm(s['hv_rel'], '.4f')} | {_pm(s['igd_plus'], '.4f')} |")
    t2 = c.table2
    nfeas = int(np.count_nonzero(t2["feasible"]))
    lines.append(f"| Table 2 (paper's 9 points, re-evaluated; {nfeas} feasible) | – | – | – | {nfeas} | "
                 f"{t2['hv']:.5e} | {t2['hv_rel']:.4f} | {t2['igd_plus']:.4f} |")
    lines.append(f"| union reference front | – | – | – | {len(c.reference_front)} | {c.union_hv:.5e} | "
                 f"1.0000 | 0.0000 |")
    lines += ["", "## Targets", ""]
    hv = {s["algo"]: s["hv"] for s in c.summary}
    if "moba" in hv:
        m = hv["moba"]
        mhv = np.array([r["hv"] for r in c.rows if r["algo"] == "moba"])
        if t2["hv"] > 0:
            k = int(np.count_nonzero(mhv >= t2["hv"]))
            lines.append(f"* MOBA hypervolume ≥ the Table 2 points' ({t2['hv']:.5e}): {k} of {mhv.size} seeds "
                         f"({'met' if k == mhv.size else 'NOT met'}); ratio min {m['min'] / t2['hv']:.4f}, "
                         f"median {m['median'] / t2['hv']:.4f}.")
        else:
            lines.append("* Table 2 hypervolume is zero (no feasible point beyond the reference point).")
        if "eps-ipopt" in hv and hv["eps-ipopt"]["mean"] > 0:
            e = hv["eps-ipopt"]["mean"]
            k = int(np.count_nonzero(mhv >= 0.99 * e))
            lines.append(f"* MOBA hypervolume ≥ 99 % of ε-IPOPT's ({e:.5e}): {k} of {mhv.size} seeds "
                         f"({'met' if k == mhv.size else 'NOT met'}); ratio min {m['min'] / e:.4f}, "
                         f"median {m['median'] / e:.4f}.")
    if "nsga2" in hv:
        n = hv["nsga2"]
        lines.append(f"* NSGA-II beside it: hypervolume median {n['median']:.5e} (min {n['min']:.5e}, "
                     f"max {n['max']:.5e})"
                     + (f"; ratio to ε-IPOPT median {n['median'] / hv['eps-ipopt']['mean']:.4f}."
                        if "eps-ipopt" in hv and hv["eps-ipopt"]["mean"] > 0 else "."))
    lines += ["", "## Runs", "", "| optimiser | seed | evaluations | wall time [s] | front | hypervolume | "
              "HV / HV_ref | IGD+ |", "|---|---|---|---|---|---|---|---|"]
    for r in c.rows:
        lines.append(f"| {_LABELS.get(r['algo'], r['algo'])} | {r['seed']} | {r['n_evals']} | "
                     f"{r['wall_time']:.1f} | {r['n_front']} | {r['hv']:.5e} | {r['hv_rel']:.4f} | "
                     f"{r['igd_plus']:.4f} |")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------ plots
def _figure(size=(7.0, 5.0)):
    from matplotlib.figure import Figure
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def _median_run(c: CompareResult, algo: str):
    rs = [(hypervolume(r.F), s) for (a, s), r in c.results.items() if a == algo]
    rs.sort(key=lambda t: (t[0], -1 if t[1] is None else t[1]))
    return rs[(len(rs) - 1) // 2][1] if rs else None


def _plot_fronts(path: Path, c: CompareResult, algos) -> Path:
    fig, ax = _figure()
    for algo in algos:
        col = _COLORS.get(algo)
        lab = _LABELS.get(algo, algo)
        runs = [(s, r) for (a, s), r in c.results.items() if a == algo]
        med = _median_run(c, algo)
        for s, r in runs:
            if s != med and len(r.F):
                ax.scatter(r.F[:, 0], r.F[:, 1], s=5, color=col, alpha=0.25, linewidths=0)
        r = c.results[(algo, med)]
        if len(r.F):
            F = r.F[np.argsort(r.F[:, 0])]
            ax.plot(F[:, 0], F[:, 1], "o-", ms=3, lw=0.8, color=col,
                    label=f"{lab} ({'median-HV seed ' + str(med) if med is not None else 'deterministic'}, "
                          f"{len(F)} pts)" + (", other seeds faint" if len(runs) > 1 else ""))
    if len(c.reference_front):
        R = c.reference_front[np.argsort(c.reference_front[:, 0])]
        ax.plot(R[:, 0], R[:, 1], "-", color="0.5", lw=2.5, alpha=0.4, zorder=0,
                label=f"union reference front ({len(R)} pts)")
    T = c.table2["F"]
    feas = c.table2["feasible"]
    ax.scatter(T[feas, 0], T[feas, 1], marker="*", s=90, color="k", zorder=5,
               label="paper Table 2, re-evaluated by our model")
    if (~feas).any():
        ax.scatter(T[~feas, 0], T[~feas, 1], marker="*", s=90, facecolor="none", edgecolor="k", zorder=5,
                   label="Table 2, infeasible here")
    ax.scatter(TABLE2[:, 1], TABLE2[:, 2], marker="x", s=30, color="tab:red", zorder=4,
               label="paper Table 2, printed values")
    ax.set_xlabel("η_J")
    ax.set_ylabel("η_M")
    ax.set_title("Final Pareto fronts")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.savefig(path, dpi=150)
    return path


def _step_values(hist: list[dict], grid: np.ndarray) -> np.ndarray:
    e = np.array([h["n_evals"] for h in hist], float)
    v = np.array([h["hypervolume"] for h in hist], float)
    idx = np.searchsorted(e, grid, side="right") - 1
    out = np.where(idx >= 0, v[np.clip(idx, 0, None)], np.nan)
    return out


def _plot_hv(path: Path, c: CompareResult, algos, budget: int) -> Path:
    fig, ax = _figure()
    for algo in algos:
        col = _COLORS.get(algo)
        lab = _LABELS.get(algo, algo)
        hists = [r.history for (a, _), r in c.results.items() if a == algo and r.history]
        if not hists:
            continue
        grid = np.unique(np.concatenate([[h["n_evals"] for h in hh] for hh in hists]).astype(float))
        V = np.vstack([_step_values(h, grid) for h in hists])
        if len(hists) == 1:
            ax.step(grid, V[0], where="post", color=col, label=lab)
            continue
        ok = np.isfinite(V).any(axis=0)
        g, V = grid[ok], V[:, ok]
        with np.errstate(all="ignore"):
            med, lo, hi = np.nanmedian(V, 0), np.nanmin(V, 0), np.nanmax(V, 0)
        ax.step(g, med, where="post", color=col, label=f"{lab} (median of {len(hists)} seeds)")
        ax.fill_between(g, lo, hi, step="post", color=col, alpha=0.2, lw=0, label=f"{lab} min–max")
    if c.table2["hv"] > 0:
        ax.axhline(c.table2["hv"], color="k", ls="--", lw=1, label="paper Table 2 points (re-evaluated)")
    if c.union_hv > 0:
        ax.axhline(c.union_hv, color="0.5", ls=":", lw=1, label="union reference front")
    ax.set_xlim(0, max(budget, max((r.n_evals for r in c.results.values()), default=budget)))
    ax.set_xlabel("design evaluations")
    ax.set_ylabel(f"hypervolume (ref. η_J = {-REF_POINT[0]:g}, η_M = {-REF_POINT[1]:g})")
    ax.set_title("Hypervolume against evaluations")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.savefig(path, dpi=150)
    return path
