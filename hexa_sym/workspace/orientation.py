"""Orientation sets in tilt-and-torsion angles, and their quadrature rules.

Angles
------
A platform orientation is written R = Rz(φ) Ry(θ) Rz(ψ):

* the **tilt** θ = arccos(R₃₃) is the angle between the platform normal R e₃ and z,
* the **azimuth** φ is the direction the normal leans towards, n = (sin θ cos φ, sin θ sin φ, cos θ),
* the **torsion** σ = φ + ψ is the rotation about the tilted normal; σ = atan2(R₂₁ − R₁₂, R₁₁ + R₂₂)
  for every θ < 180° (both sides equal (1 + cos θ)·(sin σ, cos σ)).

The package's poses use R = Rz(rz) Ry(ry) Rx(rx) instead; :func:`pose_angles` converts.

Measure
-------
An orientation set ``tilt=T,torsion=S`` is every orientation with θ ≤ T and |σ| ≤ S. Its average is taken
with the measure that is uniform over the spherical cap of normals (area element sin θ dθ dφ) times
uniform in torsion:

    ⟨f⟩ = ∫₀^{2π} ∫_{cos T}^{1} ∫_{−S}^{S} f du dφ dσ / (2π (1 − cos T) 2S),    u = cos θ.

In u the cap is an interval, so a product rule is natural: Gauss in u on [cos T, 1], equally spaced
azimuths (the periodic trapezoid rule, exact for harmonics of order below their number), Gauss in σ.
A polynomial in the components of the normal has azimuthal harmonics of order k with factor sin^k θ;
odd k average to zero, even k are polynomials in u, so n Gauss nodes in u with 2n azimuths integrate
polynomials of the normal up to degree 2n − 1 exactly.

Rules (``orientation_rule``)
----------------------------
``"gauss:n"``
    n Gauss–Legendre nodes in u, 2n azimuths, n Gauss–Legendre nodes in σ: 2n³ orientations, all
    strictly inside the set (for averages: η).
``"lobatto:n"``
    Gauss–Lobatto nodes (n ≥ 2, ends included) in u and in σ, 2n azimuths on every ring; the pole ring
    (θ = 0) is one orientation per torsion node. The boundary tilt θ = T and the torsions ±S are on the
    grid, so constraints are checked at the extreme orientations (as the paper's node grid includes the
    faces of the cube). Exact to degree 2n − 3.
``"gauss:nu,na,ns"`` / ``"lobatto:nu,na,ns"``
    The same with explicit counts in u, azimuth and torsion (a count for a factor of zero extent, such
    as torsion with ``torsion=0``, is ignored).

A zero tilt or zero torsion collapses that factor to a single node (θ = 0 or σ = 0) of weight one.
"""
from __future__ import annotations

import re

import numpy as np

from hexa_sym.errors import InvalidOptionError
from hexa_sym.workspace.limits import check_nodes, check_poses

#: Largest tilt / torsion an orientation set may ask for [deg] (the Euler conversion is regular there).
MAX_TILT_DEG = 60.0
MAX_TORSION_DEG = 180.0


def tilt_torsion_matrix(tilt, azimuth, torsion) -> np.ndarray:
    """R = Rz(φ) Ry(θ) Rz(σ − φ) for tilt θ, azimuth φ, torsion σ [rad] (broadcast), shape (..., 3, 3)."""
    th, ph, sg = np.broadcast_arrays(*(np.asarray(a, float) for a in (tilt, azimuth, torsion)))
    ps = sg - ph
    ct, st, cf, sf, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph), np.cos(ps), np.sin(ps)
    R = np.empty(th.shape + (3, 3))
    R[..., 0, 0] = cf * ct * cp - sf * sp
    R[..., 0, 1] = -cf * ct * sp - sf * cp
    R[..., 0, 2] = cf * st
    R[..., 1, 0] = sf * ct * cp + cf * sp
    R[..., 1, 1] = -sf * ct * sp + cf * cp
    R[..., 1, 2] = sf * st
    R[..., 2, 0] = -st * cp
    R[..., 2, 1] = st * sp
    R[..., 2, 2] = ct
    return R


