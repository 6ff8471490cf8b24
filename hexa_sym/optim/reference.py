"""Reference Pareto fronts of the named problems: dense ε-constraint sweeps, computed once and cached.

:func:`reference_front` runs :func:`hexa_sym.optim.eps_ipopt.eps_constraint_front` with settings made for
a reference (both sweep directions, a few hundred warm-started levels, lexicographic end points, a
smoothing continuation down to κ = 1e-7, every point re-evaluated exactly and dominated points dropped),
and keeps the result in the hexa_sym cache directory (:func:`hexa_sym.compiled.compile.cache_dir`), under a key
that hashes everything that determines it: the problem (mode, grid poses and weights, limits, model
options), the sweep settings, the package version and a digest of the package's sources (Python and C).
A second call with the same settings loads the file; any change computes a new one. Files are written
atomically, so concurrent processes never read a half-written front.

It is the baseline of IGD+ in comparisons: the result is an :class:`~hexa_sym.optim.result.OptimizeResult`
with ``F`` (n, 2) = [η_J, η_M], ``X`` (n, 5) and ``info``.
"""
from __future__ import annotations

import hashlib
import json
import logging
import platform
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, Callable

import numpy as np

from hexa_sym.compiled.compile import cache_dir
from hexa_sym.indices.constraints import ConstraintLimits
from hexa_sym.errors import InvalidOptionError
from hexa_sym.robots.hexa.options import as_options
from hexa_sym.serialize import atomic_write_text, csv_text, jsonable, package_versions
from hexa_sym.workspace import make_grid
from hexa_sym.problems.hexa_problem import HexaProblem
from hexa_sym.problems import PROBLEMS as SUITE
from hexa_sym.optim.eps_ipopt import eps_constraint_front, nondominated
from hexa_sym.optim.result import OptimizeResult

__all__ = ["reference_front", "write_reference", "PROBLEMS", "REFERENCE_SETTINGS", "FRONT_CSV_COLUMNS",
           "reference_key", "source_digest"]

log = logging.getLogger(__name__)

#: The problems with a reference front: the Hexa problems of :mod:`hexa_sym.problems` (constraint mode and
#: workspace grid of each).
PROBLEMS: dict[str, dict[str, Any]] = {
    name: {"mode": s.mode, "grid": s.grid} for name, s in SUITE.items() if s.robot == "hexa"}

#: Settings of the reference sweeps (any keyword argument of ``eps_constraint_front``).
REFERENCE_SETTINGS: dict[str, Any] = {
    "n_levels": 120,
    "sweep": "both",
    "smoothing": (1e-3, 1e-5),
    "retries": 2,
    "n_starts": 64,
    "n_extreme_starts": 3,
    "lex_weights": (1e-3, 1e-5, 1e-7),
}

#: Designs interpolated between neighbouring front points (and evaluated exactly) per gap.
DENSIFY = 19

#: Columns of ``front.csv``.
FRONT_CSV_COLUMNS = ("eta_J", "eta_M", "r_B", "r_P", "theta_P_deg", "l1", "l2")

#: Version of the cache file layout (part of the key).
CACHE_FORMAT = 1

_CACHE_SUBDIR = "reference"


def source_digest() -> str:
    """SHA-256 of the package's Python sources and C sources (the model version of the cache key)."""
    from hexa_sym.compiled.codegen import csrc_dir
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    files = sorted(root.rglob("*.py"))
    try:
        files += sorted(p for p in csrc_dir().iterdir() if p.suffix in (".c", ".h"))
    except FileNotFoundError:       # pragma: no cover - the evaluator cannot work without them anyway
        pass
    for p in files:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def _problem(problem: str) -> dict[str, Any]:
    if problem in SUITE and problem not in PROBLEMS:
        raise InvalidOptionError(f"no reference front for problem {problem!r} yet: the eps-constraint sweep "
                                 f"solves the Hexa's problems only ({', '.join(PROBLEMS)})")
    if problem not in PROBLEMS:
        raise InvalidOptionError(f"unknown problem {problem!r}; choose one of {', '.join(PROBLEMS)}")
    return PROBLEMS[problem]


def _description(problem: str, settings: dict, options, limits: ConstraintLimits, backend: str) -> dict:
    from hexa_sym import __version__
    spec = _problem(problem)
    g = make_grid(spec["grid"])
    grid_digest = hashlib.sha256(np.ascontiguousarray(g.poses).tobytes()
                                 + np.ascontiguousarray(g.weights).tobytes()).hexdigest()
    return {"format": CACHE_FORMAT, "problem": problem, "mode": spec["mode"], "grid": g.name,
            "grid_digest": grid_digest, "model_options": as_options(options).key(), "limits": asdict(limits),
            "backend": backend, "settings": jsonable(settings), "version": __version__,
            "source_digest": source_digest()}


