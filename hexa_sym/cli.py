"""Command line interface: ``hexa evaluate | table2 | codegen | optimize | compare | figures``.

The CLI prints; the library logs. Bad input exits with status 2 and a one-line message.
"""
from __future__ import annotations

import argparse
import importlib
import json
import logging
import math
import sys
from typing import Sequence

import numpy as np

from .errors import HexaError
from .serialize import jsonable as _jsonable

log = logging.getLogger("hexa_sym")


class CliError(Exception):
    """A user error reported on one line."""


def _parse_pose(text: str) -> list[float]:
    parts = [s for s in text.replace(";", ",").split(",") if s.strip()]
    if len(parts) != 6:
        raise CliError(f"--pose needs 6 comma-separated numbers x,y,z [m],rx,ry,rz [deg]; got {text!r}")
    try:
        v = [float(s) for s in parts]
    except ValueError:
        raise CliError(f"--pose has a non-numeric value: {text!r}") from None
    return v[:3] + [math.radians(a) for a in v[3:]]


def _parse_grid(text: str):
    return int(text) if text.strip().isdigit() else text


def _fmt(v, nd=6):
    return "nan" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{nd}f}"


# --------------------------------------------------------------------------- evaluate
def cmd_evaluate(args) -> int:
    from . import Design, global_indices, local_indices
    design = Design.parse(args.design)
    backend = args.backend
    opts = dict(branch=args.branch, arm_planes=args.arm_planes, inertia_frame=args.inertia_frame)
    if args.pose:
        poses = np.array([_parse_pose(p) for p in args.pose])
        r = local_indices(design, poses, backend=backend, **opts)
        keys = ("theta", "J", "J_d", "M", "inv_kJ", "inv_kM", "reachable")
        if args.json:
            print(json.dumps(_jsonable({"design": _design_dict(design), "poses": poses,
                                        **{k: r[k] for k in keys}})))
            return 0
        print(f"design  {_design_str(design)}")
        print(f"{'x':>8} {'y':>8} {'z':>8} {'rx°':>7} {'ry°':>7} {'rz°':>7} {'reach':>6} {'1/k_J':>10} "
              f"{'1/k_M':>10}   theta [deg]")
        for q, ok, kj, km, th in zip(poses, r.reachable, r.inv_kJ, r.inv_kM, r.theta):
            ths = " ".join(f"{math.degrees(t):7.3f}" if math.isfinite(t) else "    nan" for t in th)
            print(f"{q[0]:8.4f} {q[1]:8.4f} {q[2]:8.4f} {math.degrees(q[3]):7.2f} {math.degrees(q[4]):7.2f} "
                  f"{math.degrees(q[5]):7.2f} {'yes' if ok else 'no':>6} {_fmt(kj):>10} {_fmt(km):>10}   {ths}")
        return 0
    g = global_indices(design, grid=_parse_grid(args.grid), backend=backend, **opts)
    keys = ("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable")
    vals = {k: float(g[k][0]) for k in keys}
    if args.json:
        print(json.dumps(_jsonable({"design": _design_dict(design), "grid": g.grid, **vals})))
        return 0
    print(f"design  {_design_str(design)}")
    print(f"grid    {g.grid}")
    for k in keys:
        print(f"{k:15s} {_fmt(vals[k])}")
    return 0


def _design_dict(d):
    return {"r_B": d.r_B, "r_P": d.r_P, "theta_P": d.theta_P_deg, "l1": d.l1, "l2": d.l2,
            "theta_B": d.theta_B_deg}


def _design_str(d):
    return (f"r_B={d.r_B:g} r_P={d.r_P:g} theta_P={d.theta_P_deg:g}° l1={d.l1:g} l2={d.l2:g} "
            f"(theta_B={d.theta_B_deg:.4f}°)")


