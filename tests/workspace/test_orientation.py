"""6-D task workspaces: orientation quadrature, angle conventions, constraints and fold on 6-D grids."""
import numpy as np
import pytest
from scipy import integrate

import hexa_sym as hs
from hexa_sym.errors import InvalidOptionError
from hexa_sym.compiled.evaluator import get_evaluator
from hexa_sym.robots.hexa.design import design_params_array
from oracles.hexa_numpy import rotation_matrix
from hexa_sym.workspace.orientation import (orientation_poses, orientation_set, parse_orientations, pose_angles,
                                  tilt_torsion_from_matrix, tilt_torsion_matrix)
from hexa_sym.robots.hexa.paper import table2_designs, table2_point

T_DEG, S_DEG = 10.0, 15.0
C = np.cos(np.radians(T_DEG))
S = np.radians(S_DEG)


def _mean(rule, f):
    """Quadrature mean of f(normal (K, 3), torsion (K,)) over tilt ≤ 10°, torsion ±15°."""
    ang, w = orientation_set(f"tilt={T_DEG},torsion={S_DEG}", rule)
    th, ph, sg = ang.T
    n = np.column_stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])
    return float(np.sum(w * f(n, sg)))


@pytest.mark.parametrize("rule", ["gauss:1", "gauss:2", "gauss:5", "lobatto:2", "lobatto:4", "gauss:3,7,2",
                                  "lobatto:3,8,3"])
def test_weights_positive_and_sum_to_one(rule):
    ang, w = orientation_set("tilt=10,torsion=15", rule)
    assert np.all(w > 0) and w.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.all(ang[:, 0] <= np.radians(T_DEG) + 1e-12) and np.all(np.abs(ang[:, 2]) <= S + 1e-12)


def test_closed_form_moments_exact():
    # uniform on the cap in u = cos θ: <u> = (1 + c)/2, <u²> = (1 + c + c²)/3; <n_x²> = <(1 − u²)>/2
    u1, u2 = (1 + C) / 2, (1 + C + C * C) / 3
    assert _mean("gauss:1", lambda n, s: n[:, 2]) == pytest.approx(u1, rel=1e-14)
    assert _mean("gauss:2", lambda n, s: n[:, 2] ** 2) == pytest.approx(u2, rel=1e-14)
    assert _mean("gauss:2", lambda n, s: n[:, 0] ** 2) == pytest.approx((1 - u2) / 2, rel=1e-12)
    assert _mean("gauss:2", lambda n, s: n[:, 0] * n[:, 1] + n[:, 0] + n[:, 1] ** 3) == pytest.approx(0, abs=1e-15)
    assert _mean("gauss:2", lambda n, s: s ** 2) == pytest.approx(S ** 2 / 3, rel=1e-13)
    # <n_x⁴> = 3/8 <(1 − u²)²>: degree 4 in u, exact with 3 Gauss nodes and 6 azimuths, and lobatto:4 (2·4−3 = 5)
    m4 = 3 / 8 * (1 - 2 * u2 + (1 - C ** 5) / (5 * (1 - C)))
    for rule in ("gauss:3", "lobatto:4"):
        assert _mean(rule, lambda n, s: n[:, 0] ** 4) == pytest.approx(m4, rel=1e-11)
    assert _mean("lobatto:3", lambda n, s: s ** 2 + n[:, 2] ** 3) == pytest.approx(
        S ** 2 / 3 + (1 - C ** 4) / (4 * (1 - C)), rel=1e-12)


def test_cap_measure_and_convergence_against_quad_in_tilt():
    """The rule integrates over the cap with the area element sin θ dθ dφ (reference by quadrature in θ and
    φ, not in u = cos θ) and converges fast for a smooth function of the rotation."""
    f = lambda nx, ny, nz: np.exp(6 * nx - 4 * ny) * np.cos(9 * nx * ny + nz)
    T = np.radians(T_DEG)

    def on_sphere(th, ph):
        return f(np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)) * np.sin(th)

    ref = integrate.dblquad(on_sphere, 0, 2 * np.pi, 0, T, epsabs=0, epsrel=1e-12)[0] / (2 * np.pi * (1 - np.cos(T)))
    errs = [abs(_mean(f"gauss:{n}", lambda nn, s: f(nn[:, 0], nn[:, 1], nn[:, 2])) - ref) for n in (1, 2, 3, 4, 6)]
    assert errs[-1] < 1e-8 * abs(ref)
    assert all(b < a / 4 for a, b in zip(errs, errs[1:]))          # measured: 0.034, 0.0082, 1.1e-4, 5e-6, 8e-10
    # the cap area fraction with θ ≤ T/2 is (1 − cos(T/2)) / (1 − cos T); an indicator converges as 1/n
    frac = (1 - np.cos(T / 2)) / (1 - np.cos(T))
    got = _mean("gauss:40,1,1", lambda nn, s: (nn[:, 2] >= np.cos(T / 2)).astype(float))
    assert got == pytest.approx(frac, abs=0.02)


