"""Orientation capability: per-pose constraints agree with the grid constraints; the scans find the edge."""
import numpy as np
import pytest

import hexa_sym as hs
from hexa_sym.indices.capability import capability_maps, max_tilt, max_torsion, pose_constraints
from hexa_sym.indices.constraints import ConstraintLimits
from hexa_sym.errors import InvalidOptionError
from hexa_sym.workspace.orientation import orientation_poses
from hexa_sym.robots.hexa.paper import table2_point
from hexa_sym.workspace import Grid

D60 = table2_point(60)
POS = np.array([[0.0, 0.0, 0.30], [0.05, 0.05, 0.25], [-0.05, 0.02, 0.35]])


def _ring_grid(position, tilt_deg, n_az=36, torsion_deg=None):
    """One position with the ring of tilt ``tilt_deg`` (or the torsions ±σ), equal weights."""
    if torsion_deg is None:
        ang = np.column_stack([np.full(n_az, np.radians(tilt_deg)), 2 * np.pi * np.arange(n_az) / n_az,
                               np.zeros(n_az)])
    else:
        ang = np.array([[0, 0, np.radians(torsion_deg)], [0, 0, -np.radians(torsion_deg)]])
    poses = np.column_stack([np.tile(position, (len(ang), 1)), orientation_poses(ang)])
    return Grid("ring", poses, np.full(len(ang), 1.0 / len(ang)))


def test_pose_constraints_reduce_to_the_grid_constraints():
    g = hs.make_grid("paper", orientations="tilt=10,torsion=15", orientation_rule="gauss:2")
    for mode in ("paper", "realistic"):
        Gp = pose_constraints(D60, g.poses, mode=mode)
        cv = hs.constraint_values(D60, grid=g, mode=mode)
        names = cv.names
        # min/max-type constraints of a grid are the worst pose's value (all poses reachable here)
        for k in ("reach", "alpha1", "alpha2", "inv_kJ", "inv_kM", "rod_distance"):
            i = names.index(k)
            assert Gp[:, i].max() == pytest.approx(cv.G[0, i], rel=1e-12, abs=1e-15), (mode, k)
        for k in ("exists", "bounds") + (("joint_spacing",) if mode == "realistic" else ()):
            np.testing.assert_allclose(Gp[:, names.index(k)], cv.G[0, names.index(k)], rtol=1e-14)


def test_max_tilt_is_the_edge_checked_by_the_grid_path():
    th = max_tilt(D60, POS)
    assert np.all((th > 5) & (th < 40))
    for p, t in zip(POS, th):
        inside = hs.constraint_values(D60, grid=_ring_grid(p, t - 0.05))
        assert inside.feasible[0]
        for s in np.arange(0.0, t, 2.5):     # every tilt up to it (on the ladder)
            assert hs.constraint_values(D60, grid=_ring_grid(p, s)).feasible[0]
        outside = hs.constraint_values(D60, grid=_ring_grid(p, t + 0.05))
        assert not outside.feasible[0]


def test_max_torsion_is_the_edge_checked_by_the_grid_path():
    s = max_torsion(D60, POS[:2])
    for p, v in zip(POS[:2], s):
        assert hs.constraint_values(D60, grid=_ring_grid(p, 0, torsion_deg=v - 0.05)).feasible[0]
        assert not hs.constraint_values(D60, grid=_ring_grid(p, 0, torsion_deg=v + 0.05)).feasible[0]


def test_stricter_requirements_never_give_more_capability():
    base = max_tilt(D60, POS)
    strict = max_tilt(D60, POS, limits=ConstraintLimits(min_inv_kJ=0.3))
    assert np.all(strict <= base + 1e-9) and np.any(strict < base - 0.5)
    real = max_tilt(D60, POS, mode="realistic")
    assert np.all(np.isnan(real) | (real <= base + 1e-9))
    assert np.isnan(real).all()      # point 60's coinciding platform joints break the realistic spacing
    # the requirement "tilt t reachable" holds on a shrinking set of positions as t grows
    m = capability_maps(D60, n=5, z_planes=(0.30,), step_deg=5.0, n_bisect=4)
    held = [np.mean(m.tilt_deg >= t) for t in (0, 10, 20, 25, 30, 40)]
    assert all(b <= a for a, b in zip(held, held[1:])) and held[0] == 1.0 and held[-1] < 1.0


def test_level_pose_not_admissible_gives_nan_and_bad_input_is_a_clear_error():
    th = max_tilt(D60, [[0.0, 0.0, 0.60]])            # far out of reach
    assert np.isnan(th[0])
    with pytest.raises(InvalidOptionError):
        max_tilt(D60, [[0.0, 0.0]])
    with pytest.raises(InvalidOptionError):
        max_tilt(D60, POS, step_deg=0)
