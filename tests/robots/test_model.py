"""The CasADi symbolic model checked by independent paths (forward kinematics, finite differences,
kinetic energy body by body, symmetries) and against the paper's Table 2."""
from types import SimpleNamespace

import numpy as np
import pytest

from hexa_sym.robots.hexa import model

from hexa_sym.robots.hexa import paper
from hexa_sym.robots.hexa.options import ModelOptions
from hexa_sym.workspace import make_grid

from conftest import random_designs, random_poses


def full(design, pose, **opts):
    f = model.functions(ModelOptions(**opts))["full"]
    r = f(q=np.asarray(pose, float), p=design.params())
    return {k: v.full() for k, v in r.items()}


def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def expm_so3(w):
    th = np.linalg.norm(w)
    if th == 0:
        return np.eye(3)
    K = skew(w / th)
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def euler_from_R(R):
    """Inverse of R = Rz Ry Rx for |ry| < 90°."""
    return np.arctan2(R[2, 1], R[2, 2]), -np.arcsin(R[2, 0]), np.arctan2(R[1, 0], R[0, 0])


@pytest.mark.parametrize("opts", [{}, {"arm_planes": "radial"}, {"branch": "in"}])
def test_ik_forward_residual(rng, opts):
    for d in random_designs(rng, 5):
        for q in random_poses(rng, 6):
            r = full(d, q, **opts)
            if np.any(r["reach"] < 0):
                continue
            # |P_i − U_i| must equal l2, and U_i must lie on the arm circle of radius l1 about B_i
            rod = np.linalg.norm(r["P"] - r["U"], axis=0)
            assert np.max(np.abs(rod - d.l2)) < 1e-12
            assert np.all(np.abs(r["cos_alpha1"]) <= 1 + 1e-12)


def test_rotation_convention():
    rx, ry, rz = 0.1, -0.2, 0.3
    Rx = np.array([[1, 0, 0], [0, np.cos(rx), -np.sin(rx)], [0, np.sin(rx), np.cos(rx)]])
    Ry = np.array([[np.cos(ry), 0, np.sin(ry)], [0, 1, 0], [-np.sin(ry), 0, np.cos(ry)]])
    Rz = np.array([[np.cos(rz), -np.sin(rz), 0], [np.sin(rz), np.cos(rz), 0], [0, 0, 1]])
    R = np.array(model.rotation_matrix(rx, ry, rz), dtype=float)
    np.testing.assert_allclose(R, Rz @ Ry @ Rx, atol=1e-15)


def test_theta_B_equal_chords():
    d = paper.table2_point(60)
    r = full(d, [0, 0, 0.3, 0, 0, 0])
    # joints 1 and 2: chord on base equals chord on platform (docs/robots/hexa.md#geometry)
    B = [np.array([d.r_B * np.cos(t), d.r_B * np.sin(t)]) for t in (-d.theta_B / 2, d.theta_B / 2)]
    p = [np.array([d.r_P * np.cos(t), d.r_P * np.sin(t)]) for t in (-d.theta_P / 2, d.theta_P / 2)]
    assert np.linalg.norm(B[0] - B[1]) == pytest.approx(np.linalg.norm(p[0] - p[1]), rel=1e-14)
    # at the centred pose the six arms are identical by symmetry
    assert np.ptp(r["theta"]) < 1e-12


@pytest.mark.parametrize("opts", [{}, {"arm_planes": "radial"}])
def test_jacobian_against_finite_differences(rng, opts):
    """θ̇ = J Ẋ with Ẋ = [v; ω]; rotations perturbed on the left, R' = exp([δω×]) R."""
    h = 1e-6
    for d in random_designs(rng, 3):
        for q in random_poses(rng, 3):
            r = full(d, q, **opts)
            if np.any(r["reach"] < 0):
                continue
            R = np.array(model.rotation_matrix(*q[3:]), float)
            J_fd = np.zeros((6, 6))
            for k in range(6):
                th = []
                for sgn in (1, -1):
                    qq = q.copy()
                    if k < 3:
                        qq[k] += sgn * h
                    else:
                        w = np.zeros(3)
                        w[k - 3] = sgn * h
                        qq[3:] = euler_from_R(expm_so3(w) @ R)
                    th.append(full(d, qq, **opts)["theta"].ravel())
                J_fd[:, k] = (th[0] - th[1]) / (2 * h)
            np.testing.assert_allclose(r["J"], J_fd, rtol=1e-6, atol=1e-6 * np.abs(J_fd).max())
            # homogenised Jacobian: rotational columns divided by r_P
            np.testing.assert_allclose(r["J_d"][:, 3:] * d.r_P, r["J"][:, 3:], rtol=1e-14)


