"""What ``hexa explore`` reads: run, compare and reference directories and front CSV files.

:func:`read_source` turns one SOURCE into a :class:`Source`: the named problem (:mod:`hexa_sym.problems`),
the workspace grid the designs were scored on, and its fronts (:class:`Front`), each with its design rows
when the files hold them (a compare directory's ``reference_front.csv`` holds objectives only).
"""
from __future__ import annotations

import csv
import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hexa_sym.errors import InvalidOptionError

log = logging.getLogger(__name__)

#: Objective columns every front file carries (maximised); a further column outside the design variables
#: is taken as a further objective.
OBJECTIVES = ("eta_J", "eta_M")


@dataclass
class Front:
    """One front: ``F`` (n, n_obj) objectives (maximised) and ``X`` (n, n_var) designs or None."""

    label: str
    kind: str                 # "run" or "reference"
    F: np.ndarray
    X: np.ndarray | None = None


@dataclass
class Source:
    """A problem, its grid (a spec of :func:`hexa_sym.make_grid`) and the fronts read for it."""

    problem: str
    grid: object
    objectives: tuple
    fronts: list = field(default_factory=list)
    description: str = ""


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidOptionError(f"cannot read {path} ({getattr(exc, 'strerror', None) or exc}); give a "
                                 "readable front CSV") from None
    if not rows or not rows[0]:
        raise InvalidOptionError(f"{path} is empty; give a front CSV with a header row")
    header = [h.strip() for h in rows[0]]
    try:
        data = np.array([[float(v) for v in r] for r in rows[1:] if r], float).reshape(-1, len(header))
    except ValueError:
        raise InvalidOptionError(f"{path} holds a non-numeric or short row; give a front CSV written by "
                                 "hexa_sym (header, then numbers)") from None
    return header, data


def _read_json(path: Path) -> dict:
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidOptionError(f"cannot read {path} ({exc}); restore it or give another SOURCE") from None
    if not isinstance(obj, dict):
        raise InvalidOptionError(f"{path} is not a JSON object; restore it or give another SOURCE")
    return obj


def _var_names(problem: str) -> tuple:
    from hexa_sym.problems import spec
    from hexa_sym.robots import get_robot
    return tuple(v.name for v in get_robot(spec(problem).robot).model().variables)


def _front(path: Path, problem: str, label: str, kind: str, objectives=None) -> Front:
    header, data = _read_csv(path)
    names = _var_names(problem)
    obj = [h for h in header if h not in names]
    if objectives is not None and tuple(obj) != tuple(objectives):
        raise InvalidOptionError(f"{path} has objectives {obj}, the other fronts {list(objectives)}; give "
                                 "sources of one problem")
    if not set(OBJECTIVES) <= set(obj):
        raise InvalidOptionError(f"{path} lacks the objective columns {', '.join(OBJECTIVES)}; give a front "
                                 "CSV written by hexa_sym")
    F = data[:, [header.index(h) for h in obj]]
    has_x = all(n in header for n in names)
    if not has_x and any(n in header for n in names):
        raise InvalidOptionError(f"{path} has some but not all design columns of problem {problem} "
                                 f"({', '.join(names)}); give a complete front CSV")
    X = data[:, [header.index(n) for n in names]] if has_x else None
    return Front(label, kind, F, X)


def problem_of_manifest(manifest: dict) -> str:
    """The suite problem a run's manifest describes: its ``problem``, else the problem of its constraint
    ``mode`` (runs made before the suite existed name only the mode)."""
    from hexa_sym.problems import NAMES, spec
    if manifest.get("problem"):
        return spec(manifest["problem"]).name
    mode = manifest.get("mode") or "paper"
    for name in NAMES:
        if spec(name).mode == mode:
            return name
    raise InvalidOptionError(f"no problem of the suite has constraint mode {mode!r}; give a run of a named problem")


def _algo_label(algo: str) -> str:
    from hexa_sym.optim.algorithms import algo_label
    return algo_label(algo)


def _read_run(d: Path) -> Source:
    from hexa_sym.optim.runs.rundir import FRONT, SUMMARY, read_manifest
    m = read_manifest(d)
    problem = problem_of_manifest(m)
    if not (d / FRONT).exists():
        raise InvalidOptionError(f"{d} holds no {FRONT} (an unfinished run?); resume it with "
                                 f"`hexa optimize --resume {d.name}` or give another SOURCE")
    seed = m.get("seed")
    label = _algo_label(m["algo"]) + ("" if seed is None else f" seed {seed}")
    front = _front(d / FRONT, problem, label, "run")
    done = "" if (d / SUMMARY).exists() else " (unfinished)"
    return Source(problem, m["grid"], tuple(_front_objectives(d / FRONT, problem)), [front],
                  f"run {d.name}{done}: {label}")


