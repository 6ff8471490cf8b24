"""Command line interface: ``hexa evaluate | table2 | codegen | optimize | compare | figures | export`` (and the
commands other modules register).

The CLI prints; the library logs. Bad input exits with status 2 and a one-line message.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import logging
import math
import sys
from typing import Sequence

import numpy as np

from hexa_sym.errors import CliError, HexaError
from hexa_sym.robots import get_robot
from hexa_sym.serialize import jsonable

log = logging.getLogger("hexa_sym")


def parse_pose(text: str) -> list[float]:
    """``--pose x,y,z,rx,ry,rz`` (metres, degrees) -> [x, y, z, rx, ry, rz] in metres and radians."""
    parts = [s for s in text.replace(";", ",").split(",") if s.strip()]
    if len(parts) != 6:
        raise CliError(f"--pose needs 6 comma-separated numbers x,y,z [m],rx,ry,rz [deg]; got {text!r}")
    try:
        v = [float(s) for s in parts]
    except ValueError:
        raise CliError(f"--pose has a non-numeric value: {text!r}; give 6 numbers x,y,z [m],rx,ry,rz "
                       "[deg]") from None
    return v[:3] + [math.radians(a) for a in v[3:]]


def parse_grid(text: str):
    """``--grid`` text -> a grid spec for :func:`hexa_sym.make_grid` (a bare integer becomes an int)."""
    return int(text) if text.strip().isdigit() else text


def format_number(v, nd=6):
    """``v`` with ``nd`` decimals, or "nan" for None and non-finite values (the CLI's tables)."""
    return "nan" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{nd}f}"


# --------------------------------------------------------------------------- evaluate
def cmd_evaluate(args) -> int:
    from hexa_sym.cli.export import check_plot, write_plot
    plot = check_plot(args)
    status = _evaluate(args)
    if plot is not None:
        write_plot(args, plot)
    return status


def _evaluate(args) -> int:
    from hexa_sym import Design, global_indices, local_indices
    if get_robot(args.robot).options is None:         # a robot without model options: the contract's report
        from hexa_sym.cli.robots import evaluate_robot
        return evaluate_robot(args)
    design = Design.parse(args.design)
    backend = args.backend
    opts = dict(branch=args.branch, arm_planes=args.arm_planes, inertia_frame=args.inertia_frame)
    if args.pose:
        poses = np.array([parse_pose(p) for p in args.pose])
        r = local_indices(design, poses, backend=backend, **opts)
        keys = ("theta", "J", "J_d", "M", "inv_kJ", "inv_kM", "reachable", "singular")
        if args.json:
            print(json.dumps(jsonable({"design": _design_dict(design), "poses": poses,
                                        **{k: r[k] for k in keys}})))
            return 0
        print(f"design  {_design_str(design)}")
        print(f"{'x':>8} {'y':>8} {'z':>8} {'rx°':>7} {'ry°':>7} {'rz°':>7} {'reach':>6} {'1/k_J':>10} "
              f"{'1/k_M':>10}   theta [deg]")
        for q, ok, sg, kj, km, th in zip(poses, r.reachable, r.singular, r.inv_kJ, r.inv_kM, r.theta):
            ths = " ".join(f"{math.degrees(t):7.3f}" if math.isfinite(t) else "    nan" for t in th)
            print(f"{q[0]:8.4f} {q[1]:8.4f} {q[2]:8.4f} {math.degrees(q[3]):7.2f} {math.degrees(q[4]):7.2f} "
                  f"{math.degrees(q[5]):7.2f} {'yes' if ok else 'sing.' if sg else 'no':>6} {format_number(kj):>10} {format_number(km):>10}   {ths}")
        return 0
    g = global_indices(design, grid=parse_grid(args.grid or "paper"), backend=backend, **opts)
    keys = ("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable")
    vals = {k: float(g[k][0]) for k in keys}
    if args.json:
        print(json.dumps(jsonable({"design": _design_dict(design), "grid": g.grid, **vals})))
        return 0
    print(f"design  {_design_str(design)}")
    print(f"grid    {g.grid}")
    for k in keys:
        print(f"{k:15s} {format_number(vals[k])}")
    return 0


