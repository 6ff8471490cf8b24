"""Where the Gough–Stewart platform can do the Hexa's task: the survey behind its design bounds.

Run:  python studies/robot_comparison/bounds_survey.py [--n 60000] [--seed 3]

Samples designs uniformly in a box wider than the optimisation box, evaluates them on the paper grid
(the workspace cube x, y in ±0.05 m, z in [0.25, 0.35] m) with the compiled evaluator, and prints how
many reach the whole cube, how many of those keep the joint-angle and leg-clearance limits, how many
also meet the local index floors (GOUGH_STEWART.index_floors: 1/k_J >= 0.2, 1/k_M >= 0.025; the bounds
were chosen with the Hexa's 0.04 before floor_survey.py set the Gough-Stewart's own), and the parameter
ranges of each set. The ranges are what the bounds in hexa_sym/robots/gough_stewart/model.py are chosen around.
"""
from __future__ import annotations

import argparse

import numpy as np

from hexa_sym.robots import GOUGH_STEWART as GS
from hexa_sym.compiled.generic import RobotEvaluator
from hexa_sym.workspace import make_grid

WIDE_LOWER = np.array([0.10, 0.05, 5.0, 5.0, 0.15, 0.20])
WIDE_UPPER = np.array([0.45, 0.35, 115.0, 115.0, 0.45, 0.90])


def survey(X: np.ndarray) -> dict[str, np.ndarray]:
    P = GS.params(X)
    g = make_grid("paper")
    r = RobotEvaluator(GS).global_quantities(P, g.poses, g.weights)
    F = GS.quantity_floors(P)
    reach = r["frac_reachable"] == 1
    limits = reach & np.all([r[q.name] >= F[:, k] for k, q in enumerate(GS.quantities)], axis=0)
    kJ, kM = GS.index_floors
    feasible = limits & (r["min_inv_kJ"] >= kJ) & (r["min_inv_kM"] >= kM)
    return {"exists": GS.params_valid(P), "reaches cube": reach, "+ joint/clearance limits": limits,
            "+ index floors (feasible)": feasible, "_r": r}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60000)
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    X = np.random.default_rng(args.seed).uniform(WIDE_LOWER, WIDE_UPPER, (args.n, 6))
    res = survey(X)
    r = res.pop("_r")
    names = [v.name for v in GS.variables]
    print(f"{args.n} designs uniform in {dict(zip(names, zip(WIDE_LOWER, WIDE_UPPER)))}")
    for label, mask in res.items():
        print(f"{label:<28} {mask.sum():>7}")
        if mask.any() and label != "exists":
            print("    min " + "  ".join(f"{n}={v:.3f}" for n, v in zip(names, X[mask].min(axis=0))))
            print("    max " + "  ".join(f"{n}={v:.3f}" for n, v in zip(names, X[mask].max(axis=0))))
    lim = res["+ joint/clearance limits"]
    small = lim & (X[:, 1] <= 0.15)
    if small.any():
        print(f"best min 1/k_M with r_P <= 0.15 m (the Hexa's platforms): {np.nanmax(r['min_inv_kM'][small]):.4f}")
    lo, hi = GS.bounds
    inside = np.all((X >= lo) & (X <= hi), axis=1)
    print(f"feasible samples inside the optimisation box: {(res['+ index floors (feasible)'] & inside).sum()}"
          f" of {res['+ index floors (feasible)'].sum()}")


if __name__ == "__main__":
    main()