def test_round_trip_of_tilt_and_torsion(rng):
    th = np.radians(rng.uniform(0, 60, 500))
    ph = rng.uniform(-np.pi, np.pi, 500)
    sg = np.radians(rng.uniform(-179, 179, 500))
    rxyz = pose_angles(tilt_torsion_matrix(th, ph, sg))
    R = rotation_matrix(rxyz[:, 0], rxyz[:, 1], rxyz[:, 2])        # the model's convention, numpy path
    t2, s2 = tilt_torsion_from_matrix(R)
    np.testing.assert_allclose(t2, th, atol=1e-9)
    np.testing.assert_allclose(np.angle(np.exp(1j * (s2 - sg))), 0, atol=1e-9)
    np.testing.assert_allclose(np.arctan2(R[:, 1, 2], R[:, 0, 2]), ph, atol=1e-9)     # azimuth of the normal
    # torsion is the rotation about the normal: a pure torsion at zero tilt is Rz(σ)
    np.testing.assert_allclose(tilt_torsion_matrix(0.0, 0.7, 0.3), rotation_matrix(0, 0, 0.3), atol=1e-15)


def test_grid_with_orientations_layout_and_angles():
    g = hs.make_grid("paper", orientations="tilt=10,torsion=15", orientation_rule="lobatto:3,8,3")
    pos = hs.make_grid("paper")
    assert g.n_orientations == 51 and g.n_positions == 27 and g.n == 27 * 51
    assert g.weights.sum() == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_array_equal(g.poses[::51, :3], pos.poses[:, :3])
    R = rotation_matrix(g.poses[:, 3], g.poses[:, 4], g.poses[:, 5])
    tilt, tors = tilt_torsion_from_matrix(R)
    assert np.degrees(tilt).max() == pytest.approx(10.0, abs=1e-9)           # boundary tilt is on the grid
    assert np.degrees(np.abs(tors)).max() == pytest.approx(15.0, abs=1e-9)
    np.testing.assert_allclose(tilt[:51], g.angles[:, 0], atol=1e-9)
    assert g.name == "paper|tilt=10,torsion=15|lobatto:3,8,3" and g.orientations == "tilt=10,torsion=15"
    assert hs.task_grid("hexa-6d").name == g.name
    level = hs.make_grid("paper", orientations="tilt=0,torsion=0")
    np.testing.assert_array_equal(level.poses, pos.poses)


@pytest.mark.parametrize("bad", ["tilt=ten", "tilt=-1", "tilt=70", "twist=5", "tilt 10", 10])
def test_bad_orientation_spec_is_a_clear_error(bad):
    with pytest.raises(InvalidOptionError):
        parse_orientations(bad)


@pytest.mark.parametrize("rule", ["simpson:3", "gauss:0", "gauss:2,3", "lobatto:1"])
def test_bad_rule_is_a_clear_error(rule):
    with pytest.raises(InvalidOptionError):
        hs.make_grid("paper", orientations="tilt=10,torsion=15", orientation_rule=rule)


