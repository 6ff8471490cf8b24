"""Workspace grids for the global indices (docs/robots/hexa.md#quadrature).

The workspace is the cube x, y ∈ [−0.05, 0.05], z ∈ [0.25, 0.35] m with R = I. A grid is a set of poses
and quadrature weights summing to one; η is the weighted mean of the local index.

With ``orientations=`` every position is combined with an orientation set in tilt and torsion (a 6-D
task workspace, :mod:`hexa_sym.workspace.orientation`); :func:`task_grid` names the task workspaces.

Grid specifications
-------------------
``"paper"``
    3×3×3 nodes, faces included, equal weights: the paper's average (reproduces Table 2).
``n`` (int ≥ 2) or ``"nodes:n"``
    n×n×n nodes, faces included, equal weights. Converges slowly (O(h) face bias is absent, but the
    nodes over-weight the faces relative to the interior, as the trapezoid rule would not).
``"cells:n"``
    centres of n×n×n equal cells (midpoint rule): converges to the continuous average as O(1/n²).
``"gauss:n"``
    n-point Gauss–Legendre rule per axis with product weights: fastest convergence for smooth indices.
``"positions|tilt=T,torsion=S|rule"``
    a 6-D grid (the same as ``make_grid("positions", orientations="tilt=T,torsion=S",
    orientation_rule="rule")``); this is also the name of such a grid, so a name rebuilds its grid.
``"positions@x=X,y=Y,z=Z"``
    the position grid ``positions`` in the cube moved to the centre (X, Y, Z) [m] (components not given
    keep the default centre), e.g. ``"paper@z=-0.3"``, the cube mirrored below the base (the task of a
    robot hanging below its base); a grid's name carries its centre, so a name rebuilds its grid.
``"hexa-6d"``, ``"hexa-6d-avg"``
    the named task workspaces of :func:`task_grid`.

Size limits: at most 200 nodes per axis and 10⁷ poses per grid (positions × orientations), checked before
anything is allocated; :mod:`hexa_sym.workspace.limits` says how to raise them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexa_sym.errors import InvalidOptionError
from hexa_sym.robots.hexa.paper import WORKSPACE_CENTRE, WORKSPACE_HALF_SIDE
from hexa_sym.robots.poses import as_poses, check_pose_domain
from hexa_sym.workspace.limits import check_nodes, check_poses


@dataclass(frozen=True)
class Grid:
    """Poses (N, 6) [x, y, z, rx, ry, rz] and weights (N,) summing to 1.

    ``side`` is the side of the base plane z = 0 the poses lie on (+1 above, −1 below: the task of a
    robot whose platform hangs below its base, ``RobotModel.domain_side``). Raises
    :class:`~hexa_sym.errors.PoseOutsideDomainError` for a pose on the plane or on the other side.
    """

    name: str
    poses: np.ndarray
    weights: np.ndarray

    def __post_init__(self):
        check_pose_domain(as_poses(self.poses), self.side)

    @property
    def n(self) -> int:
        return len(self.weights)

    # A grid with orientations lists its poses position-major: pose i * n_orientations + k is position i
    # with orientation k; `orientations` names the set ("level" for R = I) and `angles` holds its
    # (n_orientations, 3) tilt, azimuth, torsion [rad].
    orientations: str = "level"
    n_orientations: int = 1
    angles: np.ndarray | None = None
    side: int = 1

    @property
    def n_positions(self) -> int:
        """Number of positions; each is combined with every one of the ``n_orientations`` orientations."""
        return self.n // self.n_orientations


def _axis_nodes(kind: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Points in [−1, 1] and weights summing to 1 for one axis."""
    if kind == "nodes":
        return np.linspace(-1.0, 1.0, n), np.full(n, 1.0 / n)
    if kind == "cells":
        return (np.arange(n) + 0.5) / n * 2.0 - 1.0, np.full(n, 1.0 / n)
    if kind == "gauss":
        x, w = np.polynomial.legendre.leggauss(n)
        return x, w / 2.0
    raise InvalidOptionError(f"unknown grid kind {kind!r}")