def test_mass_matrix_symmetric_positive_definite(rng):
    for d in random_designs(rng, 4):
        for q in random_poses(rng, 4):
            M = full(d, q)["M"]
            np.testing.assert_allclose(M, M.T, rtol=1e-12, atol=1e-15 * np.abs(M).max())
            assert np.linalg.eigvalsh(M).min() > 0


def test_fast_mass_matrix_equals_direct(rng):
    """The Cartesian-first construction used by the compiled core equals docs/robots/hexa.md#mass-model body by body."""
    for opts in ({}, {"inertia_frame": "RtIR"}, {"arm_planes": "radial"}):
        f = model.functions(ModelOptions(**opts))
        for d in random_designs(rng, 3):
            for q in random_poses(rng, 3):
                a = f["full"](q=q, p=d.params())
                b = f["full_fast"](q=q, p=d.params())
                for k in ("M", "MJ"):
                    A, B = a[k].full(), b[k].full()
                    np.testing.assert_allclose(B, A, rtol=1e-10, atol=1e-12 * np.abs(A).max())


def test_density_scales_mass_not_indices():
    d = paper.table2_point(60)
    d3 = d.replace(density=3 * d.density)
    q = [0.02, -0.01, 0.31, 0.05, -0.03, 0.1]
    a, b = full(d, q), full(d3, q)
    np.testing.assert_allclose(b["M"], 3 * a["M"], rtol=1e-12)
    from hexa_sym import global_indices
    g1 = global_indices(d, backend="casadi")
    g3 = global_indices(d3, backend="casadi")
    assert g3.eta_J[0] == pytest.approx(g1.eta_J[0], rel=1e-12)
    assert g3.eta_M[0] == pytest.approx(g1.eta_M[0], rel=1e-12)


def test_z_mirror_with_other_branch_gives_identical_indices(rng):
    """The set-up mirrored in z (platform below the base) on the '+' branch is the same robot.

    ``local_indices`` refuses z ≤ 0 (outside the Hexa's domain), so this property of the equations is
    checked on the evaluator, which does not apply the domain check.
    """
    from hexa_sym.compiled.evaluator import get_evaluator
    d = random_designs(rng, 1)[0]
    q = random_poses(rng, 5, max_rot_deg=0)
    qm = q.copy()
    qm[:, 2] *= -1
    a = get_evaluator(backend="casadi").local(d.params(), q)
    b = get_evaluator({"branch": "in"}, backend="casadi").local(d.params(), qm)
    a, b = SimpleNamespace(**a), SimpleNamespace(**b)
    ok = a.reachable
    assert ok.any()
    np.testing.assert_array_equal(a.reachable, b.reachable)
    np.testing.assert_allclose(b.inv_kJ[ok], a.inv_kJ[ok], rtol=1e-10)
    np.testing.assert_allclose(b.inv_kM[ok], a.inv_kM[ok], rtol=1e-10)
    np.testing.assert_allclose(b.theta[ok], -a.theta[ok], atol=1e-12)


def test_table2_reproduced_on_paper_grid():
    """docs/paper-study.md#table-2: η_J within 0.02 % (rows 2–9), 0.2 % (row 1); η_M within 1 %."""
    from hexa_sym import global_indices
    g = global_indices(paper.table2_designs(), backend="casadi")
    dev_J = np.abs(g.eta_J / paper.TABLE2[:, 1] - 1)
    dev_M = np.abs(g.eta_M / paper.TABLE2[:, 2] - 1)
    assert dev_J[0] < 2e-3
    assert np.all(dev_J[1:] < 2e-4)
    assert np.all(dev_M < 1e-2)
    # and none of the printed constraints is active (docs/robots/hexa.md#constraints)
    assert np.all((g.min_inv_kJ > 0.33) & (g.min_inv_kJ < 0.42))
    assert np.all((g.min_inv_kM > 0.06) & (g.min_inv_kM < 0.073))