def _design_dict(d):
    return {"r_B": d.r_B, "r_P": d.r_P, "theta_P": d.theta_P_deg, "l1": d.l1, "l2": d.l2,
            "theta_B": d.theta_B_deg}


def _design_str(d):
    return (f"r_B={d.r_B:g} r_P={d.r_P:g} theta_P={d.theta_P_deg:g}° l1={d.l1:g} l2={d.l2:g} "
            f"(theta_B={d.theta_B_deg:.4f}°)")


# --------------------------------------------------------------------------- table2
def cmd_table2(args) -> int:
    from hexa_sym import global_indices
    from hexa_sym.robots.hexa.paper import TABLE2, table2_designs
    g = global_indices(table2_designs(), grid=parse_grid(args.grid), backend=args.backend)
    rows = []
    for row, ej, em in zip(TABLE2, g.eta_J, g.eta_M):
        rows.append({"point": int(row[0]), "eta_J": ej, "eta_J_paper": row[1], "dev_J_pct": (ej / row[1] - 1) * 100,
                     "eta_M": em, "eta_M_paper": row[2], "dev_M_pct": (em / row[2] - 1) * 100})
    if args.json:
        print(json.dumps(jsonable({"grid": g.grid, "rows": rows})))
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
    if get_robot(args.robot).fast_evaluator is None:  # the contract's bundle; else the fast evaluator's C
        from hexa_sym.cli.robots import codegen_robot
        return codegen_robot(args)
    from hexa_sym.compiled.codegen import write_bundle
    from hexa_sym.serialize import ensure_output_dir
    ensure_output_dir(args.out)
    files = write_bundle(args.out, dict(branch=args.branch, arm_planes=args.arm_planes,
                                        inertia_frame=args.inertia_frame))
    print(f"wrote {len(files)} files to {args.out}: {', '.join(p.name for p in files)}")
    print(f"build with: make -C {args.out}   then run: {args.out}/example")
    return 0


def _add_robot_option(p):
    from hexa_sym.robots import ROBOTS
    p.add_argument("--robot", default="hexa", choices=list(ROBOTS),
                   help="robot of --design (default hexa); gough-stewart designs are r_B=..,r_P=..,theta_B=..,"
                        "theta_P=..(deg),l_min=..,l_max=.. [m]")


def _add_model_options(p):
    p.add_argument("--branch", default="out", choices=["out", "in"], help="IK branch (default elbow out)")
    p.add_argument("--arm-planes", default="pair", choices=["pair", "radial"])
    p.add_argument("--inertia-frame", default="RIRt", choices=["RIRt", "RtIR"])


class _Parser(argparse.ArgumentParser):
    """argparse with the CLI's one-line error (``hexa: error: ...; ...``) and exit status 2."""

    def error(self, message):
        raise CliError(f"{message}; see `{self.prog} --help`")


