import os
import tempfile

import numpy as np
import pytest

# a checkpoint every generation (the default is one every CHECKPOINT_SECONDS): the crash-and-resume tests
# stop runs at chosen generations; tests/optim/test_checkpoint_interval.py checks the default
os.environ.setdefault("HEXA_SYM_CHECKPOINT_SECONDS", "0")
# checkpoints are signed with a per-user key: the tests (and the CLI processes they start) use their own
os.environ.setdefault("HEXA_SYM_KEY_FILE", os.path.join(tempfile.mkdtemp(prefix="hexa_sym_test_key_"),
                                                        "checkpoint.key"))

from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER, Design


def random_designs(rng, n):
    """n random valid designs within the paper's bounds."""
    out = []
    while len(out) < n:
        x = rng.uniform(BOUNDS_LOWER, BOUNDS_UPPER)
        if x[1] * np.sin(np.radians(x[2]) / 2) <= x[0]:
            out.append(Design.from_array(x))
    return out


def random_poses(rng, n, max_rot_deg=10.0):
    """n random poses in the workspace cube with small rotations."""
    q = np.empty((n, 6))
    q[:, 0:2] = rng.uniform(-0.05, 0.05, (n, 2))
    q[:, 2] = rng.uniform(0.25, 0.35, n)
    q[:, 3:] = np.radians(rng.uniform(-max_rot_deg, max_rot_deg, (n, 3)))
    return q


def task_poses(model, rng, n, max_rot_deg=10.0):
    """n random poses in the robot's own task cube (:func:`random_poses` moved to ``model.workspace_centre``),
    rotated unless the robot only translates (``model.translational``: then rx = ry = rz = 0)."""
    q = random_poses(rng, n, max_rot_deg)
    q[:, :3] += np.asarray(model.workspace_centre) - np.array([0.0, 0.0, 0.30])
    if model.translational:
        q[:, 3:] = 0.0
    return q


@pytest.fixture
def rng():
    return np.random.default_rng(20161208)
