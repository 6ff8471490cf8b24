"""Gough–Stewart benchmark: the generic compiled evaluator vs CasADi's VM vs the plain numpy model.

Run:  python benchmarks/bench_gough_stewart.py [--designs 2000] [--repeat 5] [--json]

Prints, measured in this one run on one core:
  * poses/s of the per-pose outputs (1/k_J, 1/k_M, reach, joint-angle cosines, leg distance) for 20
    designs on 1,331 poses (11³ workspace nodes);
  * designs/s of the global indices on the paper grid (27 poses; the compiled and VM paths fold it by the
    mirror symmetry to 18, "compiled, no fold" evaluates all 27 like the numpy model);
  * the machine and package versions;
with every speed as a ratio against the numpy model (``tests/oracles/gough_stewart_numpy.py``) measured in the
same run. Designs are drawn uniformly in the optimisation box (about half of them do not exist or do
not reach the whole grid: as an optimiser sees them).
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))  # the numpy oracle
from bench_evaluator import best_time, machine_info  # noqa: E402  (shared benchmark helpers)

from hexa_sym.robots import GOUGH_STEWART as GS  # noqa: E402
from hexa_sym.compiled.generic import RobotEvaluator  # noqa: E402
from oracles.gough_stewart_numpy import gs_global, gs_local  # noqa: E402
from hexa_sym.workspace import make_grid  # noqa: E402


def box_params(n: int, seed: int = 1) -> np.ndarray:
    lo, hi = GS.bounds
    return GS.params(np.random.default_rng(seed).uniform(lo, hi, (n, len(lo))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    comp, vm = RobotEvaluator(GS, "compiled"), RobotEvaluator(GS, "casadi")
    if comp.backend != "compiled":
        sys.exit("no working C compiler: the compiled evaluator cannot be benchmarked")
    rows = []

    def rate(kind, name, count, fn, repeat=args.repeat):
        t = best_time(fn, repeat)
        rows.append({"kind": kind, "path": name, "per_s": count / t, "seconds": t})

    # per pose
    grid11 = make_grid(11).poses
    P20 = box_params(20, seed=2)
    Pvm = P20[:2]
    n_pose = len(P20) * len(grid11)
    rate("poses/s", "compiled", n_pose, lambda: comp.pose_quantities(P20, grid11))
    rate("poses/s", "casadi VM", len(Pvm) * len(grid11), lambda: vm.pose_quantities(Pvm, grid11), 2)
    rate("poses/s", "numpy", len(Pvm) * len(grid11), lambda: gs_local(Pvm, grid11), 2)
    # per design
    g = make_grid("paper")
    P = box_params(args.designs)
    Psmall = P[: max(1, args.designs // 10)]
    rate("designs/s", "compiled", len(P), lambda: comp.global_quantities(P, g.poses, g.weights))
    rate("designs/s", "compiled, no fold", len(P), lambda: comp.global_quantities(P, g.poses, g.weights, fold=False))
    rate("designs/s", "casadi VM", len(Psmall), lambda: vm.global_quantities(Psmall, g.poses, g.weights), 2)
    rate("designs/s", "numpy", len(Psmall), lambda: gs_global(Psmall, g.poses, g.weights), 2)
    base = {r["kind"]: r["per_s"] for r in rows if r["path"] == "numpy"}
    for r in rows:
        r["x_numpy"] = r["per_s"] / base[r["kind"]]
    info = machine_info()
    if args.json:
        print(json.dumps({"machine": info, "results": rows}, indent=1))
        return
    print("Gough-Stewart evaluator benchmark (one core)")
    for k, v in info.items():
        print(f"  {k}: {v}")
    print(f"{'measure':<10} {'path':<20} {'rate':>14} {'x numpy':>9}")
    for r in rows:
        print(f"{r['kind']:<10} {r['path']:<20} {r['per_s']:>14,.0f} {r['x_numpy']:>9.1f}")


if __name__ == "__main__":
    main()
