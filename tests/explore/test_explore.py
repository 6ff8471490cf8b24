"""hexa explore without a browser: sources, every problem of the suite, the picks against pymoo, the CLI's
errors and the size limit."""
from __future__ import annotations

import csv
import json
import re
import subprocess
import sys

import numpy as np
import pytest

import hexa_sym as hx
from hexa_sym.explore import explorer_data, explorer_html, read_source
from hexa_sym.explore.picks import knee_point, nondominated, pseudo_weight_picks, weight_grid
from hexa_sym.explore.sources import Front, Source
from hexa_sym.problems import NAMES, spec
from hexa_sym.robots import get_robot


def _write_front(path, names, X, F, objectives=("eta_J", "eta_M")):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(names) + list(objectives))
        for x, f in zip(X, F):
            w.writerow([repr(float(v)) for v in (*x, *f)])
    return path


def _example(problem: str) -> np.ndarray:
    entry = get_robot(spec(problem).robot)
    return entry.design.parse(entry.example).as_array()


@pytest.mark.parametrize("problem", NAMES)
def test_every_problem_gives_exact_numbers(problem):
    """The embedded numbers are constraint_values' / global_indices' / local_indices' on the problem's grid."""
    s = spec(problem)
    x0 = _example(problem)
    X = np.vstack([x0, x0 * (1 + 1e-3)])
    kw = {"mode": s.mode} if s.mode else {}
    cv = hx.constraint_values(X, s.grid, robot=s.robot, **kw)
    gi = hx.global_indices(X, s.grid, robot=s.robot)
    F = np.column_stack([gi.eta_J, gi.eta_M])
    d = explorer_data(Source(problem, s.grid, ("eta_J", "eta_M"), [Front("t", "run", F, X)]))
    D = d["designs"]
    order = [int(np.flatnonzero((D["X"] == x).all(axis=1))[0]) for x in X]
    assert np.array_equal(D["G"][order], cv.G)
    assert d["meta"]["constraint_names"] == list(cv.names)
    np.testing.assert_array_equal(D["objectives"][order], F)
    np.testing.assert_array_equal(D["min_inv_kJ"][order], gi.min_inv_kJ)
    poses = d["map_poses"]
    assert np.all(poses[:, 3:] == 0) and len(np.unique(poses[:, 2])) >= 2
    li = hx.local_indices(X[0], poses, robot=s.robot)
    np.testing.assert_array_equal(D["map_inv_kJ"][order[0]], li.inv_kJ)
    np.testing.assert_array_equal(D["map_inv_kM"][order[0]], li.inv_kM)
    assert len(d["poses"]) == len(hx.make_grid(s.grid).poses)


def test_page_embeds_data_exactly(tmp_path):
    """The JSON in the page reads back as the same doubles (round-trip repr), NaN as null."""
    s = spec("gough-stewart")
    X = _example("gough-stewart")[None, :]
    gi = hx.global_indices(X, s.grid, robot=s.robot)
    f = _write_front(tmp_path / "front.csv", [v.name for v in get_robot(s.robot).model().variables], X,
                     np.column_stack([gi.eta_J, gi.eta_M]))
    html, data = explorer_html(f, problem="gough-stewart", mjcf=False)
    m = re.search(r'<script type="application/json" id="hexa-data">(.*?)</script>', html, re.S)
    back = json.loads(m.group(1).replace("<\\/", "</"))
    assert back["designs"]["G"] == data["designs"]["G"].tolist()
    assert back["meta"]["robot"] == "gough-stewart" and back["mjcf_z"] is None
    assert "function robotPoints(a0,a1)" in html


def test_sources(tmp_path):
    """A run directory, a compare-like directory and a reference directory, read by their files."""
    names = [v.name for v in get_robot("hexa").model().variables]
    x0 = _example("hexa-paper")
    run = tmp_path / "run"
    run.mkdir()
    _write_front(run / "front.csv", names, [x0], [[0.4, 0.07]])
    (run / "manifest.json").write_text(json.dumps({"format": 1, "algo": "moba", "budget": 10, "seed": 3,
                                                   "grid": "paper", "grid_name": "paper", "mode": "realistic",
                                                   "backend": "compiled", "options": {}}))
    src = read_source(run)
    assert src.problem == "hexa-realistic" and src.fronts[0].label == "MOBA seed 3"
    ref = tmp_path / "ref"
    ref.mkdir()
    _write_front(ref / "front.csv", names, [x0, x0], [[0.4, 0.07], [0.41, 0.06]])
    (ref / "reference.json").write_text(json.dumps({"problem": "hexa-paper", "description": {"grid": "paper"}}))
    src = read_source(ref)
    assert src.problem == "hexa-paper" and src.fronts[0].kind == "reference" and len(src.fronts[0].X) == 2
    with pytest.raises(hx.InvalidOptionError, match="not a run, compare or reference"):
        read_source(tmp_path)
    with pytest.raises(hx.InvalidOptionError, match="holds problem hexa-realistic"):
        read_source(run, problem="hexa-paper")


def test_three_objectives():
    """A third objective column gives three-objective picks (a simplex of pseudo-weights)."""
    x0 = _example("hexa-paper")
    rng = np.random.default_rng(3)
    X = x0 * (1 + 0.01 * rng.uniform(-1, 1, (6, 5)))
    X[:, 2] = np.minimum(X[:, 2], 120.0)
    F = np.column_stack([rng.uniform(0.3, 0.4, 6), rng.uniform(0.05, 0.07, 6), rng.uniform(0, 1, 6)])
    d = explorer_data(Source("hexa-paper", "paper", ("eta_J", "eta_M", "cost"), [Front("t", "run", F, X)]))
    W = d["meta"]["weights"]
    assert W.shape[1] == 3 and np.allclose(W.sum(axis=1), 1) and len(W) == 231
    order = [int(np.flatnonzero((d["designs"]["X"] == x).all(axis=1))[0]) for x in X]
    np.testing.assert_array_equal(d["designs"]["objectives"][order, 2], F[:, 2])     # from the file
    gi = hx.global_indices(X, "paper")
    np.testing.assert_array_equal(d["designs"]["objectives"][order, 0], gi.eta_J)     # recomputed