def tilt_torsion_from_matrix(R) -> tuple[np.ndarray, np.ndarray]:
    """Tilt θ = arccos(R₃₃) and torsion σ = atan2(R₂₁ − R₁₂, R₁₁ + R₂₂) [rad] of rotations (..., 3, 3)."""
    R = np.asarray(R, float)
    tilt = np.arccos(np.clip(R[..., 2, 2], -1.0, 1.0))
    torsion = np.arctan2(R[..., 1, 0] - R[..., 0, 1], R[..., 0, 0] + R[..., 1, 1])
    return tilt, torsion


def pose_angles(R) -> np.ndarray:
    """(rx, ry, rz) [rad] with R = Rz(rz) Ry(ry) Rx(rx) of rotations (..., 3, 3), shape (..., 3).

    Regular for |ry| < 90°, which every orientation set allowed here satisfies (tilt ≤ 60°).
    """
    R = np.asarray(R, float)
    rx = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    ry = -np.arcsin(np.clip(R[..., 2, 0], -1.0, 1.0))
    rz = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([rx, ry, rz], axis=-1)


def parse_orientations(spec) -> tuple[float, float]:
    """``"tilt=T,torsion=S"`` (degrees; either may be omitted, meaning 0) → (T, S) in degrees."""
    if isinstance(spec, dict):
        items = dict(spec)
    elif isinstance(spec, str):
        items = {}
        for part in filter(None, (p.strip() for p in spec.lower().split(","))):
            key, eq, val = part.partition("=")
            if not eq:
                raise InvalidOptionError(
                    f"orientations {spec!r} not understood: write e.g. 'tilt=10,torsion=15' (degrees)")
            items[key.strip()] = val.strip()
    else:
        raise InvalidOptionError(f"orientations must be a string like 'tilt=10,torsion=15', got {spec!r}")
    unknown = set(items) - {"tilt", "torsion"}
    if unknown:
        raise InvalidOptionError(f"orientations: unknown key(s) {sorted(unknown)}; use tilt= and torsion=")
    out = []
    for key, hi in (("tilt", MAX_TILT_DEG), ("torsion", MAX_TORSION_DEG)):
        try:
            v = float(items.get(key, 0.0))
        except (TypeError, ValueError):
            raise InvalidOptionError(f"orientations: {key}={items[key]!r} is not a number of degrees") from None
        if not np.isfinite(v) or v < 0 or v > hi:
            raise InvalidOptionError(f"orientations: {key} must be between 0 and {hi:g} degrees, got {v:g}")
        out.append(v)
    return out[0], out[1]


def parse_rule(rule: str) -> tuple[str, int, int, int]:
    """``"gauss:n"``, ``"lobatto:n"`` or ``"kind:nu,na,ns"`` → (kind, nu, na, ns)."""
    m = re.fullmatch(r"\s*(gauss|lobatto)\s*:\s*(\d+)\s*(?:,\s*(\d+)\s*,\s*(\d+)\s*)?", str(rule).lower())
    if not m:
        raise InvalidOptionError(f"orientation_rule {rule!r} not understood: use 'gauss:n', 'lobatto:n' or "
                                 "'gauss:nu,na,ns' (nodes in cos tilt, azimuths, torsions)")
    kind, n = m.group(1), int(m.group(2))
    nu, na, ns = (n, 2 * n, n) if m.group(3) is None else (n, int(m.group(3)), int(m.group(4)))
    if min(nu, na, ns) < 1:
        raise InvalidOptionError(f"orientation_rule {rule!r}: every count must be at least 1")
    return kind, nu, na, ns