def reference_key(description: dict) -> str:
    """SHA-256 of the canonical JSON of a reference front's description."""
    return hashlib.sha256(json.dumps(description, sort_keys=True).encode()).hexdigest()


def reference_front(problem: str = "hexa-paper", *, options=None, limits: ConstraintLimits | None = None,
                    backend: str = "compiled", cache: bool = True, refresh: bool = False,
                    progress: Callable[[dict], Any] | None = None, workers: int = 2, **settings) -> OptimizeResult:
    """The reference Pareto front of a named problem, from the cache or computed (and then cached).

    Parameters
    ----------
    problem : {"hexa-paper", "hexa-realistic"}
        "hexa-paper": the paper's constraint mode on the paper grid (3³ nodes); "hexa-realistic": the
        realistic mode (:mod:`hexa_sym.indices.constraints`) on the same grid.
    options : model options (dict or ModelOptions), optional
    limits : ConstraintLimits, optional
    backend : {"compiled", "casadi"}
        Evaluator of the exact re-evaluation and of the NLP model functions.
    cache : bool
        Load from / store in the cache directory (default True).
    refresh : bool
        Recompute even if a cached front exists (and replace it).
    progress : callable, optional
        Called with each solve's record while computing.
    workers : int
        Processes for the two sweep directions (2 by default; the result does not depend on it).
    **settings
        Overrides of :data:`REFERENCE_SETTINGS` (any keyword argument of
        :func:`~hexa_sym.optim.eps_ipopt.eps_constraint_front` except grid, mode, options, limits,
        backend, progress, budget and workers) and ``densify`` (designs interpolated per gap between
        neighbouring solved points, default :data:`DENSIFY`); they are part of the cache key.

    Returns
    -------
    OptimizeResult
        ``algo="reference"``; ``X`` (n, 5) designs [r_B, r_P, theta_P_deg, l1, l2], ``F`` (n, 2)
        [η_J, η_M] re-evaluated exactly, mutually non-dominated, sorted by decreasing η_M; ``G`` the exact
        constraint values; ``n_evals`` and ``wall_time`` of the computation (also when loaded).
        ``info``: problem, settings, key, cache_file, cached (whether it was loaded), load_time, counts
        (n_fun_evals, n_jac_evals, n_exact_evals, n_solves, n_failed), end_points, machine and versions.

    Raises
    ------
    InvalidOptionError
        An unknown problem name (ValueError) or a setting that the sweep rejects.
    """
    spec = _problem(problem)
    bad = sorted(set(settings) & {"grid", "mode", "options", "limits", "backend", "progress", "budget", "workers"})
    if bad:
        raise InvalidOptionError(f"reference_front sets {', '.join(bad)} itself; pass a problem name, "
                                 f"options=, limits= or backend= instead")
    full = {**REFERENCE_SETTINGS, "densify": DENSIFY, **settings}
    lim = limits or ConstraintLimits()
    desc = _description(problem, full, options, lim, backend)
    key = reference_key(desc)
    path = cache_dir() / _CACHE_SUBDIR / f"{problem}-{key[:24]}.json"
    if cache and not refresh:
        res = _load(path, key)
        if res is not None:
            return res
    t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
    sweep_settings = {k: v for k, v in full.items() if k != "densify"}
    raw = eps_constraint_front(grid=spec["grid"], mode=spec["mode"], options=options, limits=lim,
                               backend=backend, progress=progress, workers=workers, **sweep_settings)
    exact = HexaProblem(grid=spec["grid"], mode=spec["mode"], limits=lim, options=options, backend=backend)
    X, F, G, n_dense, n_interp = densify(exact, raw.X, raw.F, int(full["densify"]))
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0 + _children_cpu() - k0
    pts = raw.info["points"]
    info = {"problem": problem, "description": desc, "key": key, "settings": jsonable(full),
            "n_fun_evals": raw.info["n_fun_evals"], "n_jac_evals": raw.info["n_jac_evals"],
            "n_exact_evals": raw.info["n_exact_evals"], "n_densify_evals": n_dense, "n_solves": len(pts),
            "n_failed": raw.info["n_failed"], "n_solved_points": len(raw.F),
            "n_interpolated_points": n_interp,
            "sweep_time": raw.wall_time, "cpu_time": cpu, "workers": int(workers), "end_points": raw.info["end_points"], "statuses": _count(raw.info["statuses"]),
            "constraint_names": list(raw.info["constraint_names"]), "engine_backend": raw.info["engine_backend"],
            "machine": {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                        "python": platform.python_version()}, "versions": package_versions(),
            "computed_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    res = OptimizeResult(X, F, G, raw.n_evals + n_dense, wall, "reference", None, [], info).sorted()
    log.info("reference front %s: %d points, %d solves, %d evaluations, %.1f s", problem, len(res.F), len(pts),
             res.n_evals, wall)
    if cache:
        doc = {"key": key, "X": res.X, "F": res.F, "G": res.G, "n_evals": res.n_evals, "wall_time": wall,
               "info": info}
        atomic_write_text(path, json.dumps(jsonable(doc)))
        log.info("reference front cached in %s", path)
    res.info.update(cached=False, cache_file=str(path) if cache else None, load_time=None)
    return res


def densify(problem: HexaProblem, X: np.ndarray, F: np.ndarray, k: int):
    """Add k designs interpolated linearly between each pair of neighbouring front points, evaluated exactly.

    Parameters
    ----------
    problem : HexaProblem
        The exact evaluator.
    X, F : ndarray (n, 5), (n, 2)
        A front (exactly evaluated solutions), any order.
    k : int
        Designs per gap (0: none).

    Returns
    -------
    X, F, G : ndarray
        The feasible, mutually non-dominated union (the solved points re-evaluated too).
    n_evaluated : int
        Designs evaluated.
    n_interpolated : int
        Interpolated designs in the result.
    """
    order = np.argsort(-F[:, 1], kind="stable")
    X, F = X[order], F[order]
    parts = [X]
    if k > 0 and len(X) > 1:
        t = np.arange(1, k + 1) / (k + 1)
        parts.append((X[:-1, None, :] * (1 - t)[None, :, None] + X[1:, None, :] * t[None, :, None]).reshape(-1, 5))
    Xa = np.vstack(parts)
    Fm, G, _ = problem.evaluate_designs(Xa)
    n_new = len(Xa) - len(X)
    feas = (G <= 0).all(axis=1)
    solved = (np.arange(len(Xa)) < len(X))[feas]
    Xa, Fa, G = Xa[feas], -Fm[feas], G[feas]
    keep = nondominated(Fa)
    return Xa[keep], Fa[keep], G[keep], int(n_new + len(X)), int((~solved[keep]).sum())


def _children_cpu() -> float:
    """CPU seconds of finished child processes (the forked sweep workers)."""
    try:
        import resource
    except ImportError:          # pragma: no cover - not POSIX: no forked workers either
        return 0.0
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _count(statuses) -> dict[str, int]:
    out: dict[str, int] = {}
    for s in statuses:
        out[s] = out.get(s, 0) + 1
    return out


def _load(path: Path, key: str) -> OptimizeResult | None:
    t0 = time.perf_counter()
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        log.warning("reference front cache %s unreadable (%s); recomputing", path, exc)
        return None
    if doc.get("key") != key:
        log.warning("reference front cache %s has another key; recomputing", path)
        return None
    G = doc.get("G")
    res = OptimizeResult(np.array(doc["X"], float), np.array(doc["F"], float),
                         None if G is None else np.array(G, float), int(doc["n_evals"]),
                         float(doc["wall_time"]), "reference", None, [], doc["info"])
    res.info.update(cached=True, cache_file=str(path), load_time=time.perf_counter() - t0)
    log.info("reference front %s loaded from %s", res.info.get("problem"), path)
    return res


def write_reference(res: OptimizeResult, out) -> list[Path]:
    """Write ``front.csv`` (:data:`FRONT_CSV_COLUMNS`) and ``reference.json`` (settings, counts, timing).

    Returns the paths written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = out / "front.csv", out / "reference.json"
    rows = [list(f) + list(x) for f, x in zip(res.F, res.X)]
    atomic_write_text(csv_path, csv_text(FRONT_CSV_COLUMNS, rows))
    info = dict(res.info)
    summary = {"problem": info.get("problem"), "n_points": len(res.F), "n_evals": res.n_evals,
               "wall_time": res.wall_time, "cached": info.get("cached"), "load_time": info.get("load_time"),
               "cache_file": info.get("cache_file"), "key": info.get("key"),
               **{k: info.get(k) for k in ("settings", "n_fun_evals", "n_jac_evals", "n_exact_evals", "n_solves",
                                           "n_failed", "end_points", "statuses", "engine_backend", "machine",
                                           "versions", "computed_at", "description")}}
    atomic_write_text(json_path, json.dumps(jsonable(summary), indent=2) + "\n")
    return [csv_path, json_path]