def _parse(spec) -> tuple[str, int]:
    if isinstance(spec, Grid):
        raise TypeError
    if isinstance(spec, (int, np.integer)) and not isinstance(spec, bool):
        kind, n = "nodes", int(spec)
    elif isinstance(spec, str):
        s = spec.strip().lower()
        if s == "paper":
            kind, n = "nodes", 3
        elif s.isdigit():
            kind, n = "nodes", int(s)
        elif ":" in s:
            kind, _, num = s.partition(":")
            if kind not in ("nodes", "cells", "gauss") or not num.strip().isdigit():
                raise InvalidOptionError(
                    f"grid {spec!r} not understood: use 'paper', an integer n, 'nodes:n', 'cells:n', 'gauss:n', "
                    "'positions|tilt=T,torsion=S|rule' or a task workspace ('hexa-6d')")
            n = int(num)
        else:
            raise InvalidOptionError(
                f"grid {spec!r} not understood: use 'paper', an integer n, 'nodes:n', 'cells:n', 'gauss:n', "
                    "'positions|tilt=T,torsion=S|rule' or a task workspace ('hexa-6d')")
    else:
        raise InvalidOptionError(f"grid must be 'paper', an integer or a string like 'cells:11', got {spec!r}")
    if kind == "nodes" and n < 2:
        raise InvalidOptionError(f"a node grid needs at least 2 nodes per axis, got {n}")
    if n < 1:
        raise InvalidOptionError(f"a grid needs at least 1 point per axis, got {n}")
    check_nodes(f"grid {spec!r}", n)
    check_poses(f"grid {spec!r}", n ** 3)
    return kind, n


def make_grid(spec="paper", *, orientations=None, orientation_rule: str = "gauss:2",
              centre=WORKSPACE_CENTRE, half_side: float = WORKSPACE_HALF_SIDE) -> Grid:
    """Build the workspace grid ``spec`` (see module docstring) around ``centre``.

    Parameters
    ----------
    spec : "paper", int n, "nodes:n", "cells:n", "gauss:n", or a Grid (returned as it is)
        Position grid in the cube of half side ``half_side`` [m].
    orientations : str, optional
        Orientation set ``"tilt=T,torsion=S"`` [deg] (:mod:`hexa_sym.workspace.orientation`); every position is
        combined with every orientation of it. Default: R = I only.
    orientation_rule : str
        Quadrature of the orientation set: ``"gauss:n"`` (interior nodes, for averages), ``"lobatto:n"``
        (boundary tilt and torsions on the grid) or ``"kind:nu,na,ns"``.
    centre : array_like (3,)
        Centre of the position cube, x, y, z [m]. Default: the paper's task workspace centre
        (0, 0, 0.30) m (:data:`hexa_sym.robots.hexa.paper.WORKSPACE_CENTRE`).
    half_side : float
        Half the side of the position cube [m]: every position axis spans ``centre ± half_side``.
        Default: the paper's 0.05 m (:data:`hexa_sym.robots.hexa.paper.WORKSPACE_HALF_SIDE`).

    Returns
    -------
    Grid
        Weights are the product of the position and orientation weights and sum to one.

    Raises
    ------
    InvalidOptionError
        A spec, orientation set or rule that is not understood.
    GridSizeError
        More nodes per axis or poses than the limits of :mod:`hexa_sym.workspace.limits` (checked before
        anything is allocated; the message says how to raise them).
    """
    if isinstance(spec, Grid):
        if orientations is not None:
            raise InvalidOptionError("give orientations with a grid spec, not with a ready Grid")
        return spec
    if isinstance(spec, str) and spec.strip().lower() in TASK_GRIDS:
        if orientations is not None:
            raise InvalidOptionError(f"the task workspace {spec!r} has its own orientations; give a position "
                                     "grid spec with orientations=")
        return task_grid(spec.strip().lower())
    if isinstance(spec, str) and "|" in spec:      # a 6-D grid's name: "positions|tilt=T,torsion=S[|rule]"
        parts = [p.strip() for p in spec.split("|")]
        if orientations is not None or len(parts) > 3:
            raise InvalidOptionError(f"grid {spec!r} not understood: write 'positions|tilt=T,torsion=S|rule' "
                                     "or give orientations= separately, not both")
        spec, orientations = parts[0], parts[1]
        orientation_rule = parts[2] if len(parts) == 3 else orientation_rule
    if orientations is not None:
        from hexa_sym.workspace.orientation import orientation_count
        positions = spec.partition("@")[0] if isinstance(spec, str) else spec    # its centre does not change its size
        n_pos = _parse(positions)[1] ** 3                 # the size first: nothing is built beyond the limits
        check_poses(f"grid {spec!r} with orientations {orientations!r} ({orientation_rule})",
                    n_pos * orientation_count(orientations, orientation_rule))
        return _with_orientations(make_grid(spec, centre=centre, half_side=half_side), orientations,
                                  orientation_rule)
    if isinstance(spec, str) and "@" in spec:      # "positions@x=X,y=Y,z=Z": the cube moved to that centre
        spec, centre = _parse_centre(spec, centre)
    kind, n = _parse(spec)
    t, w = _axis_nodes(kind, n)
    X, Y, Z = np.meshgrid(t, t, t, indexing="ij")
    WX, WY, WZ = np.meshgrid(w, w, w, indexing="ij")
    c = np.asarray(centre, float)
    poses = np.zeros((n ** 3, 6))
    poses[:, 0] = c[0] + half_side * X.ravel()
    poses[:, 1] = c[1] + half_side * Y.ravel()
    poses[:, 2] = c[2] + half_side * Z.ravel()
    weights = (WX * WY * WZ).ravel()
    name = "paper" if (isinstance(spec, str) and spec.strip().lower() == "paper") else f"{kind}:{n}"
    moved = [f"{k}={v:g}" for k, v, v0 in zip("xyz", c, WORKSPACE_CENTRE) if v != v0]
    name += "@" + ",".join(moved) if moved else ""
    return Grid(name, poses, weights / weights.sum(), side=-1 if c[2] < 0 else 1)


