"""``hexa evaluate --robot`` and ``hexa codegen --robot`` for the robots other than the Hexa.

Called by :mod:`hexa_sym.cli` when ``--robot`` names another robot of :data:`hexa_sym.robots.ROBOTS`;
the Hexa keeps its own output format there.
"""
from __future__ import annotations

import json
import math

import numpy as np

from hexa_sym.cli import CliError, format_number, parse_grid, parse_pose
from hexa_sym.serialize import jsonable

_DEFAULT_MODEL_OPTIONS = {"branch": "out", "arm_planes": "pair", "inertia_frame": "RIRt"}


def _refuse_model_options(args) -> None:
    changed = [k for k, v in _DEFAULT_MODEL_OPTIONS.items() if getattr(args, k) != v]
    if changed:
        raise CliError(f"--{changed[0].replace('_', '-')} is a Hexa model option; robot {args.robot} has none")


def _design_text(design) -> str:
    return " ".join(f"{v.name}={x:g}" for v, x in zip(design.model.variables, design.as_array()))


def evaluate_robot(args) -> int:
    """Local (``--pose``) or global indices of one design of ``args.robot``."""
    from hexa_sym import global_indices, local_indices
    from hexa_sym.robots import get_robot
    _refuse_model_options(args)
    design = get_robot(args.robot).design.parse(args.design)
    names = [v.name for v in design.model.variables]
    ddict = dict(zip(names, design.as_array().tolist()))
    if args.pose:
        poses = np.array([parse_pose(p) for p in args.pose])
        r = local_indices(design, poses, backend=args.backend)
        if args.json:
            print(json.dumps(jsonable({"robot": args.robot, "design": ddict, "poses": poses,
                                       **{k: r[k] for k in ("theta", "J", "J_d", "M", "inv_kJ", "inv_kM",
                                                            "reachable")}})))
            return 0
        print(f"robot   {args.robot}")
        print(f"design  {_design_text(design)}")
        print(f"{'x':>8} {'y':>8} {'z':>8} {'rx°':>7} {'ry°':>7} {'rz°':>7} {'reach':>6} {'1/k_J':>10} "
              f"{'1/k_M':>10}   actuated variables")
        for q, ok, kj, km, th in zip(poses, r.reachable, r.inv_kJ, r.inv_kM, r.theta):
            ths = " ".join(f"{t:7.4f}" if math.isfinite(t) else "    nan" for t in th)
            print(f"{q[0]:8.4f} {q[1]:8.4f} {q[2]:8.4f} {math.degrees(q[3]):7.2f} {math.degrees(q[4]):7.2f} "
                  f"{math.degrees(q[5]):7.2f} {'yes' if ok else 'no':>6} {format_number(kj):>10} {format_number(km):>10}   {ths}")
        return 0
    g = global_indices(design, grid=parse_grid(args.grid or design.model.task_grid), backend=args.backend)
    keys = ("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable")
    vals = {k: float(g[k][0]) for k in keys}
    vals.update({k: float(v[0]) for k, v in g.quantities.items()})
    if args.json:
        print(json.dumps(jsonable({"robot": args.robot, "design": ddict, "grid": g.grid, **vals})))
        return 0
    print(f"robot   {args.robot}")
    print(f"design  {_design_text(design)}")
    print(f"grid    {g.grid}")
    for k, v in vals.items():
        print(f"{k:18s} {format_number(v)}")
    return 0


def codegen_robot(args) -> int:
    """Write the standalone C bundle of ``args.robot``."""
    from hexa_sym.robots import get_robot
    from hexa_sym.compiled.generic import write_robot_bundle
    _refuse_model_options(args)
    entry = get_robot(args.robot)
    design = entry.design.parse(args.design or entry.example)
    files = write_robot_bundle(entry.model(), args.out, design.as_array())
    print(f"wrote {len(files)} files to {args.out}: {', '.join(p.name for p in files)}")
    print(f"build with: make -C {args.out}   then run: {args.out}/example")
    return 0