def _int_at_least(text: str, lo: int, what: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a {what} integer, got {text!r}") from None
    if v < lo:
        raise argparse.ArgumentTypeError(f"expected a {what} integer (>= {lo}), got {v}")
    return v


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (threads, budgets, sizes)."""
    return _int_at_least(text, 1, "positive")


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0 (seeds)."""
    return _int_at_least(text, 0, "non-negative")


def build_parser() -> argparse.ArgumentParser:
    from hexa_sym import __version__
    ap = _Parser(prog="hexa", description="hexa_sym: design tools for parallel robots (the 6-RUS Hexa and the 6-UPS Gough–Stewart platform)")
    ap.add_argument("--version", action="version", version=f"hexa (hexa_sym) {__version__}")
    ap.add_argument("-v", "--verbose", action="count", default=0,
                    help="log more (-v info of every module and tracebacks of internal errors, -vv debug)")
    ap.add_argument("-q", "--quiet", dest="global_quiet", action="store_true",
                    help="no progress bars and no progress lines (warnings and errors only)")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("evaluate", help="local or global indices of one design")
    p.add_argument("--design", required=True,
                   help="r_B=..,r_P=..,theta_P=..(deg),l1=..,l2=.. e.g. r_B=0.1912,r_P=0.1498,"
                        "theta_P=119.9891,l1=0.25,l2=0.4162")
    p.add_argument("--pose", action="append", help="x,y,z[m],rx,ry,rz[deg]; repeatable; local indices")
    p.add_argument("--grid", default=None, help="paper | N | cells:N | gauss:N, '@z=Z' moves the cube (global "
                                               "indices; default the robot's task grid: paper for the Hexa)")
    p.add_argument("--json", action="store_true", help="one JSON object (NaN as null)")
    p.add_argument("--backend", default="compiled", choices=["compiled", "casadi"])
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="also draw the robot in 3-D at the (first) --pose, default the workspace centre (.png, .pdf "
                        "or .svg)")
    _add_robot_option(p)
    _add_model_options(p)
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("table2", help="the paper's Table 2 designs re-evaluated beside the printed values")
    p.add_argument("--grid", default="paper")
    p.add_argument("--json", action="store_true")
    p.add_argument("--backend", default="compiled", choices=["compiled", "casadi"])
    p.set_defaults(func=cmd_table2)

    p = sub.add_parser("codegen", help="write the standalone C bundle (sources, header, Makefile, example.c)")
    p.add_argument("--out", required=True, help="output folder")
    _add_robot_option(p)
    p.add_argument("--design", default=None,
                   help="design of the example program (another robot than the Hexa; default: a design that "
                        "reaches the paper grid)")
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
    for p in sub.choices.values():       # -v and -q also after the command name (hexa optimize -v ...)
        p.add_argument("-v", "--verbose", dest="sub_verbose", action="count", default=0,
                       help="as `hexa -v`: log more (-vv debug), tracebacks of internal errors")
        try:
            p.add_argument("-q", "--quiet", dest="quiet", action="store_true",
                           help="no progress bars or progress lines (warnings and errors only)")
        except argparse.ArgumentError:   # the command has its own --quiet: add the short form
            p.add_argument("-q", dest="quiet", action="store_true", help=argparse.SUPPRESS)
    return ap


# modules that add sub-commands: each has register(subparsers); their commands' functions return an exit code
_EXTRA_COMMANDS = ("cli.optim", "cli.figures", "cli.reference", "cli.explore", "cli.export")


#: Loggers whose INFO lines are the CLI's progress lines (one per stage) without -v.
STAGE_LOGGERS = ("hexa_sym.cli", "hexa_sym.compiled.compile", "hexa_sym.study", "hexa_sym.optim.benchmark.compare",
                 "hexa_sym.distributed")


class _Format(logging.Formatter):
    def format(self, record):
        msg = record.getMessage()
        if record.levelno >= logging.WARNING:
            return f"hexa: {record.levelname.lower()}: {msg}"
        return f"hexa [{self.formatTime(record, '%H:%M:%S')}] {msg}"


def _configure_logging(verbose: int, quiet: bool) -> None:
    """INFO progress lines of :data:`STAGE_LOGGERS` on stderr (all modules with -v, DEBUG with -vv)."""
    import warnings
    root = logging.getLogger("hexa_sym")
    for h in list(root.handlers):
        if getattr(h, "_hexa_cli", False):
            root.removeHandler(h)
    h = logging.StreamHandler(sys.stderr)
    h.setFormatter(_Format())
    h._hexa_cli = True
    root.addHandler(h)
    root.propagate = False
    root.setLevel(logging.DEBUG if verbose >= 2 else logging.INFO if verbose == 1 else logging.WARNING)
    for name in STAGE_LOGGERS:
        logging.getLogger(name).setLevel(logging.WARNING if quiet else logging.NOTSET if verbose else logging.INFO)

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"hexa: warning: {message}", file=sys.stderr)
    warnings.showwarning = show


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    lines = text.splitlines()
    return lines[0] + (" (rerun with -v for the details)" if len(lines) > 1 else "")


