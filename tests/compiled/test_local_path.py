"""The full-matrix local path (hexa_eval_local in C) against the VM, the numpy model and finite differences;
singular and out-of-domain poses."""
import numpy as np
import pytest

import hexa_sym
from hexa_sym import PoseOutsideDomainError
from hexa_sym.robots.hexa import paper
from hexa_sym.errors import InvalidPoseError
from hexa_sym.compiled.evaluator import get_evaluator
from oracles.hexa_numpy import numpy_geometry, numpy_local, rotation_matrix
from hexa_sym.robots.poses import SINGULAR_INV_K
from hexa_sym.workspace import Grid, make_grid

from conftest import random_designs, random_poses

FLOAT_FIELDS = ("theta", "J_X", "J", "J_q", "J_d", "M", "MJ", "alpha1_deg", "alpha2_deg", "inv_kJ", "inv_kM")
#: the pose of issue 12: every leg reaches, 1/k_J = 3.7e-8 (numpy's SVD)
NEAR_SINGULAR = [0.0, 0.0, 0.3, 0.0, 0.0, np.radians(115.726)]


def _euler_of(R):
    """(rx, ry, rz) with R = Rz(rz) Ry(ry) Rx(rx), away from ry = ±90°."""
    return np.array([np.arctan2(R[2, 1], R[2, 2]), -np.arcsin(R[2, 0]), np.arctan2(R[1, 0], R[0, 0])])


def _axis_rotation(w):
    """Rotation by the vector w (axis w/|w|, angle |w|), Rodrigues' formula."""
    t = np.linalg.norm(w)
    k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / t
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k


def _angle_deg(u, v):
    c = np.einsum("...k,...k", u, v) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


@pytest.mark.parametrize("opts", [{}, {"arm_planes": "radial"}, {"inertia_frame": "RtIR"},
                                  pytest.param({"branch": "in"}, marks=pytest.mark.slow)])
def test_compiled_equals_vm_on_every_field(rng, opts):
    for d in random_designs(rng, 3):
        q = random_poses(rng, 40, max_rot_deg=25)
        a = hexa_sym.local_indices(d, q, backend="compiled", **opts)
        b = hexa_sym.local_indices(d, q, backend="casadi", **opts)
        np.testing.assert_array_equal(a.reachable, b.reachable)
        np.testing.assert_array_equal(a.singular, b.singular)
        for k in FLOAT_FIELDS:
            np.testing.assert_array_equal(np.isnan(a[k]), np.isnan(b[k]), err_msg=k)
            m = np.isfinite(b[k])
            scale = np.abs(b[k][m]).max() if m.any() else 1.0
            np.testing.assert_allclose(a[k][m], b[k][m], rtol=1e-11, atol=1e-12 * scale, err_msg=k)


def test_matrices_against_numpy_model_and_joint_angles_from_geometry(rng):
    for d in random_designs(rng, 4):
        q = random_poses(rng, 30, max_rot_deg=20)
        r = hexa_sym.local_indices(d, q)
        ref = numpy_local(d.params(), q, mass_assembly="direct")
        ok = r.reachable
        assert ok.sum() >= 10
        for k in ("theta", "J_X", "J", "J_q", "J_d", "M", "MJ"):
            scale = np.abs(ref[k][ok]).max()
            np.testing.assert_allclose(r[k][ok], ref[k][ok], rtol=1e-9, atol=1e-10 * scale, err_msg=k)
        np.testing.assert_array_equal(r.M, np.swapaxes(r.M, -1, -2))          # symmetric exactly
        np.testing.assert_allclose(r.M[ok] @ r.J[ok], r.MJ[ok], rtol=1e-9, atol=1e-12 * np.abs(r.MJ[ok]).max())
        # joint angles from the numpy model's joint positions
        g = numpy_geometry(d.params(), q)
        rod = g["P"][0] - g["U"][0]
        arm = g["U"][0] - g["B"][0]
        normal = g["R"][0][:, None, :, 2]                                     # R e_z per pose
        np.testing.assert_allclose(r.alpha1_deg[ok], _angle_deg(rod, normal)[ok], atol=1e-7)
        np.testing.assert_allclose(r.alpha2_deg[ok], _angle_deg(arm, rod)[ok], atol=1e-7)


def test_jacobian_by_finite_differences_of_compiled_theta(rng):
    """θ̇ = J [v; ω] with ω in the world frame: central differences of the compiled θ."""
    d = random_designs(rng, 1)[0]
    q0 = random_poses(rng, 3, max_rot_deg=15)
    h = 1e-6
    for q in q0:
        r = hexa_sym.local_indices(d, q)
        assert r.reachable[0]
        R0 = np.asarray(rotation_matrix(*q[3:]))
        np.testing.assert_allclose(_euler_of(R0), q[3:], atol=1e-14)
        cols = []
        for k in range(6):
            qs = []
            for sgn in (1, -1):
                qq = q.copy()
                if k < 3:
                    qq[k] += sgn * h
                else:
                    w = np.zeros(3)
                    w[k - 3] = sgn * h
                    qq[3:] = _euler_of(_axis_rotation(w) @ R0)      # ω in the world frame
                qs.append(qq)
            t = hexa_sym.local_indices(d, qs).theta
            cols.append((t[0] - t[1]) / (2 * h))
        np.testing.assert_allclose(np.column_stack(cols), r.J[0], rtol=1e-6, atol=1e-6 * np.abs(r.J[0]).max())


