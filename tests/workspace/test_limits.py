"""Grids and orientation rules beyond reason are refused at once, naming the size, the limit and its variable."""
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hexa_sym.errors import GridSizeError, InvalidOptionError
from hexa_sym.robots import get_robot
from hexa_sym.workspace import limits, make_grid
from hexa_sym.workspace.orientation import orientation_count, orientation_set

REPO = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
P60 = "r_B=0.1912,r_P=0.1498,theta_P=119.9891,l1=0.25,l2=0.4162"


@pytest.mark.parametrize("spec, kw, size, env", [
    ("cells:5000", {}, "5000 nodes per axis", limits.MAX_NODES_ENV),
    (201, {}, "201 nodes per axis", limits.MAX_NODES_ENV),
    ("paper", dict(orientations="tilt=10,torsion=15", orientation_rule="gauss:100000"), "100000 nodes",
     limits.MAX_NODES_ENV),
    ("paper|tilt=10,torsion=15|gauss:3,5000000,3", {}, "5000000 nodes", limits.MAX_NODES_ENV),
    # 27 positions x (100 x 200 rings) x 200 torsions = 108,000,000 poses
    ("paper|tilt=10,torsion=15|gauss:100,200,200", {}, "108,000,000 poses", limits.MAX_POSES_ENV),
    # 200³ positions x (2 tilts x 4 azimuths) orientations, no torsion
    ("cells:200", dict(orientations="tilt=10", orientation_rule="gauss:2"), "64,000,000 poses",
     limits.MAX_POSES_ENV),
])
def test_absurd_grids_refused_before_allocating(spec, kw, size, env, monkeypatch):
    calls = []
    monkeypatch.setattr(np, "meshgrid", lambda *a, **k: calls.append(a) or pytest.fail("allocated a grid"))
    monkeypatch.setattr(np.polynomial.legendre, "leggauss", lambda n: pytest.fail(f"built a {n}-node rule"))
    t0 = time.perf_counter()
    with pytest.raises(GridSizeError) as info:
        make_grid(spec, **kw)
    assert time.perf_counter() - t0 < 0.5
    msg = str(info.value)
    assert isinstance(info.value, InvalidOptionError)                      # a ValueError like every bad input
    assert size in msg and "limit of" in msg and env in msg, msg         # the size, the limit, how to raise it
    assert len(msg.splitlines()) == 1 and "; " in msg


def test_the_limits_count_what_the_rules_build():
    """orientation_count (from the counts alone) is the length of the set the rule builds."""
    for o, r in [("tilt=10,torsion=15", "lobatto:3,8,3"), ("tilt=10,torsion=15", "gauss:2"), ("tilt=0,torsion=15",
                 "gauss:3"), ("tilt=20", "lobatto:4"), ("torsion=0", "gauss:2"), ("tilt=30,torsion=90", "gauss:5,7,3")]:
        assert orientation_count(o, r) == len(orientation_set(o, r)[1])
    assert make_grid("hexa-6d").n == 27 * orientation_count("tilt=10,torsion=15", "lobatto:3,8,3") == 1377


def test_limits_raised_and_lowered_by_environment(monkeypatch):
    monkeypatch.setenv(limits.MAX_POSES_ENV, "26")
    with pytest.raises(GridSizeError, match="27 poses, more than the limit of 26"):
        make_grid("paper")
    monkeypatch.setenv(limits.MAX_POSES_ENV, "27")
    assert make_grid("paper").n == 27
    monkeypatch.setenv(limits.MAX_NODES_ENV, "2")
    with pytest.raises(GridSizeError, match="3 nodes per axis, more than the limit of 2"):
        make_grid("gauss:3")
    monkeypatch.setenv(limits.MAX_NODES_ENV, "250")
    monkeypatch.setenv(limits.MAX_POSES_ENV, str(10 ** 8))
    assert limits.max_nodes_per_axis() == 250 and limits.max_poses() == 10 ** 8
    for bad in ("many", "0", "-3"):
        monkeypatch.setenv(limits.MAX_POSES_ENV, bad)
        with pytest.raises(InvalidOptionError, match=limits.MAX_POSES_ENV):
            make_grid("paper")


@pytest.mark.parametrize("argv, words", [
    (["evaluate", "--design", P60, "--grid", "cells:5000"], ["5000 nodes per axis", limits.MAX_NODES_ENV]),
    (["evaluate", "--design", P60, "--grid", "paper|tilt=10,torsion=15|gauss:100000"],
     ["100000 nodes", limits.MAX_NODES_ENV]),
    (["optimize", "--algo", "moba", "--grid", "cells:190|tilt=10|gauss:10"], ["poses", limits.MAX_POSES_ENV]),
    (["evaluate", "--robot", "gough-stewart", "--design", get_robot("gough-stewart").example, "--grid",
      "nodes:1000"], ["1000 nodes", limits.MAX_NODES_ENV]),
])
def test_cli_refuses_absurd_grids_in_one_line(argv, words):
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "hexa_sym.cli", *argv], env=ENV, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2, p.stderr
    err = p.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("hexa: error: ") and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)
    assert time.monotonic() - t0 < 30
