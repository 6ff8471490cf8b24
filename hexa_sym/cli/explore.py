"""``hexa explore``: a front as one self-contained interactive HTML page (docs/explorer.md).

Registered by :func:`hexa_sym.cli.build_parser` through :func:`register`.
"""
from __future__ import annotations

import time
from pathlib import Path

from hexa_sym.cli import CliError


def cmd_explore(args) -> int:
    from hexa_sym.explore import write_explorer
    from hexa_sym.serialize import ensure_output_dir
    out = Path(args.out)
    if out.suffix.lower() not in (".html", ".htm"):
        raise CliError(f"--out {args.out} must name an .html file; e.g. --out front.html")
    if out.is_dir():
        raise CliError(f"--out {args.out} is a folder; give an .html file name")
    for s in args.source:
        if not Path(s).exists():
            raise CliError(f"SOURCE {s} does not exist; give a run, compare or reference directory, or a front CSV")
    if str(out.parent) not in ("", "."):
        ensure_output_dir(out.parent)
    t0 = time.perf_counter()
    write_explorer(args.source, out, problem=args.problem, mjcf=not args.no_mjcf)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB) in {time.perf_counter() - t0:.1f} s; open it in a "
          "browser (no network needed)")
    return 0


def register(subparsers) -> None:
    """Add the ``explore`` sub-command to the ``hexa`` parser."""
    from hexa_sym.problems import NAMES
    p = subparsers.add_parser(
        "explore", help="interactive HTML explorer of a front (self-contained: opens from file://, no network)",
        description="Write one HTML file showing the fronts of SOURCE (a run directory, a compare directory, "
                    "a reference directory or a front CSV; several of one problem may be given): the front, "
                    "parallel coordinates, picks (knee, pseudo-weights, epsilon query), and per design its "
                    "variables, objectives, constraint margins, a 3-D drawing at any grid pose and maps of "
                    "1/k_J and 1/k_M, every number computed by hexa_sym at full precision.")
    p.add_argument("source", nargs="+", metavar="SOURCE", help="run, compare or reference directory, or front CSV")
    p.add_argument("--out", required=True, metavar="FILE.html", help="the HTML file to write")
    p.add_argument("--problem", default=None, choices=list(NAMES),
                   help="the problem of a bare front CSV (directories name their own)")
    p.add_argument("--no-mjcf", action="store_true", help="do not embed each design's MJCF text")
    p.set_defaults(func=cmd_explore)
