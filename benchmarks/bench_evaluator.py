"""Evaluator benchmark: generated C vs CasADi's virtual machine vs a plain vectorised numpy model.

Run:  python benchmarks/bench_evaluator.py [--designs 2000] [--repeat 5]

Prints, measured in this one run on one core (then on two), as best-of-repeat process CPU time (robust
to other processes sharing the cores; see ``best_time``):
  * poses/s of both local indices (1/k_J, 1/k_M) for one design on 1,331 poses (11³ workspace nodes),
  * poses/s of the full-matrix local path, ``hexa_sym.local_indices`` (θ, J_X, J, J_q, J_d, M, M·J,
    joint angles, indices), on the same poses, and its ratios to the numpy baseline and to the
    indices-only path, measured in ``--rounds`` interleaved rounds (the machine may be shared: the
    load average is printed, and the ratios of each round are what count),
  * designs/s of the global indices on the paper grid (27 poses) for a population of random designs,
  * first-build compile time and cached-load time of the generated library,
  * the machine and package versions,
with every speed also given as a ratio against the numpy baselines measured in the same run: the plain
vectorised transcription of docs/robots/hexa.md (M assembled body by body, ``numpy_local(..., mass_assembly="direct")``)
and the same numpy model with M regrouped in Cartesian coordinates (``mass_assembly="cartesian"``, the
algebra the generated code uses). For local indices "compiled" returns 1/k_J and 1/k_M only, "compiled,
+constraints" also the per-pose constraint quantities (rod distances, joint angles, reach margin).
For global indices "compiled" folds the grid by the robot's mirror symmetry (27 -> 18 poses
on the paper grid); "compiled, no fold" evaluates all 27.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

# the numpy baseline is the tests' oracle (tests/oracles/, not part of the package)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))


def machine_info() -> dict:
    import casadi
    import pymoo
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    cc = os.environ.get("CC", "cc")
    try:
        ccv = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        ccv = "none"
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform(), "casadi": casadi.__version__, "numpy": np.__version__,
            "pymoo": pymoo.__version__, "cc": ccv}


def best_time(fn, repeat: int, clock=time.process_time) -> float:
    """Best of ``repeat`` calls after a warm-up, by ``clock``.

    The default clock is the process's CPU time, not wall time: on a machine shared with other work
    (load average above the core count) a call is preempted at random, and more often the longer it
    runs, so wall-time minima are biased against the slower of two paths; CPU time counts only the
    work done (page faults and system time included). The two-thread comparison uses wall time.
    """
    fn()  # warm-up
    ts = []
    for _ in range(repeat):
        t = clock()
        fn()
        ts.append(clock() - t)
    return min(ts)


def random_design_params(n: int, seed: int = 1) -> np.ndarray:
    from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER, Design
    rng = np.random.default_rng(seed)
    X = rng.uniform(BOUNDS_LOWER, BOUNDS_UPPER, (3 * n, 5))
    X = X[X[:, 1] * np.sin(np.radians(X[:, 2]) / 2) <= X[:, 0]][:n]
    return np.array([Design.from_array(x).params() for x in X])


def build_times(cache: str) -> tuple[float, float]:
    """(first build, cached load) of the compiled library, each in a fresh interpreter."""
    code = ("import time; t=time.perf_counter(); from hexa_sym.compiled.codegen import compiled_library; "
            "compiled_library(); print(time.perf_counter()-t)")
    env = dict(os.environ, HEXA_SYM_CACHE_DIR=cache)
    first = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                 check=True).stdout.split()[-1])
    cached = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                  check=True).stdout.split()[-1])
    return first, cached


def _fmt_load(load) -> str:
    return "n/a" if load is None else " ".join(f"{x:.2f}" for x in load)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--designs", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=3,
                    help="interleaved rounds of the local-path comparison (indices-only, full matrices, numpy)")
    ap.add_argument("--json", help="also write the results to this JSON file")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as cache:
        first_build, cached_load = build_times(cache)

    from hexa_sym.robots.hexa import paper
    from hexa_sym.compiled.evaluator import Evaluator
    from oracles.hexa_numpy import numpy_local
    from hexa_sym.workspace import make_grid

    info = machine_info()
    single = hasattr(os, "sched_setaffinity")
    if single:
        all_cpus = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(all_cpus)})
    comp = Evaluator(backend="compiled")
    vm = Evaluator(backend="casadi")
    p60 = paper.table2_point(60).params()[None, :]
    fine = make_grid(11)
    grid = make_grid("paper")
    P = random_design_params(args.designs)
    n_vm = min(len(P), 400)   # the VM and numpy are slow: time a slice, report per-design rates

    rows = []

    def rate(name, kind, count, fn, repeat=args.repeat):
        t = best_time(fn, repeat)
        rows.append({"what": name, "kind": kind, "rate": count / t, "seconds": t})

    # full-matrix local path vs indices-only vs numpy, interleaved rounds (ratios per round)
    import hexa_sym
    d60 = paper.table2_point(60)
    load_before = os.getloadavg() if hasattr(os, "getloadavg") else None
    local_rounds = []
    for _ in range(args.rounds):
        t_idx = best_time(lambda: comp.local_index_values(p60, fine.poses), args.repeat)
        t_full = best_time(lambda: hexa_sym.local_indices(d60, fine.poses), args.repeat)
        t_vm = best_time(lambda: hexa_sym.local_indices(d60, fine.poses, backend="casadi"), 1)
        t_np = best_time(lambda: numpy_local(p60[0], fine.poses), args.repeat)
        local_rounds.append({"indices_only": fine.n / t_idx, "full_matrices": fine.n / t_full,
                             "full_matrices_vm": fine.n / t_vm, "numpy_direct": fine.n / t_np,
                             "full_vs_numpy": t_np / t_full, "full_vs_indices_only": t_full / t_idx})
    load_after = os.getloadavg() if hasattr(os, "getloadavg") else None

    # local indices, 1 design x 1331 poses
    rate("compiled", "poses/s", fine.n, lambda: comp.local_index_values(p60, fine.poses))
    rate("compiled, full matrices", "poses/s", fine.n, lambda: hexa_sym.local_indices(d60, fine.poses))
    rate("compiled, +constraints", "poses/s", fine.n, lambda: comp.pose_quantities(p60, fine.poses))
    rate("casadi VM", "poses/s", fine.n, lambda: vm.local_index_values(p60, fine.poses))
    rate("numpy (cartesian M)", "poses/s", fine.n,
         lambda: numpy_local(p60[0], fine.poses, mass_assembly="cartesian"))
    rate("numpy (direct M)", "poses/s", fine.n, lambda: numpy_local(p60[0], fine.poses))
    # global indices, population x 27 poses
    rate("compiled", "designs/s", len(P), lambda: comp.global_quantities(P, grid.poses, grid.weights))
    rate("compiled, no fold", "designs/s", len(P),
         lambda: comp.global_quantities(P, grid.poses, grid.weights, fold=False))
    rate("casadi VM", "designs/s", n_vm, lambda: vm.global_quantities(P[:n_vm], grid.poses, grid.weights), 2)
    rate("numpy (cartesian M)", "designs/s", n_vm,
         lambda: numpy_local(P[:n_vm], grid.poses, mass_assembly="cartesian"), 2)
    rate("numpy (direct M)", "designs/s", n_vm, lambda: numpy_local(P[:n_vm], grid.poses), 2)

    if single:
        os.sched_setaffinity(0, all_cpus)
    t1 = best_time(lambda: comp.global_quantities(P, grid.poses, grid.weights, n_threads=1), args.repeat,
                   time.perf_counter)
    t2 = best_time(lambda: comp.global_quantities(P, grid.poses, grid.weights, n_threads=2), args.repeat,
                   time.perf_counter)

    print("hexa_sym evaluator benchmark")
    for k, v in info.items():
        print(f"  {k:9s} {v}")
    print(f"  pinned to one core: {single}; one-core rates from process CPU time, two-core from wall time")
    print(f"  compiled library: first build {first_build:.2f} s, cached load {cached_load:.3f} s")
    for kind in ("poses/s", "designs/s"):
        plain = next(r["rate"] for r in rows if r["kind"] == kind and r["what"] == "numpy (direct M)")
        fast = next(r["rate"] for r in rows if r["kind"] == kind and r["what"] == "numpy (cartesian M)")
        what = "local indices, 1 design x 1331 poses" if kind == "poses/s" else \
            f"global indices, {len(P)} random designs x 27 poses (VM and numpy timed on {n_vm})"
        print(f"\n{what}  [one core]")
        print(f"  {'':24s} {'rate':>14s} {'':9s} {'vs plain numpy':>15s} {'vs numpy, M regrouped':>22s}")
        for r in rows:
            if r["kind"] == kind:
                print(f"  {r['what']:24s} {r['rate']:14,.0f} {kind:9s} {r['rate'] / plain:14.1f}x "
                      f"{r['rate'] / fast:21.1f}x")
    print(f"\nfull-matrix local path (hexa_sym.local_indices, matrices returned), 1 design x 1331 poses "
          f"[one core], {args.rounds} interleaved rounds; load average before {_fmt_load(load_before)}, "
          f"after {_fmt_load(load_after)}")
    print(f"  {'round':>5s} {'indices only':>14s} {'full matrices':>14s} {'full, VM':>10s} {'numpy':>10s} "
          f"{'full / numpy':>13s} {'full time / indices-only time':>30s}")
    for i, r in enumerate(local_rounds):
        print(f"  {i:5d} {r['indices_only']:14,.0f} {r['full_matrices']:14,.0f} {r['full_matrices_vm']:10,.0f} "
              f"{r['numpy_direct']:10,.0f} {r['full_vs_numpy']:12.1f}x {r['full_vs_indices_only']:29.2f}x")
    med = {k: float(np.median([r[k] for r in local_rounds])) for k in ("full_vs_numpy", "full_vs_indices_only")}
    print(f"  median: full matrices {med['full_vs_numpy']:.1f}x the numpy baseline, "
          f"{med['full_vs_indices_only']:.2f}x the time of the indices-only path")
    comp_pose = next(r["rate"] for r in rows if r["kind"] == "poses/s" and r["what"] == "compiled")
    print(f"\n  compiled: {1e6 / comp_pose:.3f} us per pose (both indices, incl. two 6x6 SVDs)")
    print(f"\ntwo cores, compiled global indices: 1 thread {len(P) / t1:,.0f} designs/s, 2 threads "
          f"{len(P) / t2:,.0f} designs/s, scaling x{t1 / t2:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"machine": info, "first_build_s": first_build, "cached_load_s": cached_load,
                       "rows": rows, "threads": {"1": len(P) / t1, "2": len(P) / t2},
                       "local_rounds": local_rounds, "load_average": [load_before, load_after]}, f, indent=2)


if __name__ == "__main__":
    main()
