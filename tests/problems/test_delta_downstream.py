"""The Delta robot downstream of the contract: its task grid, the problem ``delta``, the optimisers
(moba, nsga2, eps-ipopt), the reference front and the CLI (``hexa evaluate`` / ``hexa codegen``)."""
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import hexa_sym as hx
from hexa_sym.cli import main
from hexa_sym.problems import get
from hexa_sym.robots import DELTA, get_robot

from oracles import delta_numpy as tw

EXAMPLE = get_robot("delta").example


def test_task_grid_is_the_paper_cube_mirrored_below_the_base():
    g, paper = hx.make_grid(DELTA.task_grid), hx.make_grid("paper")
    assert g.name == "paper@z=-0.3" and g.side == -1 and hx.make_grid(g.name).name == g.name
    np.testing.assert_allclose(g.poses[:, :2], paper.poses[:, :2])
    np.testing.assert_allclose(np.sort(g.poses[:, 2]), np.sort(-paper.poses[:, 2]), atol=1e-15)
    np.testing.assert_array_equal(g.weights, paper.weights)
    assert hx.make_grid("gauss:2@x=0.01,z=-0.3").name == "gauss:2@x=0.01,z=-0.3"
    with pytest.raises(hx.InvalidOptionError, match="paper@z=-0.3"):
        hx.make_grid("paper@w=1")
    with pytest.raises(hx.PoseOutsideDomainError):           # a cube across the base plane
        hx.make_grid("paper@z=0.02")


def test_global_indices_match_the_numpy_twin_on_the_task_grid():
    d = hx.Delta.parse(EXAMPLE)
    g = hx.make_grid("cells:3@z=-0.3")
    r = hx.global_indices(d, grid=g)
    t = tw.local(d.params(), g.poses[:, :3])
    np.testing.assert_allclose(r.eta_J[0], t["inv_kJ"] @ g.weights, rtol=1e-11)
    np.testing.assert_allclose(r.eta_M[0], t["inv_kM"] @ g.weights, rtol=1e-11)
    np.testing.assert_allclose(r.min_inv_kM[0], t["inv_kM"].min(), rtol=1e-11)


def test_problem_delta_is_feasible_at_the_example_and_penalises_bad_designs():
    p = get("delta")
    assert p.robot == "delta" and p.grid.name == "paper@z=-0.3" and p.var_names == ("r_B", "r_P", "l_A", "l_B")
    X = np.array([hx.Delta.parse(EXAMPLE).as_array(), [0.2, 0.1, 0.05, 0.1], [-0.1, 0.1, 0.3, 0.45],
                  [np.nan, 0.1, 0.3, 0.45]])
    F, G, _ = p.evaluate_designs(X)
    assert (G[0] <= 0).all() and (F[0] < 0).all()
    assert (G[1:].max(axis=1) > 0).all() and np.isfinite(F).all() and np.isfinite(G).all()
    assert (F[1:] == 0).all()


@pytest.mark.parametrize("algo", ["moba", "nsga2"])
def test_optimize_delta(algo):
    res = hx.optimize(algo, problem="delta", budget=600, seed=2)
    assert res.n_evals <= 600 and res.X.shape[1] == 4 and len(res.X) >= 1
    F, G, _ = get("delta").evaluate_designs(res.X)
    assert (G <= 0).all()
    np.testing.assert_allclose(-F, res.F, rtol=1e-12)


def test_eps_ipopt_on_delta_keeps_the_budget_and_returns_feasible_designs():
    res = hx.optimize("eps-ipopt", problem="delta", budget=400, n_starts=16, n_extreme_starts=1,
                      lex_weights=(), n_levels=3)
    assert res.n_evals <= 400 and res.X.shape[1] == 4 and len(res.X) >= 1
    _, G, _ = get("delta").evaluate_designs(res.X)
    assert (G <= 1e-6).all()


def test_reference_front_of_delta():
    res = hx.reference_front("delta", cache=False, workers=1, n_levels=2, sweep="eta_M", n_starts=8,
                             n_extreme_starts=1, lex_weights=(1e-4,), smoothing=(1e-3,))
    assert res.X.shape[1] == 4 and len(res.X) >= 2
    F, G, _ = get("delta").evaluate_designs(res.X)
    assert (G <= 0).all()
    np.testing.assert_array_equal(-F, res.F)


def test_cli_evaluate_delta(capsys):
    assert main(["evaluate", "--robot", "delta", "--design", EXAMPLE]) == 0
    out = capsys.readouterr().out
    assert "grid    paper@z=-0.3" in out and "frac_reachable     1.000000" in out
    assert main(["evaluate", "--robot", "delta", "--design", EXAMPLE, "--pose", "0,0,-0.3,0,0,0"]) == 0
    assert "yes" in capsys.readouterr().out
    assert main(["evaluate", "--robot", "delta", "--design", EXAMPLE, "--pose", "0,0,-0.3,5,0,0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hexa: error:") and "only translates" in err and err.count("\n") == 1
    assert main(["evaluate", "--robot", "delta", "--design", "r_B=0.2,r_P=0.1,l_A=0.3"]) == 2
    assert "missing Delta design parameter(s): l_B" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.skipif(shutil.which(os.environ.get("CC", "cc")) is None or shutil.which("make") is None,
                    reason="needs a C compiler and make")
def test_delta_bundle_builds_and_matches_the_numpy_twin(tmp_path):
    out = tmp_path / "bundle"
    r = subprocess.run([sys.executable, "-m", "hexa_sym.cli", "codegen", "--robot", "delta", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "#define ROBOT_NDOF 3" in (out / "robot_sizes.h").read_text()
    subprocess.run(["make", "-s", "-C", str(out)], check=True, capture_output=True)
    printed = subprocess.run([str(out / "example")], check=True, capture_output=True, text=True).stdout
    vals = dict(line.split() for line in printed.strip().splitlines())
    p = hx.Delta.parse(EXAMPLE).params()
    loc = tw.local(p, np.array([[0.0, 0.0, -0.3]]))
    g = hx.make_grid(DELTA.task_grid)
    glo = tw.local(p, g.poses[:, :3])
    assert float(vals["inv_kJ"]) == pytest.approx(loc["inv_kJ"][0], rel=1e-10)
    assert float(vals["inv_kM"]) == pytest.approx(loc["inv_kM"][0], rel=1e-10)
    assert float(vals["eta_J"]) == pytest.approx(glo["inv_kJ"] @ g.weights, rel=1e-10)
    assert float(vals["eta_M"]) == pytest.approx(glo["inv_kM"] @ g.weights, rel=1e-10)
