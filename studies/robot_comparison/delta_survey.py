"""Where the Delta robot can do its task, and its 1/k_M floor: the survey behind its bounds and constraints.

Run:  python studies/robot_comparison/delta_survey.py [--n 60000] [--seed 3]

The Delta's task is the Hexa's cube mirrored below the base (x, y in ±0.05 m, z in [−0.35, −0.25] m,
grid ``paper@z=-0.3``). Part 1 samples designs uniformly in a box much wider than the optimisation box,
evaluates them with the compiled evaluator and prints how many reach the whole cube, the distribution
of the passive-joint quantities and indices among them, the feasible counts for a few joint limits, and
the parameter ranges of each set. Part 2 sets the 1/k_M floor by the rule floor_survey.py states for the
Gough–Stewart platform: the floor removes the same share of the designs meeting every other constraint
as the Hexa's 0.04 removes for the Hexa (designs uniform in each robot's optimisation box).
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import hexa_sym as hs
from hexa_sym.compiled.generic import RobotEvaluator
from hexa_sym.robots import DELTA
from hexa_sym.workspace import make_grid

WIDE_LOWER = np.array([0.02, 0.01, 0.05, 0.10])
WIDE_UPPER = np.array([0.50, 0.30, 0.60, 0.90])
NAMES = [v.name for v in DELTA.variables]


def otherwise_feasible(c) -> np.ndarray:
    """True where every constraint column except inv_kM is satisfied."""
    keep = [i for i, n in enumerate(c.names) if n != "inv_kM"]
    return np.all(c.G[:, keep] <= 0, axis=1)


def ranges(label: str, X: np.ndarray, mask: np.ndarray) -> None:
    print(f"{label:<34} {mask.sum():>7}")
    if mask.any():
        print("    min " + "  ".join(f"{n}={v:.3f}" for n, v in zip(NAMES, X[mask].min(axis=0))))
        print("    max " + "  ".join(f"{n}={v:.3f}" for n, v in zip(NAMES, X[mask].max(axis=0))))


def wide_survey(n: int, seed: int) -> None:
    X = np.random.default_rng(seed).uniform(WIDE_LOWER, WIDE_UPPER, (n, 4))
    g = make_grid(DELTA.task_grid)
    r = RobotEvaluator(DELTA).global_quantities(DELTA.params(X), g.poses, g.weights)
    reach = r["frac_reachable"] == 1
    print(f"part 1: {n} designs uniform in {dict(zip(NAMES, zip(WIDE_LOWER, WIDE_UPPER)))}, grid {g.name}")
    print("quantiles 0/10/50/90/100 % among the designs that reach the cube:")
    for k in ("forearm_swing_cos", "elbow_cos", "reach_min", "min_inv_kJ", "min_inv_kM", "eta_J", "eta_M"):
        print(f"    {k:<18} {np.quantile(r[k][reach], [0, 0.1, 0.5, 0.9, 1]).round(4)}")
    swing = np.degrees(np.arccos(np.clip(r["forearm_swing_cos"], -1, 1)))
    elbow = np.degrees(np.arccos(np.clip(r["elbow_cos"], -1, 1)))
    print("designs reaching the cube within swing <= S and elbow deviation <= E (and also 1/k_J >= 0.2):")
    for s in (30, 40, 50):
        print("    " + "   ".join(f"S={s} E={e}: {(reach & (swing <= s) & (elbow <= e)).sum()} "
                                  f"({(reach & (swing <= s) & (elbow <= e) & (r['min_inv_kJ'] >= 0.2)).sum()})"
                                  for e in (60, 70, 80)))
    F = DELTA.quantity_floors(DELTA.params(X))
    limits = reach & np.all([r[q.name] >= F[:, k] for k, q in enumerate(DELTA.quantities)], axis=0)
    kj = limits & (r["min_inv_kJ"] >= DELTA.index_floors[0])
    ranges("reaches cube", X, reach)
    ranges("+ joint limits (40, 70 deg)", X, limits)
    ranges(f"+ 1/k_J >= {DELTA.index_floors[0]}", X, kj)
    ranges(f"+ 1/k_M >= {DELTA.index_floors[1]} (feasible)", X, kj & (r["min_inv_kM"] >= DELTA.index_floors[1]))
    lo, hi = DELTA.bounds
    inside = np.all((X >= lo) & (X <= hi), axis=1)
    print(f"samples inside the optimisation box {dict(zip(NAMES, zip(lo, hi)))}: {inside.sum()}, "
          f"of which feasible: {(kj & (r['min_inv_kM'] >= DELTA.index_floors[1]) & inside).sum()}")


def floor_survey(n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    hexa_floor = hs.ConstraintLimits().min_inv_kM
    ch = hs.constraint_values(rng.uniform(hs.BOUNDS_LOWER, hs.BOUNDS_UPPER, (n, 5)), "paper", mode="paper")
    oh = otherwise_feasible(ch)
    share = float(np.mean(ch.indices.min_inv_kM[oh] >= hexa_floor))
    lo, hi = DELTA.bounds
    cd = hs.constraint_values(rng.uniform(lo, hi, (n, 4)), DELTA.task_grid, robot="delta")
    od = otherwise_feasible(cd)
    kd = cd.indices.min_inv_kM[od]
    print(f"part 2: {n} designs per robot uniform in each optimisation box (seed {seed})")
    print(f"hexa (paper mode, paper grid): {oh.sum()} otherwise feasible; 1/k_M >= {hexa_floor} keeps {share:.3f}")
    print(f"delta ({DELTA.task_grid}): {od.sum()} otherwise feasible; min 1/k_M quantiles 10/50/90 %: "
          f"{np.quantile(kd, [0.1, 0.5, 0.9]).round(4)}")
    print(f"delta floor keeping the same share {share:.3f}: 1/k_M >= {np.quantile(kd, 1 - share):.4f} "
          f"(the floor in use, {DELTA.index_floors[1]}, keeps {np.mean(kd >= DELTA.index_floors[1]):.3f}; "
          f"0.04 keeps {np.mean(kd >= 0.04):.3f})")
    print(f"(swing limit {DELTA.limits.forearm_swing_max_deg} deg = cos {math.cos(math.radians(40)):.3f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60000)
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    wide_survey(args.n, args.seed)
    floor_survey(args.n // 3, args.seed + 2)


if __name__ == "__main__":
    main()