def test_mirror_fold_is_exact_on_a_6d_grid():
    g = hs.make_grid("nodes:2", orientations="tilt=10,torsion=15", orientation_rule="lobatto:3,8,3")
    P, _ = design_params_array(table2_designs()[::4])
    ev = get_evaluator()
    fold = ev.global_quantities(P, g.poses, g.weights, fold=True)
    full = ev.global_quantities(P, g.poses, g.weights, fold=False)
    for k in fold:
        np.testing.assert_allclose(fold[k], full[k], rtol=1e-12, atol=1e-14, err_msg=k)
    reps, _, counts = hs.workspace.mirror_fold(g.poses, g.weights)
    assert len(reps) < 0.6 * g.n and counts.sum() == g.n     # the fold really pairs tilted poses
    # the mirror of a tilted, twisted pose (x, −y, z, −rx, ry, −rz) is S R S: same local indices
    q = g.poses[g.n // 2 + 7]
    li = hs.local_indices(table2_point(60), np.vstack([q, q * [1, -1, 1, -1, 1, -1]]))
    np.testing.assert_allclose(li.inv_kJ[0], li.inv_kJ[1], rtol=1e-10)
    np.testing.assert_allclose(li.inv_kM[0], li.inv_kM[1], rtol=1e-10)


def test_level_reachable_but_not_tilted_is_infeasible_on_the_6d_grid():
    design = [0.2448, 0.141, 113.287, 0.1662, 0.4055]
    g6 = hs.make_grid("paper", orientations="tilt=10", orientation_rule="lobatto:2,8,1")
    level = hs.constraint_values(design, grid="paper")
    tilted = hs.constraint_values(design, grid=g6)
    assert level.feasible[0] and not tilted.feasible[0]
    assert tilted.as_dict()["reach"][0] > 0
    # independent path: the local evaluation pose by pose finds the unreachable tilted poses
    li = hs.local_indices(design, g6.poses)
    assert li.reachable.mean() == pytest.approx(tilted.indices.frac_reachable[0], abs=1e-12)
    assert hs.local_indices(design, hs.make_grid("paper").poses).reachable.all()
    bad = g6.poses[~li.reachable]
    assert np.all(np.abs(bad[:, 3:]).max(axis=1) > 0)          # only tilted poses fail


def test_problem_and_global_indices_take_a_6d_grid():
    g = hs.make_grid("paper", orientations="tilt=5,torsion=5", orientation_rule="gauss:2")
    X = np.array([d.as_array() for d in table2_designs()[:3]])
    prob = hs.HexaProblem(grid=g)
    F, G, ix = prob.evaluate_designs(X)
    gi = hs.global_indices(X, grid=g)
    np.testing.assert_allclose(-F[:, 0], gi.eta_J, rtol=1e-14)
    np.testing.assert_allclose(G, hs.constraint_values(X, grid=g).G, rtol=1e-14)
    assert ix.grid == g.name
    # η is the weighted mean of the local index over every pose of the 6-D grid (local path)
    li = hs.local_indices(X[0], g.poses)
    assert gi.eta_J[0] == pytest.approx(np.sum(li.inv_kJ * g.weights), rel=1e-10)
    with pytest.raises(InvalidOptionError):
        hs.make_grid(g, orientations="tilt=5")


def test_orientation_poses_match_rotation_of_pose_convention():
    ang, _ = orientation_set("tilt=10,torsion=15", "gauss:2")
    rxyz = orientation_poses(ang)
    R = rotation_matrix(rxyz[:, 0], rxyz[:, 1], rxyz[:, 2])
    np.testing.assert_allclose(R, tilt_torsion_matrix(ang[:, 0], ang[:, 1], ang[:, 2]), atol=1e-14)


def test_a_6d_grid_name_and_task_name_rebuild_the_grid(tmp_path):
    g = hs.make_grid("cells:2", orientations="tilt=10,torsion=15", orientation_rule="Lobatto:3, 8, 3")
    again = hs.make_grid(g.name)
    assert again.name == g.name == "cells:2|tilt=10,torsion=15|lobatto:3,8,3"
    np.testing.assert_array_equal(again.poses, g.poses)
    np.testing.assert_array_equal(again.weights, g.weights)
    np.testing.assert_array_equal(hs.make_grid("hexa-6d").poses, hs.task_grid("hexa-6d").poses)
    for bad in ("paper|tilt=10|gauss:2|x", "paper|tilt=x", "hexa-7d"):
        with pytest.raises(InvalidOptionError):
            hs.make_grid(bad)
    with pytest.raises(InvalidOptionError):
        hs.make_grid("hexa-6d", orientations="tilt=5")
    # a run directory records the grid by its spec string, so a 6-D run resumes
    from hexa_sym.optim import optimize
    r = optimize("nsga2", budget=40, seed=1, grid="hexa-6d", out=tmp_path / "run", pop_size=20)
    again = optimize(resume=tmp_path / "run")
    np.testing.assert_array_equal(r.F, again.F)