# --------------------------------------------------------------------------- table2
def cmd_table2(args) -> int:
    from . import global_indices
    from .paper import TABLE2, table2_designs
    g = global_indices(table2_designs(), grid=_parse_grid(args.grid), backend=args.backend)
    rows = []
    for row, ej, em in zip(TABLE2, g.eta_J, g.eta_M):
        rows.append({"point": int(row[0]), "eta_J": ej, "eta_J_paper": row[1], "dev_J_pct": (ej / row[1] - 1) * 100,
                     "eta_M": em, "eta_M_paper": row[2], "dev_M_pct": (em / row[2] - 1) * 100})
    if args.json:
        print(json.dumps(_jsonable({"grid": g.grid, "rows": rows})))
        return 0
    print(f"Table 2 of Mirshekari et al. (2016) re-evaluated by hexa_sym (grid {g.grid}, backend "
          f"{args.backend})")
    print(f"{'pt':>4} {'eta_J':>8} {'paper':>8} {'dev %':>8}   {'eta_M':>8} {'paper':>8} {'dev %':>8}")
    for r in rows:
        print(f"{r['point']:>4} {r['eta_J']:8.5f} {r['eta_J_paper']:8.4f} {r['dev_J_pct']:+8.3f}   "
              f"{r['eta_M']:8.5f} {r['eta_M_paper']:8.4f} {r['dev_M_pct']:+8.3f}")
    return 0


# --------------------------------------------------------------------------- codegen
def cmd_codegen(args) -> int:
    from .codegen import write_bundle
    files = write_bundle(args.out, dict(branch=args.branch, arm_planes=args.arm_planes,
                                        inertia_frame=args.inertia_frame))
    print(f"wrote {len(files)} files to {args.out}: {', '.join(p.name for p in files)}")
    print(f"build with: make -C {args.out}   then run: {args.out}/example")
    return 0


def _add_model_options(p):
    p.add_argument("--branch", default="out", choices=["out", "in"], help="IK branch (default elbow out)")
    p.add_argument("--arm-planes", default="pair", choices=["pair", "radial"])
    p.add_argument("--inertia-frame", default="RIRt", choices=["RIRt", "RtIR"])


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="hexa", description="hexa_sym: Hexa (6-RUS) parallel robot design tools")
    ap.add_argument("-v", "--verbose", action="count", default=0, help="log more (-v info, -vv debug)")
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("evaluate", help="local or global indices of one design")
    p.add_argument("--design", required=True,
                   help="r_B=..,r_P=..,theta_P=..(deg),l1=..,l2=.. e.g. r_B=0.1912,r_P=0.1498,"
                        "theta_P=119.9891,l1=0.25,l2=0.4162")
    p.add_argument("--pose", action="append", help="x,y,z[m],rx,ry,rz[deg]; repeatable; local indices")
    p.add_argument("--grid", default="paper", help="paper | N | cells:N | gauss:N (global indices)")
    p.add_argument("--json", action="store_true", help="one JSON object (NaN as null)")
    p.add_argument("--backend", default="compiled", choices=["compiled", "casadi"])
    _add_model_options(p)
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("table2", help="the paper's Table 2 designs re-evaluated beside the printed values")
    p.add_argument("--grid", default="paper")
    p.add_argument("--json", action="store_true")
    p.add_argument("--backend", default="compiled", choices=["compiled", "casadi"])
    p.set_defaults(func=cmd_table2)

    p = sub.add_parser("codegen", help="write the standalone C bundle (sources, header, Makefile, example.c)")
    p.add_argument("--out", required=True, help="output folder")
    _add_model_options(p)
    p.set_defaults(func=cmd_codegen)

    for modname in _EXTRA_COMMANDS:
        try:
            mod = importlib.import_module(f"hexa_sym.{modname}")
        except ModuleNotFoundError as exc:
            if exc.name != f"hexa_sym.{modname}":
                raise
            continue
        mod.register(sub)
    return ap


# modules that add sub-commands: each has register(subparsers); their commands' functions return an exit code
_EXTRA_COMMANDS = ("cli_optim", "cli_figures", "cli_reference")


def main(argv: Sequence[str] | None = None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        return int(args.func(args) or 0)
    except (CliError, HexaError, ValueError) as exc:
        print(f"hexa: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hexa: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
