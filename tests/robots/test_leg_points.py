"""Joint positions of the contract (RobotModel.leg_points / joint_positions), proved against independent
paths: the numpy twin's body positions (Hexa), the definition of the joint pattern (Gough–Stewart), the
link lengths, the IK's actuated variables, and the rigidity of the platform."""
import numpy as np
import pytest

from hexa_sym.errors import InvalidDesignError
from hexa_sym.robots import ROBOTS, get_robot
from oracles.hexa_numpy import numpy_body_positions, numpy_ik, rotation_matrix

from conftest import random_designs, random_poses, task_poses
from test_gough_stewart import plain_joints, random_gs


def _theta(model, P, q):
    """The IK's actuated variables from the model's ``full`` function, (N, n_legs)."""
    full = model.functions()["full"].map(len(q))
    return np.asarray(full(q.T, np.repeat(P[:, None], len(q), axis=1))[0]).T


@pytest.mark.parametrize("name", list(ROBOTS))
def test_shape_base_fixed_platform_rigid(name, rng):
    entry = get_robot(name)
    model = entry.model()
    P = entry.design.parse(entry.example).params()
    q = task_poses(model, rng, 25)
    pts = model.joint_positions(P, q)
    assert pts.shape == (25, model.n_legs, model.chain_points, 3)
    # base joints do not move; they lie in the base plane z = 0
    np.testing.assert_allclose(pts[:, :, 0], np.broadcast_to(pts[0, :, 0], pts[:, :, 0].shape), atol=1e-15)
    np.testing.assert_allclose(pts[:, :, 0, 2], 0.0, atol=1e-15)
    # platform joints in the platform frame, R^T (P_i - x), are the same at every pose (a rigid body)
    local = np.stack([(pts[k, :, -1] - q[k, :3]) @ rotation_matrix(*q[k, 3:]) for k in range(len(q))])
    np.testing.assert_allclose(local, np.broadcast_to(local[0], local.shape), atol=1e-14)
    np.testing.assert_allclose(local[..., 2], 0.0, atol=1e-14)


def test_hexa_matches_numpy_twin(rng):
    model = get_robot("hexa").model()
    for d in random_designs(rng, 3):
        P = d.params()
        q = random_poses(rng, 20)
        th = numpy_ik(P, q)
        ok = np.isfinite(th).all(axis=1)
        assert ok.sum() >= 5
        pts = model.joint_positions(P, q[ok])
        for k, (pose, t) in enumerate(zip(q[ok], th[ok])):
            ref = numpy_body_positions(P, pose, t)
            for j, key in enumerate("BUP"):
                np.testing.assert_allclose(pts[k, :, j], ref[key], atol=1e-13)
        # the links keep their lengths: |U - B| = l1, |P - U| = l2
        np.testing.assert_allclose(np.linalg.norm(pts[:, :, 1] - pts[:, :, 0], axis=-1), d.l1, rtol=1e-13)
        np.testing.assert_allclose(np.linalg.norm(pts[:, :, 2] - pts[:, :, 1], axis=-1), d.l2, rtol=1e-12)


def test_hexa_elbow_at_ik_angle(rng):
    """U_i = B_i + l1 (cos θ_i e_i + sin θ_i e_z) with θ from the model's IK (the branch the IK takes)."""
    model = get_robot("hexa").model()
    d = random_designs(rng, 1)[0]
    P = d.params()
    q = random_poses(rng, 30)
    th = _theta(model, P, q)
    ok = np.isfinite(numpy_ik(P, q)).all(axis=1)
    pts = model.joint_positions(P, q[ok])
    arm = pts[:, :, 1] - pts[:, :, 0]
    psi = np.radians([0, 0, 120, 120, -120, -120])
    e = np.stack([np.cos(psi), np.sin(psi), np.zeros(6)], axis=-1)
    expect = d.l1 * (np.cos(th[ok])[..., None] * e + np.sin(th[ok])[..., None] * np.array([0, 0, 1.0]))
    np.testing.assert_allclose(arm, expect, atol=1e-13)


def test_gough_stewart_leg_length_is_ik(rng):
    model = get_robot("gough-stewart").model()
    for d in random_gs(rng, 3):
        P = d.params()
        q = random_poses(rng, 20)
        pts = model.joint_positions(P, q)
        B, p = plain_joints(d)
        np.testing.assert_allclose(pts[:, :, 0], np.broadcast_to(B, (20, 6, 3)), atol=1e-15)
        for k in range(20):
            np.testing.assert_allclose(pts[k, :, 1], q[k, :3] + p @ rotation_matrix(*q[k, 3:]).T, atol=1e-15)
        np.testing.assert_allclose(np.linalg.norm(pts[:, :, 1] - pts[:, :, 0], axis=-1), _theta(model, P, q),
                                   rtol=1e-14)


def test_params_rows_per_pose_and_bad_shape(rng):
    model = get_robot("gough-stewart").model()
    ds = random_gs(rng, 2)
    q = random_poses(rng, 2)
    both = model.joint_positions(np.stack([d.params() for d in ds]), q)
    for k in range(2):
        np.testing.assert_array_equal(both[k], model.joint_positions(ds[k].params(), q[k])[0])
    with pytest.raises(InvalidDesignError, match="parameter rows"):
        model.joint_positions(np.ones((3, model.n_params)), q)
