"""The reduced-operation mass construction (core, full_fast) equals the direct body-by-body one (full)."""
import itertools

import casadi as ca
import numpy as np
import pytest

from hexa_sym.robots.hexa import mass, model, sx_ops
from hexa_sym.robots.hexa.options import ModelOptions

from conftest import random_designs, random_poses

OPTIONS = [dict(branch=b, arm_planes=a, inertia_frame=f)
           for b, a, f in itertools.product(("out", "in"), ("pair", "radial"), ("RIRt", "RtIR"))]


def _cases(rng, branch, n_designs=4, n_poses=5):
    """(design params, pose) pairs at reachable poses (poses mirrored below the base for branch 'in')."""
    f = model.functions(ModelOptions())["full"]
    out = []
    for d in random_designs(rng, n_designs):
        for q in random_poses(rng, n_poses, max_rot_deg=15):
            if branch == "in":
                q = q.copy()
                q[2] *= -1
            qq = q.copy()
            qq[2] = abs(qq[2])
            if np.asarray(f(q=qq, p=d.params())["reach"]).min() >= 0:
                out.append((d.params(), q))
    assert len(out) >= 5
    return out


def _close(b, a, rtol=1e-10):
    a, b = np.asarray(a, float), np.asarray(b, float)
    np.testing.assert_allclose(b, a, rtol=rtol, atol=rtol * max(np.abs(a).max(), 1e-300))


@pytest.mark.parametrize("opts", OPTIONS, ids=lambda o: "-".join(o.values()))
def test_fast_M_and_MJ_equal_direct(rng, opts):
    f = model.functions(ModelOptions(**opts))
    for p, q in _cases(rng, opts["branch"]):
        a = f["full"](q=q, p=p)
        b = f["full_fast"](q=q, p=p)
        assert np.asarray(a["reach"]).min() >= 0
        for k in ("M", "MJ"):
            _close(b[k].full(), a[k].full())
        for k in ("J_X", "J", "J_q", "J_d", "cos_alpha1", "cos_alpha2", "U", "P", "theta", "reach"):
            _close(b[k].full(), a[k].full(), rtol=1e-13)


@pytest.mark.parametrize("opts", OPTIONS, ids=lambda o: "-".join(o.values()))
def test_core_outputs_equal_full(rng, opts):
    f = model.functions(ModelOptions(**opts))
    core = f["core"]
    for p, q in _cases(rng, opts["branch"]):
        a = f["full"](q=q, p=p)
        c = core(X=f["pose"](q=q)["X"], D=f["design"](p=p)["D"])
        _close(c["MJ"].full(), a["MJ"].full())
        for k in ("J_d", "reach", "cos_alpha1", "cos_alpha2", "U", "P"):
            A, C = a[k].full(), c[k].full()
            np.testing.assert_allclose(C, A, rtol=1e-10, atol=1e-12 * max(np.abs(A).max(), 1.0), err_msg=k)


@pytest.mark.parametrize("opts", OPTIONS[:4], ids=lambda o: "-".join(o.values()))
def test_cartesian_split_reassembles_direct_M(rng, opts):
    """M = Gᵀ M_X G + C G + Gᵀ Cᵀ + D from :func:`mass.cartesian_split` equals the direct M."""
    q, p = ca.SX.sym("q", 6), ca.SX.sym("p", 8)
    e = model.kinematics(q, p, ModelOptions(**opts))
    M_X, C, D = mass.cartesian_split(e)
    G = ca.solve(e.J_X, ca.diag(e.J_q))
    M = G.T @ M_X @ G + C @ G + G.T @ C.T + ca.diag(D)
    fM = ca.Function("fM", [q, p], [M, M_X - M_X.T])
    full = model.functions(ModelOptions(**opts))["full"]
    for pp, qq in _cases(rng, opts["branch"], 3, 4):
        Mb, asym = fM(qq, pp)
        _close(Mb.full(), full(q=qq, p=pp)["M"].full())
        assert np.abs(asym.full()).max() == 0


def test_qr_solve_is_accurate_on_ill_conditioned_and_unpivoted_hostile_matrices():
    """Householder solve: a zero leading pivot and a condition number of ~1e8 cause no trouble."""
    A, B = ca.SX.sym("A", 6, 6), ca.SX.sym("B", 6, 6)
    f = ca.Function("f", [A, B], [sx_ops.qr_solve(A, B)])
    rng = np.random.default_rng(3)
    for case in range(20):
        An = rng.standard_normal((6, 6))
        if case % 2 == 0:
            An[0, 0] = 0.0
            An[1, 1] = 1e-14
        if case % 3 == 0:
            u, s, vt = np.linalg.svd(An)
            An = u @ np.diag(np.logspace(0, -8, 6)) @ vt
        X = rng.standard_normal((6, 6))
        Bn = An @ X
        got = f(An, Bn).full()
        res = np.abs(An @ got - Bn).max() / (np.abs(An).max() * np.abs(got).max())
        assert res < 1e-14
        np.testing.assert_allclose(got, np.linalg.solve(An, Bn), rtol=0, atol=1e-14 * np.linalg.cond(An)
                                   * np.abs(X).max() * 10)


def test_core_is_small():
    """Regression guard on the per-pose instruction count of the batch core."""
    for opts in OPTIONS:
        assert model.functions(ModelOptions(**opts))["core"].n_instructions() < 2400
