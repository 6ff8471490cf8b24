"""Three independent evaluation paths agree: generated C, CasADi's virtual machine, plain numpy."""
import numpy as np
import pytest

import hexa_sym
from hexa_sym.robots.hexa import paper
from hexa_sym.compiled.evaluator import get_evaluator
from oracles.hexa_numpy import numpy_local
from hexa_sym.workspace import make_grid

from conftest import random_designs, random_poses

BACKENDS = ["casadi", "compiled"]


def _design_array(rng, n):
    return np.array([d.as_array() for d in random_designs(rng, n)])


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("opts", [{}, {"arm_planes": "radial"}, {"inertia_frame": "RtIR"}])
def test_local_matrices_match_numpy(rng, backend, opts):
    branch = {"out": -1, "in": 1}[opts.get("branch", "out")]
    for d in random_designs(rng, 3):
        q = random_poses(rng, 8)
        r = hexa_sym.local_indices(d, q, backend=backend, **opts)
        ref = numpy_local(d.params(), q, branch=branch, arm_planes=opts.get("arm_planes", "pair"),
                          inertia_frame=opts.get("inertia_frame", "RIRt"))
        np.testing.assert_array_equal(r.reachable, ref["reachable"] & ~ref["singular"])
        np.testing.assert_array_equal(r.singular, ref["singular"])
        ok = r.reachable
        for k in ("theta", "J", "J_d", "M", "J_X", "J_q", "MJ"):
            scale = np.nanmax(np.abs(ref[k][ok])) if ok.any() else 1.0
            np.testing.assert_allclose(r[k][ok], ref[k][ok], rtol=1e-9, atol=1e-10 * scale)
        np.testing.assert_allclose(r.inv_kJ[ok], ref["inv_kJ"][ok], rtol=1e-10)
        np.testing.assert_allclose(r.inv_kM[ok], ref["inv_kM"][ok], rtol=1e-10)


def test_backends_agree_on_global_indices_and_constraints(rng):
    X = _design_array(rng, 60)
    X[5] = [0.05, 0.15, 119, 0.25, 0.4]      # does not exist
    X[6] = [0.3, 0.1, 20, 0.15, 0.2]         # exists, does not reach everything
    for grid in ("paper", "cells:4"):
        g = make_grid(grid)
        P = np.array([hexa_sym.Design.from_array(x).params() if i != 5 else np.full(8, np.nan)
                      for i, x in enumerate(X)])
        a = get_evaluator(backend="casadi").global_quantities(P, g.poses, g.weights)
        b = get_evaluator(backend="compiled").global_quantities(P, g.poses, g.weights)
        for k in a:
            np.testing.assert_array_equal(np.isnan(a[k]), np.isnan(b[k]), err_msg=k)
            m = np.isfinite(a[k])
            np.testing.assert_allclose(b[k][m], a[k][m], rtol=1e-10, atol=1e-13, err_msg=k)
    assert np.isnan(a["eta_J"][5]) and np.isnan(a["eta_J"][6]) and 0 <= a["frac_reachable"][6] < 1


def test_per_pose_quantities_agree(rng):
    P = np.array([d.params() for d in random_designs(rng, 10)])
    q = random_poses(rng, 30, max_rot_deg=20)
    a = get_evaluator(backend="casadi").pose_quantities(P, q)
    b = get_evaluator(backend="compiled").pose_quantities(P, q)
    for k in a:
        m = np.isfinite(a[k].astype(float))
        np.testing.assert_array_equal(m, np.isfinite(b[k].astype(float)), err_msg=k)
        np.testing.assert_allclose(b[k][m].astype(float), a[k][m].astype(float), rtol=1e-10, atol=1e-13,
                                   err_msg=k)


def test_global_indices_match_numpy_mean(rng):
    X = _design_array(rng, 20)
    g = hexa_sym.global_indices(X)
    grid = make_grid("paper")
    ref = numpy_local(np.array([hexa_sym.Design.from_array(x).params() for x in X]), grid.poses,
                      mass_assembly="cartesian")
    full = ref["reachable"].all(axis=1)
    np.testing.assert_array_equal(np.isfinite(g.eta_J), full)
    np.testing.assert_allclose(g.eta_J[full], ref["inv_kJ"][full].mean(axis=1), rtol=1e-10)
    np.testing.assert_allclose(g.eta_M[full], ref["inv_kM"][full].mean(axis=1), rtol=1e-10)
    np.testing.assert_allclose(g.min_inv_kM[full], ref["inv_kM"][full].min(axis=1), rtol=1e-10)


