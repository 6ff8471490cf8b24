"""Dask benchmark: population evaluation on 1 and 2 Dask workers against one process, by chunk size.

Run:  python benchmarks/bench_dask.py [--grid hexa-6d] [--designs 512] [--repeat 2] [--json FILE]

Measured in this one run, on the same random designs (paper bounds, seed 1) and the same problem
(:class:`hexa_sym.problems.hexa_problem.HexaProblem`, paper mode):

* the single-process baseline: ``problem.evaluate_designs(X)`` in this process, one evaluator thread;
* for a LocalCluster of 1 and of 2 single-threaded worker processes and every chunk size:
  :func:`hexa_sym.distributed.evaluate_population` of the same population (results checked bitwise
  against the baseline), as designs/s and as a ratio against the baseline;
* the time the tasks spent computing (Dask's task stream), summed over the workers, against the
  baseline: it separates a slower computation inside the worker processes from the cost of distribution;
* the overhead per task: the slope of the time on 1 worker against the number of tasks (a least-squares
  line through the chunk sizes), which leaves out the fixed cost per population;
* the chunk size above which distribution pays: the smallest chunk size from which on 2 workers beat
  the baseline (among the chunk sizes that make at least two tasks, so that both workers get work).

Best of ``--repeat`` timings after one warm-up each. The grid defaults to the 6-D task workspace
``"hexa-6d"`` (the paper's 27 positions × 51 orientations, tilt ≤ 10°, torsion ±15°: 1377 poses); any
grid spec can be given with ``--grid`` (e.g. ``cells:5``, 125 level poses). What matters for distribution
is the work per design, printed as μs/design.
The machine, its load average and the package versions are printed with the numbers.
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np


def best_time(fn, repeat: int) -> float:
    fn()                                   # warm-up (first use loads the library on every worker)
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return min(ts)


def machine() -> dict:
    """bench_evaluator's machine record, plus the load and the Dask and package versions."""
    from bench_evaluator import machine_info

    import dask
    import distributed
    from hexa_sym.serialize import package_versions
    return {**machine_info(), "load_average": os.getloadavg(), "dask": dask.__version__,
            "distributed": distributed.__version__, **package_versions()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", default="hexa-6d", help="workspace grid spec (default hexa-6d)")
    ap.add_argument("--designs", type=int, default=512, help="population size (default 512)")
    ap.add_argument("--chunks", default="4,16,64,256",
                    help="comma-separated chunk sizes (default 4,16,64,256)")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--json", help="also write the results to this JSON file")
    args = ap.parse_args()

    from distributed import get_task_stream

    from hexa_sym.distributed import evaluate_population, local_cluster
    from hexa_sym.problems.hexa_problem import HexaProblem

    problem = HexaProblem(grid=args.grid)
    X = np.random.default_rng(1).uniform(problem.xl, problem.xu, (args.designs, 5))
    F0, G0, _ = problem.evaluate_designs(X)
    t_base = best_time(lambda: problem.evaluate_designs(X), args.repeat)
    n = len(X)
    chunks = [int(c) for c in args.chunks.split(",")]
    out = {"machine": machine(), "grid": problem.grid.name, "n_poses": len(problem.grid.poses),
           "designs": n, "baseline_s": t_base, "baseline_designs_per_s": n / t_base, "runs": []}
    print("hexa_sym Dask benchmark: population evaluation")
    for k, v in out["machine"].items():
        print(f"  {k:12s} {v}")
    print(f"  grid {problem.grid.name} ({len(problem.grid.poses)} poses), population {n} designs")
    print(f"\nsingle process (baseline): {n / t_base:10,.0f} designs/s  ({1e6 * t_base / n:.1f} us/design)")

    for workers in (1, 2):
        with local_cluster(workers) as client:
            for size in chunks:
                F, G = evaluate_population(client, problem, X, chunk_size=size)
                assert F.tobytes() == F0.tobytes() and G.tobytes() == G0.tobytes(), "not bitwise equal"
                t = best_time(lambda: evaluate_population(client, problem, X, chunk_size=size), args.repeat)
                with get_task_stream(client) as stream:        # one more pass, for the time inside the tasks
                    evaluate_population(client, problem, X, chunk_size=size)
                compute = sum(s["stop"] - s["start"] for r in stream.data for s in r["startstops"]
                              if s["action"] == "compute" and str(r["key"]).startswith("_evaluate_chunk"))
                n_tasks = -(-n // size)
                out["runs"].append({"workers": workers, "chunk_size": size, "tasks": n_tasks, "seconds": t,
                                    "designs_per_s": n / t, "ratio_vs_baseline": t_base / t,
                                    "compute_s": compute, "compute_vs_baseline": compute / t_base})
    # overhead per task: the slope of the 1-worker time against the number of tasks (a least-squares line
    # through the chunk sizes); the intercept is the fixed cost per population plus the worker's compute
    one = [r for r in out["runs"] if r["workers"] == 1]
    slope, icpt = np.polyfit([r["tasks"] for r in one], [r["seconds"] for r in one], 1)
    out["overhead_per_task_ms"] = 1e3 * float(slope)
    out["one_worker_fixed_s"] = float(icpt)
    print(f"\n{'workers':>7s} {'chunk':>6s} {'tasks':>6s} {'designs/s':>12s} {'vs 1 process':>13s} "
          f"{'task compute / baseline':>24s}")
    for r in out["runs"]:
        print(f"{r['workers']:7d} {r['chunk_size']:6d} {r['tasks']:6d} {r['designs_per_s']:12,.0f} "
              f"{r['ratio_vs_baseline']:12.2f}x {r['compute_vs_baseline']:23.2f}x")
    print("(task compute / baseline: the time the tasks spent computing, summed over workers, against the same "
          "work in this process; above 1 the workers compute slower, the rest of the gap is distribution)")
    # chunks that give both workers work (at least two tasks)
    two = sorted((r for r in out["runs"] if r["workers"] == 2 and r["tasks"] >= 2), key=lambda r: r["chunk_size"])
    pays = None
    for i, r in enumerate(two):
        if all(q["ratio_vs_baseline"] > 1.0 for q in two[i:]):
            pays = r["chunk_size"]
            break
    out["pays_from_chunk_size"] = pays
    # 2 workers take n/2 * t_design + n/(2c) * overhead, 1 process n * t_design: they pay from
    # c > overhead / t_design (the chunk whose work equals one task's overhead)
    per_design = t_base / n
    out["break_even_chunk_estimate"] = 1e-3 * out["overhead_per_task_ms"] / per_design
    print(f"\noverhead per task (slope of the 1-worker time against the task count): "
          f"{out['overhead_per_task_ms']:.2f} ms = the work of {out['break_even_chunk_estimate']:.1f} designs "
          f"on this grid; fixed cost per population on 1 worker {out['one_worker_fixed_s']:.3f} s "
          f"(baseline {t_base:.3f} s)")
    best2 = max(two, key=lambda r: r["ratio_vs_baseline"])
    print(f"best on 2 workers: {best2['ratio_vs_baseline']:.2f}x the single process "
          f"(chunk {best2['chunk_size']})")
    print("distribution pays (2 workers faster than 1 process) from chunk size "
          f"{pays if pays is not None else 'none of those measured'}; estimate from the overhead: "
          f"{out['break_even_chunk_estimate']:.0f} designs per chunk")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
