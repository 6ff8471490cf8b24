"""The numbers the explorer embeds, computed by the package's own functions.

For every design of the fronts: its global indices and constraint values
(:func:`hexa_sym.constraint_values`, which returns :func:`hexa_sym.global_indices`'s results beside them)
on the problem's grid, and its local 1/k_J and 1/k_M (:func:`hexa_sym.local_indices`) at the grid's
positions with the platform level (the maps on the workspace planes). Joint positions are not embedded:
the page computes them from the model parameters with the contract's ``leg_points`` written as
JavaScript (:mod:`hexa_sym.explore.sx_js`).
"""
from __future__ import annotations

import logging

import numpy as np

from hexa_sym.explore.picks import knee_point, nondominated, pseudo_weight_picks, weight_grid
from hexa_sym.explore.sources import Source

log = logging.getLogger(__name__)

#: Display labels of the objectives and indices the page names.
LABELS = {"eta_J": "η_J", "eta_M": "η_M", "min_inv_kJ": "min 1/k_J", "min_inv_kM": "min 1/k_M"}


def _problem(source: Source):
    from hexa_sym.problems import get
    return get(source.problem, grid=source.grid)


def map_positions(grid) -> np.ndarray:
    """(k, 6) poses of the maps: the grid's distinct positions, platform level (R = I), sorted by z, y, x."""
    pos = np.unique(np.asarray(grid.poses)[:, :3], axis=0)
    pos = pos[np.lexsort((pos[:, 0], pos[:, 1], pos[:, 2]))]
    return np.hstack([pos, np.zeros((len(pos), 3))])


def evaluate_designs(problem, X: np.ndarray):
    """(ConstraintValues, map poses (k, 6), 1/k_J maps (n, k), 1/k_M maps (n, k)) of the design rows X
    (n, n_var) on a problem of the suite (:func:`hexa_sym.problems.get`) and its grid."""
    from hexa_sym import constraint_values, local_indices
    from hexa_sym.problems import spec
    s = spec(problem.name)
    kw = {"mode": s.mode} if s.mode is not None else {}
    cv = constraint_values(X, problem.grid, robot=problem.robot, **kw)
    poses = map_positions(problem.grid)
    mJ = np.full((len(X), len(poses)), np.nan)
    mM = np.full((len(X), len(poses)), np.nan)
    valid = np.asarray(cv.indices.valid, bool)
    for i, x in enumerate(X):
        if valid[i]:
            li = local_indices(x, poses, robot=problem.robot)
            mJ[i], mM[i] = li.inv_kJ, li.inv_kM
    return cv, poses, mJ, mM


def _objective_values(cv, front_F: np.ndarray, objectives: tuple) -> np.ndarray:
    """Objectives recomputed from the global indices where they are index fields (η_J, η_M), else the file's."""
    cols = []
    for k, name in enumerate(objectives):
        cols.append(np.asarray(cv.indices[name], float) if name in cv.indices else front_F[:, k])
    return np.column_stack(cols)


def _picks(F: np.ndarray, rows: np.ndarray, label: str, weights: np.ndarray) -> dict:
    knee, high = knee_point(F)
    pw = pseudo_weight_picks(F, weights)
    return {"label": label, "rows": rows, "knee": int(rows[knee]), "high_tradeoff": rows[high] if high else [],
            "pseudo": [int(rows[i]) for i in pw]}