def test_picks_against_pymoo():
    from pymoo.mcdm.high_tradeoff import HighTradeoffPoints
    from pymoo.mcdm.pseudo_weights import PseudoWeights
    t = np.linspace(0, 1, 41)
    F = np.column_stack([t, 1 - t ** 0.25])       # maximised; a sharp bend near t = 0
    F = F[nondominated(F)]
    knee, high = knee_point(F)
    S = HighTradeoffPoints().do(-F)
    assert sorted(high) == ([] if S is None else sorted(np.atleast_1d(S).tolist()))
    cand = high or list(range(len(F)))
    Fn = (F.max(axis=0) - F) / (F.max(axis=0) - F.min(axis=0))
    assert knee == cand[int(np.argmax(1 - Fn[cand].sum(axis=1)))]
    W = weight_grid(2)
    assert len(W) == 101 and W[0].tolist() == [0.0, 1.0]
    picks = pseudo_weight_picks(F, W)
    assert picks == [int(PseudoWeights(w).do(-F)) for w in W]
    assert picks[-1] == int(np.argmax(F[:, 0])) and picks[0] == int(np.argmax(F[:, 1]))


def test_nondominated():
    rng = np.random.default_rng(0)
    F = rng.uniform(size=(60, 2))
    keep = nondominated(F)
    for i in range(len(F)):
        dominated = np.any(np.all(F >= F[i], axis=1) & np.any(F > F[i], axis=1))
        assert (i in keep) == (not dominated)


@pytest.mark.parametrize("make, words", [
    (lambda d: [str(d / "missing"), "--out", str(d / "x.html")], ["does not exist"]),
    (lambda d: [str(d), "--out", str(d / "x.html")], ["not a run, compare or reference directory"]),
    (lambda d: [str(d / "notes.txt"), "--out", str(d / "x.html")], ["not a front CSV"]),
    (lambda d: [str(d / "bad.csv"), "--out", str(d / "x.html")], ["fit no problem"]),
    (lambda d: [str(d / "bad.csv"), "--out", str(d / "x.txt")], [".html"]),
])
def test_cli_errors(tmp_path, make, words):
    (tmp_path / "notes.txt").write_text("hello")
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    p = subprocess.run([sys.executable, "-m", "hexa_sym.cli", "explore", *make(tmp_path)], capture_output=True,
                       text=True)
    err = p.stderr.strip()
    assert p.returncode == 2 and len(err.splitlines()) == 1 and err.startswith("hexa: error: "), err
    assert "; " in err and all(w in err for w in words), err
    assert not (tmp_path / "x.html").exists()


@pytest.mark.slow
def test_cli_writes_the_page(tmp_path):
    x0 = _example("gough-stewart")
    gi = hx.global_indices(x0[None, :], "paper", robot="gough-stewart")
    f = _write_front(tmp_path / "f.csv", [v.name for v in get_robot("gough-stewart").model().variables], [x0],
                     np.column_stack([gi.eta_J, gi.eta_M]))
    out = tmp_path / "sub" / "page.html"
    p = subprocess.run([sys.executable, "-m", "hexa_sym.cli", "explore", str(f), "--problem", "gough-stewart",
                        "--no-mjcf", "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith(f"wrote {out} (") and out.stat().st_size > 1e6
    assert '"mjcf_z":null' in out.read_text(encoding="utf-8")


@pytest.mark.slow
def test_size_of_a_2000_point_front(tmp_path):
    """A 2,000-point front (every design with its maps and its MJCF) stays under 15 MB."""
    from hexa_sym.explore import write_explorer
    rng = np.random.default_rng(1)
    x0 = _example("hexa-paper")
    lo, hi = get_robot("hexa").model().bounds
    X = np.clip(x0 * (1 + 0.03 * rng.uniform(-1, 1, (2000, 5))), lo, hi)
    gi = hx.global_indices(X, "paper")
    names = [v.name for v in get_robot("hexa").model().variables]
    f = _write_front(tmp_path / "front.csv", names, X, np.column_stack([gi.eta_J, gi.eta_M]))
    out = write_explorer(f, tmp_path / "big.html", problem="hexa-paper")
    html = out.read_text(encoding="utf-8")
    assert html.count('"mjcf_z":"') == 1
    size = out.stat().st_size
    assert size < 15e6, f"{size / 1e6:.1f} MB"


@pytest.mark.parametrize("robot", list(__import__("hexa_sym.robots", fromlist=["ROBOTS"]).ROBOTS))
def test_packed_mjcf_of_every_robot(robot):
    """The packed MJCF unpacks to hexa_sym.mjcf's text; a robot that cannot describe its bodies packs None."""
    import base64
    import zlib

    from hexa_sym.explore.data import MJCF_SEPARATOR, pack_mjcf
    from hexa_sym.mjcf import mjcf_text
    e = get_robot(robot)
    d = e.design.parse(e.example)
    try:
        want = mjcf_text(d)
    except NotImplementedError:
        want = None
    packed = pack_mjcf(mjcf_text, e.design, np.array([d.as_array(), d.as_array()]), np.array([True, False]))
    if want is None:
        assert packed is None
    else:
        texts = zlib.decompress(base64.b64decode(packed)).decode("utf-8").split(MJCF_SEPARATOR)
        assert texts == [want, ""]