def test_literal_paper_inertia_shifts_eta_M_slightly():
    from hexa_sym import global_indices
    d = paper.table2_point(60)
    a = global_indices(d, backend="casadi").eta_M[0]
    b = global_indices(d, backend="casadi", inertia_frame="RtIR").eta_M[0]
    # R = I on the workspace grid: the two forms coincide there; they differ only for rotated poses
    assert b == pytest.approx(a, rel=1e-12)
    from hexa_sym import local_indices
    q = [0, 0, 0.3, 0.3, 0.2, 0.4]
    la = local_indices(d, q, backend="casadi")
    lb = local_indices(d, q, backend="casadi", inertia_frame="RtIR")
    assert not np.allclose(la.M, lb.M, rtol=1e-6)


def test_grids():
    g = make_grid("paper")
    assert g.n == 27 and g.weights.sum() == pytest.approx(1.0)
    assert set(np.round(g.poses[:, 2], 12)) == {0.25, 0.30, 0.35}
    assert make_grid(5).n == 125
    c = make_grid("cells:4")
    assert c.poses[:, 0].min() == pytest.approx(-0.0375)
    gl = make_grid("gauss:3")
    assert gl.weights.sum() == pytest.approx(1.0)
    # Gauss–Legendre integrates a cubic in z exactly: mean of z³ over [0.25, 0.35]
    exact = (0.35 ** 4 - 0.25 ** 4) / 4 / 0.1
    assert np.sum(gl.weights * gl.poses[:, 2] ** 3) == pytest.approx(exact, rel=1e-13)


def test_convergent_grid_rules_agree():
    """cells:n and gauss:n converge to the same continuous average; the 3³ node mean does not."""
    from hexa_sym import global_indices
    d = paper.table2_point(60)
    cells = global_indices(d, grid="cells:12", backend="casadi").eta_J[0]
    gauss = global_indices(d, grid="gauss:6", backend="casadi").eta_J[0]
    nodes = global_indices(d, grid="paper", backend="casadi").eta_J[0]
    assert abs(cells - gauss) / gauss < 2e-3
    assert (gauss - nodes) / nodes > 0.03   # the 27-node mean is ≈ 6–7 % low (docs/robots/hexa.md#quadrature)


@pytest.mark.parametrize("which", ["full", "full_fast"])
def test_mass_matrix_equals_kinetic_energy_body_by_body(rng, which):
    """½ θ̇ᵀ M θ̇ equals Σ bodies ½ m v² + ½ ωᵀ I ω with velocities from finite differences of body
    positions along a platform twist (tests/body_energy.py uses neither J nor M)."""
    from body_energy import kinetic_energy_fd, model_energy
    f = model.functions()[which]

    def ik(p, X):
        return np.array(f(q=np.asarray(X).T, p=np.tile(p, (len(X), 1)).T)["theta"].full()).T

    checked = 0
    for d in random_designs(rng, 4):
        for q in random_poses(rng, 3):
            if np.any(f(q=q, p=d.params())["reach"].full() < 1e-3):
                continue
            twist = np.concatenate([rng.normal(0, 0.2, 3), rng.normal(0, 1.0, 3)])
            T_bodies, theta_dot = kinetic_energy_fd(d.params(), q, twist, ik=ik)
            M = f(q=q, p=d.params())["M"].full()
            assert model_energy(M, theta_dot) == pytest.approx(T_bodies, rel=1e-6)
            checked += 1
    assert checked >= 6


def test_paper_literal_inertia_fails_the_energy_check():
    """The printed Rᵀ I R is the wrong way round: on a tilted platform it misses the body energy."""
    from body_energy import kinetic_energy_fd, model_energy
    d = paper.table2_point(60)
    q = np.array([0.01, -0.02, 0.3, np.radians(12), np.radians(-8), np.radians(20)])
    twist = np.array([0, 0, 0, 1.0, 0.6, 0.0])
    T_bodies, theta_dot = kinetic_energy_fd(d.params(), q, twist)
    M_ok = full(d, q)["M"]
    M_lit = full(d, q, inertia_frame="RtIR")["M"]
    assert model_energy(M_ok, theta_dot) == pytest.approx(T_bodies, rel=1e-6)
    assert abs(model_energy(M_lit, theta_dot) / T_bodies - 1) > 1e-3