def test_threads_give_identical_results(rng):
    X = _design_array(rng, 101)
    a = hexa_sym.global_indices(X, n_threads=1)
    b = hexa_sym.global_indices(X, n_threads=2)
    np.testing.assert_array_equal(a.eta_J, b.eta_J)
    np.testing.assert_array_equal(a.eta_M, b.eta_M)


def test_table2_on_compiled_backend():
    g = hexa_sym.global_indices(paper.table2_designs())
    c = hexa_sym.global_indices(paper.table2_designs(), backend="casadi")
    np.testing.assert_allclose(g.eta_J, c.eta_J, rtol=1e-10)
    np.testing.assert_allclose(g.eta_M, c.eta_M, rtol=1e-10)
    assert get_evaluator().backend == "compiled"


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("grid", ["paper", "cells:5", "gauss:4", 4])
def test_mirror_folded_grid_equals_full_grid(rng, backend, grid):
    """The mirror symmetry y → −y that global evaluation exploits holds for every design: folding the
    grid changes nothing but round-off (an independent check of the symmetry argument)."""
    X = _design_array(rng, 40)
    X[3] = [0.3, 0.1, 20, 0.15, 0.2]           # reaches only part of the workspace
    P = np.array([hexa_sym.Design.from_array(x).params() for x in X])
    g = make_grid(grid)
    ev = get_evaluator(backend=backend)
    a = ev.global_quantities(P, g.poses, g.weights, fold=False)
    b = ev.global_quantities(P, g.poses, g.weights, fold=True)
    for k in a:
        np.testing.assert_array_equal(np.isnan(a[k]), np.isnan(b[k]), err_msg=k)
        m = np.isfinite(a[k])
        np.testing.assert_allclose(b[k][m], a[k][m], rtol=1e-10, atol=1e-15, err_msg=k)


def test_mirror_fold_pairs_rotated_poses(rng):
    from hexa_sym.workspace import mirror_fold
    q = random_poses(rng, 30, max_rot_deg=15)
    mirrored = q * np.array([1, -1, 1, -1, 1, -1])
    poses = np.vstack([q, mirrored, [[0, 0, 0.3, 0, 0.1, 0]]])
    w = np.full(len(poses), 1 / len(poses))
    fp, fw, fc = mirror_fold(poses, w)
    assert len(fp) == 31 and fc.sum() == len(poses) and fw.sum() == pytest.approx(1.0)
    assert np.all(fp[fc == 2, 1] >= 0)
    # the mirrored poses really are equivalent: same local indices (legs permuted)
    d = random_designs(rng, 1)[0]
    a = hexa_sym.local_indices(d, q)
    b = hexa_sym.local_indices(d, mirrored)
    np.testing.assert_array_equal(a.reachable, b.reachable)
    np.testing.assert_allclose(b.inv_kJ[a.reachable], a.inv_kJ[a.reachable], rtol=1e-10)
    np.testing.assert_allclose(b.inv_kM[a.reachable], a.inv_kM[a.reachable], rtol=1e-10)
    # unequal weights are not folded
    w2 = w.copy()
    w2[0] *= 2
    assert len(mirror_fold(poses, w2 / w2.sum())[0]) == 32


def test_indices_only_path_equals_full_pose_path(rng):
    P = np.array([d.params() for d in random_designs(rng, 5)] + [np.full(8, np.nan)])
    q = random_poses(rng, 40, max_rot_deg=20)
    for backend in BACKENDS:
        ev = get_evaluator(backend=backend)
        a = ev.pose_quantities(P, q)
        b = ev.local_index_values(P, q)
        for k in ("inv_kJ", "inv_kM"):
            np.testing.assert_array_equal(b[k], a[k])
        assert np.isnan(b["inv_kJ"][-1]).all()
