"""Time and quality of the reference front, against NSGA-II and MOBA archives measured in the same run.

    python benchmarks/bench_reference.py [--problem hexa-paper] [--levels N] [--workers 2] [--seeds 3]
                                         [--budget 50000] [--algos nsga2 moba] [--out bench_reference.json]

Computes the reference front of a named problem (hexa-paper, hexa-realistic, gough-stewart) without the
cache (wall and CPU time, counts), runs the heuristics ``--algos`` at ``--budget`` for ``--seeds`` seeds
on the same problem, and reports the hypervolume of each (the problem's reference point) relative to the
reference front's, the hypervolume of their union, and the largest amount by which any heuristic point
dominates a reference point, as a fraction of the front's range in each objective (target: ≤ 1e-5 for
the Hexa, ≤ 1e-4 for the Gough–Stewart). Records the machine, the load average and the package versions.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

import hexa_sym as hx
from hexa_sym.optim.benchmark.metrics import hypervolume
from hexa_sym.serialize import jsonable, package_versions


def dominance(R: np.ndarray, H: np.ndarray) -> np.ndarray:
    """Per reference point: max over H of min_k (h_k − r_k)/range_k (> 0: dominated by that much)."""
    rng = R.max(axis=0) - R.min(axis=0)
    out = np.full(len(R), -np.inf)
    for a in range(0, len(R), 256):
        D = np.min((H[None, :, :] - R[a:a + 256, None, :]) / rng, axis=2)
        out[a:a + 256] = D.max(axis=1)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default="hexa-paper")
    ap.add_argument("--levels", type=int, default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--budget", type=int, default=50000)
    ap.add_argument("--algos", nargs="+", default=["nsga2", "moba"])
    ap.add_argument("--out", default="bench_reference.json")
    args = ap.parse_args()
    from hexa_sym.problems import spec
    hv_point = np.asarray(spec(args.problem).ref_point, float)
    load0 = os.getloadavg()
    settings = {} if args.levels is None else {"n_levels": args.levels}
    t0 = time.perf_counter()
    ref = hx.reference_front(args.problem, cache=False, workers=args.workers, **settings)
    wall = time.perf_counter() - t0
    R = ref.F
    hv_ref = hypervolume(R, hv_point)
    print(f"reference {args.problem}: {len(R)} points ({ref.info['n_solved_points']} solved), wall {wall:.1f} s, "
          f"CPU {ref.info['cpu_time']:.1f} s, {ref.n_evals} evaluations, load {load0[0]:.1f}")
    rows, union = [], []
    for algo in args.algos:
        for seed in range(args.seeds):
            t = time.perf_counter()
            r = hx.optimize(algo, budget=args.budget, seed=seed, problem=args.problem, progress=False)
            union.append(r.F)
            d = dominance(R, r.F)
            rows.append({"algo": algo, "seed": seed, "n_front": len(r.F), "n_evals": r.n_evals,
                         "hv_rel": hypervolume(r.F, hv_point) / hv_ref, "max_dominance": float(d.max()),
                         "n_dominated_1e-5": int((d > 1e-5).sum()), "time": time.perf_counter() - t})
            print(f"  {algo} seed {seed}: HV/HV_ref {rows[-1]['hv_rel']:.6f}, max dominance "
                  f"{rows[-1]['max_dominance']:.2e} of the range")
    U = np.vstack(union)
    d = dominance(R, U)
    summary = {"problem": args.problem, "reference_points": len(R), "wall_time": wall, "cpu_time": ref.info["cpu_time"],
               "n_evals": ref.n_evals, "n_solves": ref.info["n_solves"], "hv_point": hv_point, "hv_ref": hv_ref,
               "union_hv_rel": hypervolume(U, hv_point) / hv_ref,
               "union_max_dominance": float(d.max()), "runs": rows, "reference_info": ref.info,
               "loadavg_before": load0, "loadavg_after": os.getloadavg(), "cpu_count": os.cpu_count(),
               "machine": platform.platform(), "processor": platform.processor(), "versions": package_versions()}
    print(f"union of all runs: HV/HV_ref {summary['union_hv_rel']:.6f}, max dominance {d.max():.2e}")
    with open(args.out, "w") as fh:
        json.dump(jsonable(summary), fh, indent=1)


if __name__ == "__main__":
    main()