def _os_error(exc: OSError) -> str:
    where = f" {exc.filename}" if exc.filename else ""
    why = exc.strerror or str(exc)
    return (f"cannot use{where}: {why}; check that the path exists, that folders are folders, and that you "
            "may write there (or give another --out)")


def _stdout_gone() -> None:
    """After a broken pipe: point stdout at /dev/null so that the interpreter's final flush is silent."""
    import os
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``hexa`` command line; return the exit status.

    Every expected failure (bad input, an unusable path, a broken or busy run directory, a closed output
    pipe, Ctrl-C) prints one line ``hexa: error: <what is wrong>; <what to do>`` on stderr and returns 2.
    Any other exception is a bug: one line saying so (the traceback with ``-v``), status 1.
    """
    from hexa_sym import interrupt
    with interrupt.cli_handler(), _logging_restored():   # Ctrl-C remembered; the caller's logging kept
        return _main(argv, interrupt)


@contextlib.contextmanager
def _logging_restored():
    """Undo :func:`_configure_logging` when the command returns, so that a program (or a test) calling
    :func:`main` gets its loggers and warning display back as they were."""
    import warnings
    root = logging.getLogger("hexa_sym")
    stages = [logging.getLogger(name) for name in STAGE_LOGGERS]
    saved = (list(root.handlers), root.propagate, root.level, [lg.level for lg in stages], warnings.showwarning)
    try:
        yield
    finally:
        root.handlers[:] = saved[0]
        root.propagate = saved[1]
        root.setLevel(saved[2])
        for lg, level in zip(stages, saved[3]):
            lg.setLevel(level)
        warnings.showwarning = saved[4]


def _main(argv, interrupt) -> int:
    verbose, command = 0, None
    try:
        ap = build_parser()
        args = ap.parse_args(argv)
        verbose, command = args.verbose + getattr(args, "sub_verbose", 0), args.command
        args.quiet = bool(getattr(args, "quiet", False) or args.global_quiet)
        _configure_logging(verbose, args.quiet)
        status = int(args.func(args) or 0)
        interrupt.check()
        sys.stdout.flush()
        return status
    except SystemExit as exc:            # --help, --version
        return int(exc.code or 0) if isinstance(exc.code, (int, type(None))) else 2
    except BrokenPipeError:
        _stdout_gone()
        print("hexa: error: the output pipe was closed before hexa finished writing (e.g. by `head`); the rest "
              "of the output was discarded, redirect it to a file to keep all of it", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hexa: error: interrupted; rerun the command (an `optimize --out DIR` run continues with "
              "--resume DIR)", file=sys.stderr)
        return 2
    except (CliError, HexaError, ValueError) as exc:
        if verbose:
            log.debug("error details", exc_info=True)
        msg = _one_line(exc)
        if "; " not in msg:       # every message says what to do: at least where the valid inputs are listed
            msg += f"; see `hexa {command} --help`" if command else "; see `hexa --help`"
        print(f"hexa: error: {msg}", file=sys.stderr)
        return 2
    except OSError as exc:
        if verbose:
            import traceback
            traceback.print_exc()
        print(f"hexa: error: {_os_error(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the one place that turns a bug into a message
        if verbose:
            import traceback
            traceback.print_exc()
            print(f"hexa: internal error: {type(exc).__name__}: {_one_line(exc)}; this is a bug in hexa_sym, "
                  "please report it with the traceback above", file=sys.stderr)
        else:
            print(f"hexa: internal error: {type(exc).__name__}: {_one_line(exc)}; this is a bug in hexa_sym, "
                  "rerun with -v for the traceback and report it", file=sys.stderr)
        return 1

