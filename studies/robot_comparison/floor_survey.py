"""The Gough–Stewart floor on 1/k_M: the value that plays the role of the Hexa's 0.04.

Run:  python studies/robot_comparison/floor_survey.py [--n 20000] [--seed 5]

1/k_M = 1/cond₂(M J) mixes units (the Hexa's joints are revolute: kg·m² and rad; the Gough–Stewart's are
prismatic: kg and m), so the Hexa's floor 0.04 is not the same requirement for the Gough–Stewart platform.
The floor's role is to exclude designs with near-singular dynamic conditioning somewhere in the
workspace. Rule: choose the Gough–Stewart floor so that it removes the same share of the designs that
meet every other constraint as 0.04 removes for the Hexa.

For each robot, ``n`` designs uniform in its optimisation box are evaluated on the paper grid. Among the
designs that meet every constraint except the 1/k_M floor ("otherwise feasible"), the script prints the
share the Hexa's 0.04 keeps, and the quantile of the Gough–Stewart's min 1/k_M that keeps the same share.
"""
from __future__ import annotations

import argparse

import numpy as np

import hexa_sym as hs
from hexa_sym.robots import GOUGH_STEWART


def otherwise_feasible(c) -> np.ndarray:
    """True where every constraint column except inv_kM is satisfied."""
    keep = [i for i, n in enumerate(c.names) if n != "inv_kM"]
    return np.all(c.G[:, keep] <= 0, axis=1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    hexa_floor = hs.ConstraintLimits().min_inv_kM
    Xh = rng.uniform(hs.BOUNDS_LOWER, hs.BOUNDS_UPPER, (args.n, 5))
    ch = hs.constraint_values(Xh, "paper", mode="paper")
    oh = otherwise_feasible(ch)
    kh = ch.indices.min_inv_kM[oh]
    share = float(np.mean(kh >= hexa_floor))
    lo, hi = GOUGH_STEWART.bounds
    Xg = rng.uniform(lo, hi, (args.n, 6))
    cg = hs.constraint_values(Xg, "paper", robot="gough-stewart")
    og = otherwise_feasible(cg)
    kg = cg.indices.min_inv_kM[og]
    floor = float(np.quantile(kg, 1.0 - share)) if len(kg) else float("nan")
    print(f"{args.n} designs per robot, uniform in each optimisation box, paper grid (seed {args.seed})")
    print(f"hexa (paper mode): {oh.sum()} otherwise feasible; 1/k_M >= {hexa_floor} keeps {share:.3f} of them "
          f"(min 1/k_M quantiles 10/50/90 %: {np.quantile(kh, [0.1, 0.5, 0.9]).round(4)})")
    print(f"gough-stewart:     {og.sum()} otherwise feasible; min 1/k_M quantiles 10/50/90 %: "
          f"{np.quantile(kg, [0.1, 0.5, 0.9]).round(4) if len(kg) else 'n/a'}")
    print(f"gough-stewart floor keeping the same share {share:.3f}: 1/k_M >= {floor:.4f}")
    print(f"(at 0.04 it would keep {np.mean(kg >= 0.04) if len(kg) else float('nan'):.3f})")


if __name__ == "__main__":
    main()