def _lobatto(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Lobatto nodes on [−1, 1] (ends included) and weights summing to 2."""
    if n == 2:
        return np.array([-1.0, 1.0]), np.array([1.0, 1.0])
    P = np.polynomial.legendre.Legendre.basis(n - 1)
    x = np.concatenate([[-1.0], np.sort(P.deriv().roots().real), [1.0]])
    return x, 2.0 / (n * (n - 1) * P(x) ** 2)


def _nodes(kind: str, n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes in [lo, hi] and weights summing to 1."""
    x, w = np.polynomial.legendre.leggauss(n) if kind == "gauss" else _lobatto(n)
    return lo + (hi - lo) * (x + 1.0) / 2.0, w / w.sum()


def _counts(orientations, rule) -> tuple[float, float, str, int, int, int]:
    """(T, S, kind, nu, na, ns) of a set and rule, checked against the node limit (nothing is built)."""
    T, S = parse_orientations(orientations)
    kind, nu, na, ns = parse_rule(rule)
    if kind == "lobatto" and ((T > 0 and nu < 2) or (S > 0 and ns < 2)):
        raise InvalidOptionError(f"orientation_rule {rule!r}: a Lobatto rule needs at least 2 nodes in "
                                 "cos tilt and in torsion (both ends)")
    for n in (nu, na, ns):
        check_nodes(f"orientation_rule {rule!r}", n)
    return T, S, kind, nu, na, ns


def orientation_count(orientations, rule: str = "gauss:2") -> int:
    """Number of orientations :func:`orientation_set` gives, computed from the counts alone.

    Raises :class:`~hexa_sym.errors.GridSizeError` for a rule beyond the node limit
    (:mod:`hexa_sym.workspace.limits`).
    """
    T, S, kind, nu, na, ns = _counts(orientations, rule)
    rings = 1 if T == 0 else ((nu - 1) * na + 1 if kind == "lobatto" else nu * na)   # the pole: one ring of 1
    return rings * (ns if S > 0 else 1)


def orientation_set(orientations, rule: str = "gauss:2") -> tuple[np.ndarray, np.ndarray]:
    """Quadrature of an orientation set (see the module docstring).

    Parameters
    ----------
    orientations : str
        ``"tilt=T,torsion=S"`` [deg].
    rule : str
        ``"gauss:n"``, ``"lobatto:n"`` or ``"kind:nu,na,ns"``.

    Returns
    -------
    angles : (K, 3) tilt θ, azimuth φ, torsion σ [rad]
    weights : (K,) positive, summing to 1

    Raises
    ------
    InvalidOptionError
        A set or rule that is not understood.
    GridSizeError
        More nodes per factor or orientations than the limits of :mod:`hexa_sym.workspace.limits`
        (checked before the rule is built).
    """
    check_poses(f"orientation_rule {rule!r} for orientations {orientations!r}",
                orientation_count(orientations, rule))
    T, S, kind, nu, na, ns = _counts(orientations, rule)
    if T > 0:
        u, wu = _nodes(kind, nu, np.cos(np.radians(T)), 1.0)
        az = 2 * np.pi * np.arange(na) / na
    else:
        u, wu, az = np.array([1.0]), np.array([1.0]), np.array([0.0])
    sig, ws = _nodes(kind, ns, -np.radians(S), np.radians(S)) if S > 0 else (np.array([0.0]), np.array([1.0]))
    # rings of (tilt, azimuth), each combined with every torsion; the pole is one orientation per torsion
    th_r, az_r, w_r, n_r = [], [], [], []
    for ui, wui in zip(u, wu):
        th = float(np.arccos(min(ui, 1.0)))
        ring = az if th > 0 else np.array([0.0])
        th_r.append(np.full(len(ring), th))
        az_r.append(ring)
        w_r.append(np.full(len(ring), wui))
        n_r.append(np.full(len(ring), float(len(ring))))
    th_r, az_r, w_r, n_r = (np.concatenate(a) for a in (th_r, az_r, w_r, n_r))
    k = len(sig)
    rows = np.column_stack([np.repeat(th_r, k), np.repeat(az_r, k), np.tile(sig, len(th_r))])
    w = np.repeat(w_r, k) * np.tile(ws, len(th_r)) / np.repeat(n_r, k)
    return rows, w / w.sum()


def orientation_poses(angles: np.ndarray) -> np.ndarray:
    """(K, 3) rotation angles (rx, ry, rz) [rad] of tilt/azimuth/torsion rows (K, 3) [rad]."""
    angles = np.asarray(angles, float).reshape(-1, 3)
    return pose_angles(tilt_torsion_matrix(angles[:, 0], angles[:, 1], angles[:, 2]))
