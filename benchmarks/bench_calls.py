"""Fixed cost of an evaluation call: per-design cost of 45-design calls against one 2,025-design call.

Run:  python benchmarks/bench_calls.py [--problem hexa-paper [gough-stewart delta ...]] [--rounds 7] [--json out.json]

For each problem of the suite named (default hexa-paper; ``all`` for every one), the same 2,025 random designs
(uniform in the problem's bounds: feasible, infeasible and some that do not exist) are evaluated through
``problem.evaluate_designs`` in 45 calls of 45 (an optimiser's generation, e.g. moba's 44) and in one call, by
the new path (objectives and constraints assembled in the compiled call, ``assembly="compiled"``: the Hexa's
``hexa_eval_problem``, the contract robots' ``robot_eval_problem``) and by today's (``assembly="numpy"``: global
indices from C, the constraint matrix in numpy). The four measurements are interleaved, in a rotating order, in
every round; each is the best of ``--repeat`` passes of process CPU time (the machine may be shared: CPU time is
what one core spends, and the load average is recorded). Printed: whether both paths give the same bits, the
per-design cost [us] of each, the small-to-bulk ratio of each path (target: at most 1.2 with the new path) and
the new-to-today ratios, each as median [min, max] over the rounds.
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


def bench(name: str, rounds: int, repeat: int) -> dict:
    """The measurements of one problem (see the module docstring); prints them and returns the record."""
    load_before = list(os.getloadavg())
    paths = {}
    for assembly in ("compiled", "numpy"):
        paths[assembly] = problems.get(name)
        if hasattr(paths[assembly], "assembly"):
            paths[assembly].assembly = assembly
    rng = np.random.default_rng(0)
    p = paths["numpy"]
    X = p.xl + (p.xu - p.xl) * rng.random((N_BULK, p.n_var))
    F0, G0, ix = paths["compiled"].evaluate_designs(X)
    F1, G1, _ = p.evaluate_designs(X)
    same = F0.tobytes() == F1.tobytes() and G0.tobytes() == G1.tobytes()
    cases = [(a, s) for a in paths for s in (N_SMALL, N_BULK)]
    per_round = {c: [] for c in cases}
    for r in range(rounds):
        for k in range(len(cases)):
            a, s = cases[(k + r) % len(cases)]
            per_round[(a, s)].append(per_design(paths[a], X, s, repeat))
    us = {f"{a} {s}": summary(v) for (a, s), v in per_round.items()}
    ratio = {f"{a} {N_SMALL}/{N_BULK}": summary(np.array(per_round[(a, N_SMALL)]) / per_round[(a, N_BULK)])
             for a in paths}
    ratio.update({f"new/today {s}": summary(np.array(per_round[("compiled", s)]) / per_round[("numpy", s)])
                  for s in (N_SMALL, N_BULK)})
    out = {"problem": name, "load_average_before": load_before, "load_average_after": list(os.getloadavg()),
           "existing": int(np.sum(ix.valid)), "feasible": int((G0 <= 0).all(axis=1).sum()),
           "has_assembly_option": hasattr(p, "assembly"), "results_identical": same,
           "per_design_us": us, "ratios": ratio}
    print(f"{name}: {N_BULK} random designs ({out['existing']} exist, {out['feasible']} feasible), {rounds} rounds, "
          f"load {load_before} -> {out['load_average_after']}")
    if not out["has_assembly_option"]:
        print("(this problem has no assembly option: both paths run the same code, the ratios show the noise)")
    print(f"results of both paths bitwise identical: {same}")
    for k, v in us.items():
        print(f"  {k:>14} designs/call: {fmt(v, ' us/design')}")
    for k, v in ratio.items():
        print(f"  {k:>18}: {fmt(v)}")
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", nargs="+", default=["hexa-paper"],
                    help=f"suite problems ({', '.join(problems.NAMES)}) or 'all'")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    names = list(problems.NAMES) if args.problem == ["all"] else args.problem
    for name in names:
        try:
            problems.spec(name)                # an unknown name fails before any measurement
        except ValueError as exc:
            ap.error(str(exc))
    info = machine()
    print(f"CPU {info['cpu']} {info['cpu_flags']}, {info['cores']} cores, numpy {info['numpy']}, cc {info['cc']}")
    out = {"machine": info, "problems": [bench(name, args.rounds, args.repeat) for name in names]}
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return out


if __name__ == "__main__":
    main()