def _parse_centre(spec: str, centre) -> tuple[str, tuple]:
    """("positions", centre) from ``"positions@x=X,y=Y,z=Z"`` (any of x, y, z [m]; the others from centre)."""
    base, _, text = spec.partition("@")
    c = dict(zip("xyz", (float(v) for v in centre)))
    for item in filter(None, (t.strip() for t in text.split(","))):
        key, eq, val = (t.strip() for t in item.partition("="))
        try:
            if key not in c or not eq:
                raise ValueError
            c[key] = float(val)
        except ValueError:
            raise InvalidOptionError(f"grid {spec!r} not understood: write the centre as 'positions@x=X,y=Y,z=Z' "
                                     "(metres, e.g. 'paper@z=-0.3')") from None
    return base.strip(), (c["x"], c["y"], c["z"])


def _with_orientations(pos: Grid, orientations, rule: str) -> Grid:
    from hexa_sym.workspace.orientation import orientation_poses, orientation_set, parse_orientations
    T, S = parse_orientations(orientations)
    angles, w_o = orientation_set(orientations, rule)
    K = len(w_o)
    poses = np.repeat(pos.poses, K, axis=0)
    poses[:, 3:] = np.tile(orientation_poses(angles), (pos.n, 1))
    weights = np.outer(pos.weights, w_o).ravel()
    label = f"tilt={T:g},torsion={S:g}"
    rule = "".join(str(rule).lower().split())
    return Grid(f"{pos.name}|{label}|{rule}", poses, weights / weights.sum(), label, K, angles, pos.side)


TASK_GRIDS = ("hexa-6d", "hexa-6d-avg")