def _front_objectives(path: Path, problem: str) -> list:
    header, _ = _read_csv(path)
    names = _var_names(problem)
    return [h for h in header if h not in names]


def _read_compare(d: Path) -> Source:
    runs = sorted(p for p in (d / "runs").iterdir() if (p / "manifest.json").exists())
    if not runs:
        raise InvalidOptionError(f"{d} has a runs folder without runs; give a compare directory "
                                 "`hexa compare --out` filled")
    parts = [_read_run(r) for r in runs]
    first = parts[0]
    for p in parts[1:]:
        if p.problem != first.problem or str(p.grid) != str(first.grid):
            raise InvalidOptionError(f"{d} mixes problems or grids ({first.problem}/{first.grid} and "
                                     f"{p.problem}/{p.grid}); explore one problem at a time")
    fronts = [p.fronts[0] for p in parts]
    ref = d / "reference_front.csv"
    if ref.exists():
        fronts.append(_front(ref, first.problem, "reference", "reference", first.objectives))
    return Source(first.problem, first.grid, first.objectives, fronts,
                  f"comparison {d.name}: {len(runs)} runs")


def _read_reference(d: Path) -> Source:
    info = _read_json(d / "reference.json")
    desc = info.get("description") if isinstance(info.get("description"), dict) else {}
    problem = info.get("problem") or desc.get("problem")
    if not isinstance(problem, str):
        raise InvalidOptionError(f"{d / 'reference.json'} names no problem; give a folder `hexa reference "
                                 "--out` wrote")
    from hexa_sym.problems import spec
    grid = desc.get("grid", spec(problem).grid)
    front = _front(d / "front.csv", problem, "reference", "reference")
    return Source(problem, grid, tuple(_front_objectives(d / "front.csv", problem)), [front],
                  f"reference front {problem} ({len(front.F)} points)")


def _read_csv_file(path: Path, problem: str | None) -> Source:
    from hexa_sym.problems import NAMES, spec
    header, _ = _read_csv(path)
    if problem is None:
        for sib in ("manifest.json", "reference.json"):      # a front CSV inside a run or reference folder
            if (path.parent / sib).exists() and path.name == "front.csv":
                return read_source(path.parent)
        fits = [n for n in NAMES if set(_var_names(n)) <= set(header)]
        if not fits:
            raise InvalidOptionError(f"{path}: its columns fit no problem of the suite; give a front CSV "
                                     "hexa_sym wrote, or --problem")
        problem = fits[0]
        if len(fits) > 1:
            log.warning("%s could be a front of %s; exploring it as %s (give --problem to choose)", path,
                        ", ".join(fits), problem)
    s = spec(problem)
    front = _front(path, problem, path.stem, "run")
    return Source(problem, s.grid, tuple(_front_objectives(path, problem)), [front], f"front {path.name}")


def read_source(source, problem: str | None = None) -> Source:
    """Read SOURCE: a run directory, a compare directory, a reference directory or a front CSV file.

    Parameters
    ----------
    source : path-like
    problem : str, optional
        The suite problem of a bare front CSV (a directory names its own; given with one, it must agree).

    Raises
    ------
    InvalidOptionError
        (also :class:`~hexa_sym.errors.RunDirError`) SOURCE is none of these, or its files are damaged.
    """
    p = Path(source)
    if p.is_file():
        if p.suffix.lower() != ".csv":
            raise InvalidOptionError(f"{p} is a file but not a front CSV; give a run, compare or reference "
                                     "directory, or a .csv front")
        return _read_csv_file(p, problem)
    if not p.is_dir():
        raise InvalidOptionError(f"{p} does not exist; give a run, compare or reference directory, or a "
                                 "front CSV")
    if (p / "manifest.json").exists():
        out = _read_run(p)
    elif (p / "runs").is_dir() and (p / "compare.csv").exists():
        out = _read_compare(p)
    elif (p / "reference.json").exists() and (p / "front.csv").exists():
        out = _read_reference(p)
    else:
        raise InvalidOptionError(f"{p} is not a run, compare or reference directory (no manifest.json, "
                                 "compare.csv with runs/, or reference.json); give one, or a front CSV")
    if problem is not None and problem != out.problem:
        raise InvalidOptionError(f"{p} holds problem {out.problem}, not --problem {problem}; drop --problem")
    return out


def merge_sources(sources: list) -> Source:
    """One :class:`Source` from several of the same problem and grid (their fronts side by side)."""
    first = sources[0]
    for s in sources[1:]:
        if s.problem != first.problem or str(s.grid) != str(first.grid) or s.objectives != first.objectives:
            raise InvalidOptionError(f"sources of different problems or grids ({first.problem}, grid "
                                     f"{first.grid}; {s.problem}, grid {s.grid}); explore one problem at a time")
    fronts = [f for s in sources for f in s.fronts]
    return Source(first.problem, first.grid, first.objectives, fronts, "; ".join(s.description for s in sources))
