"""Public API and CLI: shapes, names, NaN for what does not exist, and clear errors for bad input."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import hexa_sym
from hexa_sym import Design, InvalidDesignError, InvalidOptionError, InvalidPoseError
from hexa_sym.robots.hexa import paper
from hexa_sym.cli import main

P60 = "r_B=0.1912,r_P=0.1498,theta_P=119.9891,l1=0.25,l2=0.4162"


@pytest.mark.parametrize("kwargs, word", [
    (dict(r_B=-0.2), "r_B"), (dict(r_B=0.0), "r_B"), (dict(r_P=float("nan")), "r_P"),
    (dict(l1=float("inf")), "l1"), (dict(l2=-1), "l2"), (dict(theta_P_deg=0.0), "theta_P"),
    (dict(theta_P_deg=180.0), "theta_P"), (dict(theta_P_deg=-5), "theta_P"),
    (dict(r_B=0.05), "theta_B"), (dict(density=0), "density"), (dict(link_radius=-0.01), "link_radius"),
    (dict(l1="abc"), "l1"),
])
def test_invalid_design_names_the_parameter(kwargs, word):
    base = dict(r_B=0.1912, r_P=0.1498, theta_P_deg=119.9891, l1=0.25, l2=0.4162)
    base.update(kwargs)
    with pytest.raises(InvalidDesignError, match=word) as exc:
        Design(**base)
    assert isinstance(exc.value, ValueError)


def test_design_parse_and_derived():
    d = Design.parse(P60)
    assert d == paper.table2_point(60)
    assert d.theta_B_deg == pytest.approx(2 * math.degrees(math.asin(0.1498 * math.sin(math.radians(119.9891 / 2))
                                                                     / 0.1912)))
    assert d.platform_mass == pytest.approx(2700 * math.pi * 0.1498 ** 2 * 0.01)
    with pytest.raises(InvalidDesignError, match="missing"):
        Design.parse("r_B=0.2,r_P=0.1")
    with pytest.raises(InvalidDesignError, match="unknown"):
        Design.parse(P60 + ",foo=1")
    with pytest.raises(InvalidDesignError, match="5 values"):
        Design.from_array([1, 2, 3])


def test_local_indices_shapes_and_unreachable():
    d = paper.table2_point(60)
    poses = np.array([[0, 0, 0.30, 0, 0, 0], [0.01, 0.02, 0.27, 0.05, 0.0, -0.1], [0, 0, 1.5, 0, 0, 0]])
    r = hexa_sym.local_indices(d, poses, backend="casadi")
    assert r.theta.shape == (3, 6) and r.J.shape == (3, 6, 6) and r.J_d.shape == (3, 6, 6)
    assert r.M.shape == (3, 6, 6) and r.inv_kJ.shape == (3,) and r.inv_kM.shape == (3,)
    assert r.reachable.tolist() == [True, True, False]
    assert np.isnan(r.inv_kJ[2]) and np.isnan(r.inv_kM[2]) and np.isnan(r.theta[2]).all()
    assert np.isfinite(r.inv_kJ[:2]).all() and np.all((0 < r.inv_kJ[:2]) & (r.inv_kJ[:2] <= 1))
    assert r["inv_kJ"] is r.inv_kJ
    # 1/k from the returned matrices by numpy's SVD
    s = np.linalg.svd(r.J_d[:2], compute_uv=False)
    np.testing.assert_allclose(r.inv_kJ[:2], s[:, -1] / s[:, 0], rtol=1e-12)


@pytest.mark.parametrize("poses", [np.zeros((2, 5)), [[0, 0, np.nan, 0, 0, 0]], np.zeros((0, 6)), "x"])
def test_bad_poses(poses):
    with pytest.raises(InvalidPoseError):
        hexa_sym.local_indices(paper.table2_point(60), poses, backend="casadi")


def test_global_indices_inputs_and_invalid_rows():
    X = paper.TABLE2[:3, 3:].copy()
    X = np.vstack([X, [0.05, 0.15, 119, 0.25, 0.4], [np.nan] * 5, [0.2, 0.1, 100, 0.05, 0.05]])
    g = hexa_sym.global_indices(X, backend="casadi")
    for k in ("eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable"):
        assert g[k].shape == (6,)
    assert np.isfinite(g.eta_J[:3]).all()
    assert np.isnan(g.eta_J[3]) and np.isnan(g.eta_J[4]) and g.valid.tolist() == [True] * 3 + [False, False, True]
    # a valid design that cannot reach the workspace: NaN, but the fraction reached is reported
    assert np.isnan(g.eta_J[5]) and g.frac_reachable[5] == 0.0
    one = hexa_sym.global_indices(paper.table2_point(60), backend="casadi")
    lst = hexa_sym.global_indices(paper.table2_designs(), backend="casadi")
    assert one.eta_J[0] == lst.eta_J[4]
    with pytest.raises(InvalidDesignError, match=r"\(n, 5\)"):
        hexa_sym.global_indices(np.zeros((3, 4)), backend="casadi")


@pytest.mark.parametrize("grid", ["bogus", "cells:x", 1, "nodes:1", -3, 1.5, "cells:0"])
def test_bad_grid(grid):
    with pytest.raises(InvalidOptionError):
        hexa_sym.global_indices(paper.table2_point(60), grid=grid, backend="casadi")


def test_bad_options():
    with pytest.raises(InvalidOptionError, match="branch"):
        hexa_sym.local_indices(paper.table2_point(60), [0, 0, .3, 0, 0, 0], branch="sideways")
    with pytest.raises(InvalidOptionError, match="backend"):
        hexa_sym.global_indices(paper.table2_point(60), backend="gpu")


def test_cli_evaluate_global_json(capsys):
    assert main(["evaluate", "--design", P60, "--json", "--backend", "casadi"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["eta_J"] == pytest.approx(0.4493, rel=2e-4)
    assert set(out) >= {"eta_J", "eta_M", "min_inv_kJ", "min_inv_kM", "frac_reachable"}


def test_cli_evaluate_pose_json_nan_is_null(capsys):
    assert main(["evaluate", "--design", P60, "--pose", "0,0,0.3,0,0,0", "--pose", "0,0,2,0,0,0",
                 "--json", "--backend", "casadi"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert np.array(out["J"][0]).shape == (6, 6)
    assert out["reachable"] == [True, False]
    assert out["inv_kJ"][1] is None and out["theta"][1] == [None] * 6


def test_cli_table_output(capsys):
    assert main(["evaluate", "--design", P60, "--grid", "cells:3", "--backend", "casadi"]) == 0
    assert "eta_J" in capsys.readouterr().out


@pytest.mark.parametrize("argv, word", [
    (["evaluate", "--design", "r_B=0.1,r_P=0.15,theta_P=120,l1=0.25,l2=0.4"], "theta_B"),
    (["evaluate", "--design", P60, "--pose", "1,2,3"], "6 comma-separated"),
    (["evaluate", "--design", P60, "--grid", "weird"], "grid"),
    (["evaluate", "--design", "r_B=abc"], "non-numeric"),
])
def test_cli_bad_input_one_line_no_traceback(argv, word):
    p = subprocess.run([sys.executable, "-m", "hexa_sym.cli", *argv], capture_output=True, text=True)
    assert p.returncode == 2
    assert word in p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_top_level_optimize_contract():
    r = hexa_sym.optimize("nsga2", budget=300, seed=3, pop_size=30)
    assert r.X.shape[1] == 5 and r.F.shape[1] == 2 and len(r.X) == len(r.F) > 0
    assert np.all(r.F > 0) and r.n_evals <= 300 and r.wall_time > 0
    # F are the positive indices of X, re-evaluated independently here
    g = hexa_sym.global_indices(r.X, backend="casadi")
    np.testing.assert_allclose(r.F[:, 0], g.eta_J, rtol=1e-10)
    np.testing.assert_allclose(r.F[:, 1], g.eta_M, rtol=1e-10)
    with pytest.raises(ValueError, match="unknown|algo"):
        hexa_sym.optimize("simulated-annealing", budget=100)


def test_design_array_validation_matches_design_class():
    """The vectorised row check of design arrays applies exactly Design's rules."""
    from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER, design_params_array
    X = np.random.default_rng(5).uniform(BOUNDS_LOWER * 0.3, BOUNDS_UPPER * 1.6, (500, 5))
    X[0] = np.nan
    X[1, 2], X[2, 2], X[3, 0], X[4, 3], X[5, 4] = 180.0, 0.0, -0.1, 0.0, np.inf
    P, valid = design_params_array(X)
    for x, p, ok in zip(X, P, valid):
        try:
            ref = Design.from_array(x).params()
        except InvalidDesignError:
            assert not ok and np.isnan(p).all()
        else:
            assert ok
            np.testing.assert_array_equal(p, ref)
    assert 0 < valid.sum() < len(X)