def explorer_data(source: Source, mjcf=None) -> dict:
    """Everything the page shows, as plain data (numbers at full precision; NaN as None by the writer).

    Parameters
    ----------
    source : Source
    mjcf : callable, optional
        ``mjcf(design_object) -> str``: the MJCF text of a design; given, every design's text is embedded
        (:func:`pack_mjcf`).

    Returns
    -------
    dict
        ``meta`` (robot, problem, grid, names, bounds, units, parameter scaling), ``poses`` (grid poses
        of the drawing slider), ``map_poses``, ``designs`` (columns), ``fronts``, ``picks`` and ``mjcf_z``
        (the packed MJCF texts, or None).
    """
    from hexa_sym import __version__
    from hexa_sym.robots import get_robot
    from hexa_sym.errors import InvalidOptionError
    with_x = [f for f in source.fronts if f.X is not None and len(f.X)]
    if not with_x:
        raise InvalidOptionError("the source holds no designs (its fronts are empty or objectives only); "
                                 "give a run, compare or reference directory with designs")
    Xu, inverse = np.unique(np.vstack([f.X for f in with_x]), axis=0, return_inverse=True)
    inverse = np.asarray(inverse).ravel()
    problem = _problem(source)
    entry = get_robot(problem.robot)
    model = entry.model()
    log.info("explore: evaluating %d designs on %s (grid %s)", len(Xu), source.problem, problem.grid.name)
    cv, poses, mJ, mM = evaluate_designs(problem, Xu)
    ix = cv.indices
    fronts, owner, start = [], np.zeros(len(Xu), int) - 1, 0
    for k, f in enumerate(source.fronts):
        if f.X is not None and len(f.X):
            rows = inverse[start:start + len(f.X)]
            start += len(f.X)
            owner[rows[owner[rows] < 0]] = k
            fronts.append({"label": f.label, "kind": f.kind, "rows": rows, "F": None})
        else:
            fronts.append({"label": f.label, "kind": f.kind, "rows": None, "F": f.F})
    Fobj = np.zeros((len(Xu), len(source.objectives)))
    start = 0
    for f in with_x:
        Fobj[inverse[start:start + len(f.X)]] = f.F
        start += len(f.X)
    obj = _objective_values(cv, Fobj, source.objectives)
    weights = weight_grid(len(source.objectives))
    picks = []
    for fr in fronts:
        if fr["rows"] is not None:
            rows = np.unique(fr["rows"])
            rows = rows[nondominated(obj[rows])]          # a CSV may hold dominated points: pick on its front
            if len(rows):
                picks.append(_picks(obj[rows], rows, fr["label"], weights))
    if len(picks) > 1:
        rows = nondominated(obj)
        picks.insert(0, _picks(obj[rows], rows, "all fronts (non-dominated union)", weights))
    lo, hi = model.bounds
    designs = {"X": Xu, "objectives": obj, "min_inv_kJ": ix.min_inv_kJ, "min_inv_kM": ix.min_inv_kM,
               "G": cv.G, "map_inv_kJ": mJ, "map_inv_kM": mM, "valid": ix.valid, "front": owner}
    mjcf_z = None if mjcf is None else pack_mjcf(mjcf, entry.design, Xu, ix.valid)
    meta = {
        "version": __version__, "robot": problem.robot, "problem": source.problem, "description": source.description,
        "grid": problem.grid.name, "n_poses": len(problem.grid.poses),
        "objectives": list(source.objectives), "objective_labels": [LABELS.get(o, o) for o in source.objectives],
        "var_names": [v.name for v in model.variables], "units": [v.unit for v in model.variables],
        "lower": lo, "upper": hi, "constraint_names": list(cv.names), "index_floors": list(model.index_floors),
        "param_scale": [v.to_model for v in model.variables],
        "param_tail": [m.default * m.to_model for m in model.mass],
        "n_legs": model.n_legs, "chain_points": model.chain_points, "weights": weights,
    }
    return {"meta": meta, "poses": problem.grid.poses, "map_poses": poses, "designs": designs,
            "fronts": fronts, "picks": picks, "mjcf_z": mjcf_z}


#: Separates the designs' MJCF texts in the packed stream (a character no XML document holds).
MJCF_SEPARATOR = "\x00"


def pack_mjcf(mjcf, design_type, X: np.ndarray, valid) -> str | None:
    """Every design's MJCF text (at the default pose), joined by :data:`MJCF_SEPARATOR`, zlib-compressed
    and base64-encoded: the page inflates it with the browser's ``DecompressionStream("deflate")`` when a
    design is first downloaded. A design without a model (it does not exist or does not reach the pose)
    has an empty text; a robot whose contract does not describe its bodies gives None.

    Parameters
    ----------
    mjcf : callable, ``mjcf(design_object) -> str`` (:func:`hexa_sym.mjcf.mjcf_text`)
    design_type : the robot's design class (``from_array``)
    X : (n, n_var) design rows
    valid : (n,) bool, which rows describe a robot that exists
    """
    import base64
    import zlib

    from hexa_sym.errors import HexaError
    texts = []
    for x, ok in zip(X, valid):
        try:
            texts.append(mjcf(design_type.from_array(x)) if ok else "")
        except NotImplementedError as exc:           # the robot's contract cannot describe its bodies
            log.warning("no MJCF in the explorer: %s", exc)
            return None
        except (HexaError, ValueError) as exc:
            log.warning("no MJCF for design %s: %s", x.tolist(), exc)
            texts.append("")
    return base64.b64encode(zlib.compress(MJCF_SEPARATOR.join(texts).encode("utf-8"), 9)).decode("ascii")
