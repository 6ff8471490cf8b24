"""Fixed cost of an evaluation call: per-design cost of 45-design calls against one 2,025-design call.

Run:  python benchmarks/bench_calls.py [--problem hexa-paper] [--rounds 7] [--json out.json]

The same 2,025 random designs (uniform in the problem's bounds: feasible, infeasible and some that do not
exist) are evaluated through ``problem.evaluate_designs`` in 45 calls of 45 (an optimiser's generation, e.g.
moba's 44) and in one call, by the new path (objectives and constraints assembled in the compiled call,
``assembly="compiled"``) and by today's (``assembly="numpy"``: global indices from C, the constraint matrix
in numpy). The four measurements are interleaved, in a rotating order, in every round; each is the best of
``--repeat`` passes of process CPU time (the machine may be shared: CPU time is what one core spends, and the
load average is recorded). Printed: the per-design cost [us] of each, the small-to-bulk ratio of each path
(target: at most 1.2 with the new path) and the new-to-today ratios, each as median [min, max] over the rounds.
"""
from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from timing import fmt, machine, summary  # noqa: E402

from hexa_sym import problems  # noqa: E402

N_BULK, N_SMALL = 2025, 45


def per_design(problem, X, size: int, repeat: int) -> float:
    """Best over ``repeat`` passes of the CPU time per design [us] of evaluating X in calls of ``size``."""
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        for s in range(0, len(X), size):
            problem.evaluate_designs(X[s:s + size])
        best = min(best, time.process_time() - t)
    return best / len(X) * 1e6


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default="hexa-paper")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    info = machine()
    paths = {}
    for assembly in ("compiled", "numpy"):
        paths[assembly] = problems.get(args.problem)
        if hasattr(paths[assembly], "assembly"):
            paths[assembly].assembly = assembly
    rng = np.random.default_rng(0)
    p = paths["numpy"]
    X = p.xl + (p.xu - p.xl) * rng.random((N_BULK, p.n_var))
    F0, G0, _ = paths["compiled"].evaluate_designs(X)
    F1, G1, _ = p.evaluate_designs(X)
    same = bool(np.array_equal(F0, F1) and np.array_equal(G0, G1))
    cases = [(a, s) for a in paths for s in (N_SMALL, N_BULK)]
    rounds = {c: [] for c in cases}
    for r in range(args.rounds):
        for k in range(len(cases)):
            a, s = cases[(k + r) % len(cases)]
            rounds[(a, s)].append(per_design(paths[a], X, s, args.repeat))
    us = {f"{a} {s}": summary(v) for (a, s), v in rounds.items()}
    ratio = {f"{a} {N_SMALL}/{N_BULK}": summary(np.array(rounds[(a, N_SMALL)]) / rounds[(a, N_BULK)]) for a in paths}
    ratio.update({f"new/today {s}": summary(np.array(rounds[("compiled", s)]) / rounds[("numpy", s)])
                  for s in (N_SMALL, N_BULK)})
    out = {"machine": info, "load_average_after": list(os.getloadavg()), "problem": args.problem,
           "feasible": int((G0 <= 0).all(axis=1).sum()), "results_identical": same,
           "per_design_us": us, "ratios": ratio}
    print(f"{args.problem}: {N_BULK} random designs ({out['feasible']} feasible), {args.rounds} rounds, "
          f"CPU {info['cpu']} {info['cpu_flags']}, load {info['load_average']} -> {out['load_average_after']}")
    if not hasattr(p, "assembly"):
        print("(this problem has no assembly option: both paths run the same code, the ratios show the noise)")
    print(f"results of both paths identical: {same}")
    for k, v in us.items():
        print(f"  {k:>14} designs/call: {fmt(v, ' us/design')}")
    for k, v in ratio.items():
        print(f"  {k:>18}: {fmt(v)}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return out


if __name__ == "__main__":
    main()