def test_local_indices_on_a_large_batch_matches_indices_only_path(rng):
    """The full-matrix path and the indices-only batch path give the same indices (1,331 poses)."""
    d = paper.table2_point(60)
    q = make_grid(11).poses
    a = hexa_sym.local_indices(d, q)
    b = get_evaluator().local_index_values(d.params()[None, :], q)
    np.testing.assert_allclose(a.inv_kJ, b["inv_kJ"][0], rtol=1e-12)
    np.testing.assert_allclose(a.inv_kM, b["inv_kM"][0], rtol=1e-12)


# ---------------------------------------------------------------------------------------------- singular
@pytest.mark.parametrize("backend", ["compiled", "casadi"])
def test_near_singular_pose_of_the_issue_is_flagged(backend):
    d = paper.table2_point(60)
    ref = numpy_local(d.params(), np.array([NEAR_SINGULAR]))
    assert ref["reachable"][0] and ref["singular"][0]         # the independent numpy model flags it too
    r = hexa_sym.local_indices(d, [NEAR_SINGULAR, [0, 0, 0.3, 0, 0, 0]], backend=backend)
    assert r.singular.tolist() == [True, False]
    assert r.reachable.tolist() == [False, True]
    for k in FLOAT_FIELDS:
        assert np.isnan(r[k][0]).all(), k
        assert np.isfinite(r[k][1]).all(), k


@pytest.mark.parametrize("backend", ["compiled", "casadi"])
def test_singular_pose_on_a_grid_makes_global_indices_nan(backend):
    d = paper.table2_point(60)
    g = Grid("custom", np.array([NEAR_SINGULAR, [0, 0, 0.3, 0, 0, 0]]), np.array([0.5, 0.5]))
    r = hexa_sym.global_indices(d, g, backend=backend)
    assert np.isnan(r.eta_J[0]) and np.isnan(r.eta_M[0]) and r.frac_reachable[0] == 0.5
    assert r.reach_min[0] >= 0      # every leg reaches: it is the singularity that is not counted
    pq = get_evaluator(backend=backend).pose_quantities(d.params()[None, :], g.poses)
    assert pq["reachable"][0].tolist() == [False, True] and np.isnan(pq["inv_kJ"][0, 0])


def test_threshold_applies_to_both_indices_in_every_path():
    """Across a singularity 1/k_J and 1/k_M fall through 1e-6: flagged exactly where one is below it."""
    d = paper.table2_point(60)
    q = np.zeros((201, 6))
    q[:, 2], q[:, 5] = 0.3, np.radians(115.726 + np.linspace(-0.002, 0.002, 201))
    f = get_evaluator(backend="casadi").full(d.params(), q)     # unmasked matrices, numpy's SVD
    raw = [(lambda s: s[:, -1] / s[:, 0])(np.linalg.svd(f[k], compute_uv=False)) for k in ("J_d", "MJ")]
    low = np.minimum(*raw)
    assert (raw[0] < SINGULAR_INV_K).sum() > 5 and (raw[1] < SINGULAR_INV_K).sum() > (raw[0] < SINGULAR_INV_K).sum()
    assert (low >= SINGULAR_INV_K).sum() > 50
    expected = low < SINGULAR_INV_K
    clear = np.abs(np.log(low / SINGULAR_INV_K)) > 1e-6          # not within rounding of the threshold
    for backend in ("compiled", "casadi"):
        r = hexa_sym.local_indices(d, q, backend=backend)
        np.testing.assert_array_equal(r.singular[clear], expected[clear], err_msg=backend)
        np.testing.assert_array_equal(r.reachable, ~r.singular)
    np.testing.assert_array_equal(numpy_local(d.params(), q)["singular"][clear], expected[clear])


# ---------------------------------------------------------------------------------------------- domain
@pytest.mark.parametrize("z", [-0.3, 0.0, -1e-9])
@pytest.mark.parametrize("backend", ["compiled", "casadi"])
def test_pose_at_or_below_base_is_refused(z, backend):
    with pytest.raises(PoseOutsideDomainError, match="z > 0") as exc:
        hexa_sym.local_indices(paper.table2_point(60), [[0, 0, 0.3, 0, 0, 0], [0, 0, z, 0, 0, 0]],
                               backend=backend)
    assert isinstance(exc.value, InvalidPoseError) and isinstance(exc.value, ValueError)
    assert "[1]" in str(exc.value)


def test_grid_below_base_is_refused():
    with pytest.raises(PoseOutsideDomainError):
        make_grid("paper", centre=(0.0, 0.0, 0.0))
    with pytest.raises(PoseOutsideDomainError):
        Grid("custom", np.array([[0, 0, -0.3, 0, 0, 0]]), np.array([1.0]))
    assert make_grid("paper").n == 27                       # the workspace itself is valid


def test_cli_pose_below_base_exits_2_with_one_line(capsys):
    from hexa_sym.cli import main
    rc = main(["evaluate", "--design", "r_B=0.1912,r_P=0.1498,theta_P=119.9891,l1=0.25,l2=0.4162",
               "--pose", "0,0,-0.3,0,0,0"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "z > 0" in err and len(err.splitlines()) == 1