def task_grid(name: str = "hexa-6d") -> Grid:
    """The named 6-D task workspaces of the problem suite.

    ``"hexa-6d"``
        The paper's 3×3×3 position nodes times tilt ≤ 10° in any azimuth and torsion ±15°
        (``orientation_rule="lobatto:3,8,3"``: tilts 0°, ~7.1° and 10° on rings of 8 azimuths, torsions
        −15°, 0°, 15°; 51 orientations, 1377 poses). The extremes are grid nodes, so every constraint is
        checked at the largest tilt and torsion, as the paper's grid checks the faces of the cube.
    ``"hexa-6d-avg"``
        The same set with interior Gauss nodes (``"gauss:2"`` positions and orientations): a cheaper
        grid for the averages η only.
    """
    if name == "hexa-6d":
        return make_grid("paper", orientations="tilt=10,torsion=15", orientation_rule="lobatto:3,8,3")
    if name == "hexa-6d-avg":
        return make_grid("gauss:2", orientations="tilt=10,torsion=15", orientation_rule="gauss:2")
    raise InvalidOptionError(f"unknown task workspace {name!r}; choose one of {', '.join(TASK_GRIDS)}")


def mirror_fold(poses: np.ndarray, weights: np.ndarray, tol: float = 1e-10
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fold a pose set onto one half by the Hexa's mirror symmetry about the x–z plane.

    The joint pattern (docs/robots/hexa.md#geometry), the pair directions and therefore every design are symmetric under
    y → −y with legs (1,2), (3,6), (4,5) swapped; a pose (x, y, z, rx, ry, rz) and its mirror image
    (x, −y, z, −rx, ry, −rz) (R ↦ S R S, S = diag(1, −1, 1)) have J_d and M·J related by leg
    permutations and reflections, so the same singular values, reach margins, joint angles and rod
    distances. Poses whose mirror image is in the set with the same weight are evaluated once.

    Returns
    -------
    poses : (K, 6) the representatives (y ≥ 0 of each pair, and the self-mirrored poses)
    weights : (K,) summed weights
    counts : (K,) how many of the original poses each representative stands for (1 or 2)
    """
    poses = np.asarray(poses, float)
    weights = np.asarray(weights, float)
    mirror = poses * np.array([1, -1, 1, -1, 1, -1])
    keys = {tuple(np.round(p / tol).astype(np.int64)): i for i, p in enumerate(poses)}
    used = np.zeros(len(poses), bool)
    keep, w_out, c_out = [], [], []
    for i in range(len(poses)):
        if used[i]:
            continue
        j = keys.get(tuple(np.round(mirror[i] / tol).astype(np.int64)))
        if j is None or j == i or used[j] or not np.isclose(weights[i], weights[j], rtol=1e-12, atol=0):
            keep.append(i); w_out.append(weights[i]); c_out.append(1.0)
            used[i] = True
            continue
        rep = i if poses[i, 1] >= poses[j, 1] else j
        keep.append(rep); w_out.append(weights[i] + weights[j]); c_out.append(2.0)
        used[i] = used[j] = True
    return poses[keep], np.array(w_out), np.array(c_out)


_FOLD_CACHE: dict = {}


def mirror_fold_cached(poses: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`mirror_fold`, remembered by the grid's bytes.

    Optimisers pass the same grid on every call, and the fold costs about a millisecond, more than
    evaluating a few designs.

    Parameters
    ----------
    poses : (N, 6) poses
    weights : (N,) quadrature weights

    Returns
    -------
    poses : (K, 6), weights : (K,), counts : (K,)
        As :func:`mirror_fold`, C-contiguous float64, shared between callers: read them, do not modify them.
    """
    poses = np.ascontiguousarray(poses, float)
    weights = np.ascontiguousarray(weights, float)
    key = (poses.shape, poses.tobytes(), weights.tobytes())
    hit = _FOLD_CACHE.get(key)
    if hit is None:
        if len(_FOLD_CACHE) > 16:
            _FOLD_CACHE.clear()
        hit = _FOLD_CACHE[key] = tuple(np.ascontiguousarray(a, float) for a in mirror_fold(poses, weights))
    return hit
