"""``hexa export`` (a design at a pose as a MuJoCo MJCF file) and ``hexa evaluate --plot`` (the robot drawn
in 3-D), both for every robot of the registry.

Registered by :func:`hexa_sym.cli.build_parser` through :func:`register`; the work is done by
:func:`hexa_sym.mjcf.export_mjcf` and :func:`hexa_sym.draw.save_robot_figure`.
"""
from __future__ import annotations

import logging
import os
from pathlib import Path

from hexa_sym.cli import CliError, parse_pose

log = logging.getLogger("hexa_sym.cli")

#: File suffixes ``--plot`` writes (matplotlib's formats without a display).
PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def check_output_file(path: str, option: str, suffixes) -> Path:
    """``path`` as a Path if a file with one of ``suffixes`` can be written there, else :class:`CliError`."""
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise CliError(f"{option} {path} must end in {' or '.join(suffixes)}; give a file name with that suffix")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise CliError(f"cannot write {option} {path}: the folder {folder} does not exist; create it or give "
                       "another path")
    if p.is_dir() or not os.access(folder, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise CliError(f"cannot write {option} {path}: {'it is a folder' if p.is_dir() else 'permission denied'}; "
                       "give a writable file path")
    return p


def _design(args):
    from hexa_sym.robots import get_robot
    return get_robot(args.robot).design.parse(args.design)


def check_plot(args) -> Path | None:
    """The ``--plot`` file of ``hexa evaluate`` checked before any work (None without ``--plot``)."""
    return None if args.plot is None else check_output_file(args.plot, "--plot", PLOT_SUFFIXES)


def write_plot(args, path: Path) -> None:
    """Draw the design of ``hexa evaluate`` at its first ``--pose`` (default the workspace centre) into ``path``."""
    from hexa_sym.draw import save_robot_figure
    pose = parse_pose(args.pose[0]) if args.pose else None
    # the model options (the Hexa's; `hexa evaluate` has refused them for a robot without options)
    opts = dict(branch=args.branch, arm_planes=args.arm_planes, inertia_frame=args.inertia_frame)
    save_robot_figure(_design(args), path, pose, options=opts)
    log.info("wrote the drawing %s", path)


def cmd_export(args) -> int:
    from hexa_sym.mjcf import export_mjcf
    out = check_output_file(args.out, "--out", (".xml",))
    design = _design(args)
    pose = parse_pose(args.pose) if args.pose else None
    export_mjcf(design, out, pose)
    where = "the workspace centre" if pose is None else f"pose {args.pose}"
    print(f"wrote {out}: {args.robot} at {where} (bodies platform, leg<i>_*; actuated joints act1..; keyframe home)")
    return 0


def register(subparsers) -> None:
    """Add ``hexa export`` to the CLI's sub-parsers."""
    from hexa_sym.robots import ROBOTS
    p = subparsers.add_parser(
        "export", help="write a design at a pose as a MuJoCo MJCF model (closed loops, actuators, keyframe home)",
        description="Write the MJCF model of one design: fixed base, platform body 'platform' with a free joint, "
                    "actuated joints act1.. in leg order, loops closed by <equality><connect site1 site2>, the mass "
                    "model's inertials, position actuators and the keyframe 'home' at --pose (docs/export.md).")
    p.add_argument("--robot", default="hexa", choices=list(ROBOTS), help="robot of --design (default hexa)")
    p.add_argument("--design", required=True, help="design string, as for `hexa evaluate --design`")
    p.add_argument("--pose", default=None,
                   help="x,y,z[m],rx,ry,rz[deg] of the model and its keyframe (default the workspace centre)")
    p.add_argument("--out", required=True, metavar="FILE.xml", help="the MJCF file to write")
    p.set_defaults(func=cmd_export)
