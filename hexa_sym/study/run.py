"""run_paper_study: the whole study into one folder."""
from __future__ import annotations

import dataclasses
import json
import logging
import time
from pathlib import Path

import numpy as np

from hexa_sym.robots.hexa.constraints import joint_spacing
from hexa_sym.robots.hexa.design import Design
from hexa_sym.distributed import run_tasks
from hexa_sym.errors import InvalidOptionError
from hexa_sym.robots.hexa.paper import table2_point
from hexa_sym.serialize import jsonable, package_versions
from hexa_sym.study.claims import check_claims, vs_front
from hexa_sym.study.compute import (front_hypervolume, grid_refinement, map_stats, plane_maps, study_run,
                      table2_reevaluated)
from hexa_sym.study.config import FULL, QUICK, STYLE, StudyConfig
from hexa_sym.study.plots import fig_front, fig_maps, fig_params, fig_realistic, fig_refinement, mpl
from hexa_sym.study.tables import table2_rows, write_fronts, write_tables

log = logging.getLogger(__name__)


def run_paper_study(out, quick: bool = False, seed: int = 0, n_threads: int = 2, progress: bool = False,
                    backend: str = "compiled", executor=None, **overrides) -> dict:
    """Run the paper study and write every figure, the tables and ``summary.json`` into ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created).
    quick : bool
        :data:`QUICK` sizes instead of :data:`FULL`.
    seed : int
        Seed of the MOBA runs (paper and realistic mode).
    n_threads : int
        Threads of the compiled evaluator.
    progress : bool
        Progress bars of the optimiser runs (tqdm on stderr, from :func:`hexa_sym.optim.optimize`).
    backend : {"compiled", "casadi"}
        Evaluator backend of every computation.
    executor : distributed.Client, optional
        Run the four optimiser runs (MOBA and ε-IPOPT, paper and realistic mode) as Dask tasks on this
        client's workers (:mod:`hexa_sym.distributed`); the results are those of local runs.
    **overrides
        Any field of :class:`StudyConfig` (e.g. ``budget=5000, map_n=11``), for tests and experiments.

    Returns
    -------
    dict
        The key numbers also written to ``summary.json``: ``table2`` (re-evaluation), ``front``
        (MOBA, endpoints, hypervolume), ``eps_front``, ``realistic``, ``maps``, ``grid_refinement``,
        ``claims`` (list of {id, source, stated, measured, criterion, holds}), ``files``, ``timings_s``.

    Raises
    ------
    InvalidOptionError
        For an unknown override or an invalid size.
    """
    base = QUICK if quick else FULL
    names = {f.name for f in dataclasses.fields(StudyConfig)}
    bad = sorted(set(overrides) - names)
    if bad:
        raise InvalidOptionError(f"unknown study option(s) {', '.join(bad)}; known: {', '.join(sorted(names))}")
    cfg = dataclasses.replace(base, **overrides)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    timings: dict[str, float] = {}
    written: list[Path] = []

    def stage(name):
        timings[name] = round(time.perf_counter() - stage.t0, 3)
        stage.t0 = time.perf_counter()
        log.info("study: %s done in %.1f s", name, timings[name])
    stage.t0 = time.perf_counter()

    log.info("study: %s mode into %s (seed %d, %d threads)", "quick" if quick else "full", out, seed, n_threads)
    t2 = table2_reevaluated(n_threads, backend)
    stage("table2")
    bars = progress and executor is None      # a worker's bars would go to its own stderr
    runs = {"moba_paper": ("moba", dict(budget=cfg.budget, seed=seed, mode="paper")),
            "eps_paper": ("eps", dict(n_levels=cfg.eps_levels, mode="paper", sweep=cfg.eps_sweep)),
            "moba_realistic": ("moba", dict(budget=cfg.realistic_budget, seed=seed, mode="realistic")),
            "eps_realistic": ("eps", dict(n_levels=cfg.realistic_eps_levels, mode="realistic", sweep="eta_M"))}
    jobs = [dict(kind=kind, cfg=cfg, kw=dict(kw, progress=bars, backend=backend,
                                             **({"n_threads": n_threads} if kind == "moba" else {})))
            for kind, kw in runs.values()]
    if executor is None:
        done = []
        for name, job in zip(runs, jobs):
            done.append(study_run(**job))
            stage(name)
    else:
        done = run_tasks(executor, study_run, jobs, list(runs), progress=progress, desc="study", logger=log)
        stage("optimiser_runs")
    moba, eps, real, real_eps = done
    if len(moba.F) == 0:
        raise RuntimeError(f"the MOBA run found no feasible design in {moba.n_evals} evaluations; raise the budget")
    d60 = table2_point(60)
    mid = (len(moba.F) + 1) // 2 - 1
    d_mid = Design.from_array(moba.X[mid])
    maps = plane_maps(d60, cfg.map_n, backend)
    stats = map_stats(maps)
    stats_ours = map_stats(plane_maps(d_mid, cfg.map_n, backend))
    stage("maps")
    ref = grid_refinement(cfg, n_threads, backend)
    stage("grid_refinement")

    plt = mpl()
    with plt.rc_context(STYLE):
        fig_front(out, moba, eps, t2, written)
        fig_params(out, moba, eps, t2, written)
        fig_maps(out, maps, "inv_kJ", "fig12_inv_kJ_planes", r"$1/k_J$ [–]", "Table 2 pt 60", written)
        fig_maps(out, maps, "inv_kM", "fig13_inv_kM_planes", r"$1/k_M$ [–]", "Table 2 pt 60", written)
        fig_refinement(out, ref, written)
        fig_realistic(out, moba, eps, real, real_eps, written)
    ours_rows, paper_rows = table2_rows(moba, t2)
    write_tables(out, ours_rows, paper_rows, len(moba.F), written)
    write_fronts(out, {"front_moba": moba, "front_eps_ipopt": eps, "front_moba_realistic": real,
                       "front_eps_ipopt_realistic": real_eps}, t2, written)
    stage("figures_tables")

    claims = check_claims(cfg, moba, eps, t2, stats, stats_ours, ref)

    def front_summary(r):
        if r is None or len(r.F) == 0:
            return {"n_points": 0}
        return {"n_points": len(r.F), "n_evals": int(r.n_evals), "wall_time_s": float(r.wall_time),
                "stop_reason": r.info.get("stop_reason"), "options": r.info.get("options"),
                "first": {"eta_J": r.F[0, 0], "eta_M": r.F[0, 1], "X": r.X[0]},
                "last": {"eta_J": r.F[-1, 0], "eta_M": r.F[-1, 1], "X": r.X[-1]},
                "eta_J_range": [float(r.F[:, 0].min()), float(r.F[:, 0].max())],
                "eta_M_range": [float(r.F[:, 1].min()), float(r.F[:, 1].max())],
                "theta_P_range": [float(r.X[:, 2].min()), float(r.X[:, 2].max())],
                "hypervolume_ref_0.40_0.060": front_hypervolume(r.F)}

    real_sp = joint_spacing(np.column_stack([real.X[:, 0], real.X[:, 1], np.radians(real.X[:, 2])])) \
        if len(real.F) else np.array([])
    summary = {
        "paper": "Mirshekari, Ghanbarzadeh, Heidari Shirazi, Modares Mech. Eng. 16(8) 365-374, 2016",
        "mode": "quick" if quick else "full",
        "seed": seed,
        "n_threads": n_threads,
        "config": dataclasses.asdict(cfg),
        "versions": package_versions(),
        "table2": {k: t2[k] for k in ("point", "eta_J_printed", "eta_J", "dev_J_pct", "eta_M_printed", "eta_M",
                                      "dev_M_pct", "min_inv_kJ", "min_inv_kM")},
        "table2_ours": ours_rows,
        "table2_vs_eps_front": vs_front(eps, t2),
        "front": front_summary(moba),
        "front_history_tail": moba.history[-3:] if moba.history else [],
        "eps_front": {**front_summary(eps), "n_failed": eps.info.get("n_failed")},
        "realistic": {"moba": front_summary(real), "eps": front_summary(real_eps),
                      "min_joint_spacing_m": float(real_sp.min()) if len(real_sp) else None},
        "maps": {"design": "Table 2 point 60", "X": d60.as_array(), **stats},
        "maps_our_mid": {"design": f"our front point {mid + 1}", "X": moba.X[mid], **stats_ours},
        "grid_refinement": ref,
        "claims": claims,
        "files": sorted(p.name for p in written) + ["summary.json"],
    }
    timings["total"] = round(time.perf_counter() - t_all, 3)
    summary["timings_s"] = timings
    summary = jsonable(summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, ensure_ascii=False), encoding="utf-8")
    n_hold = sum(c["holds"] for c in claims)
    log.info("study: %d files in %s, %d/%d claims hold, %.1f s", len(summary["files"]), out, n_hold, len(claims),
             timings["total"])
    return summary

