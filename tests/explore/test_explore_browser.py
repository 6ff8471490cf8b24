"""The explorer in headless Chromium: built from a small real run, clicked, read back and checked against
the package's own functions (global_indices, constraint_values, local_indices, joint_positions, pymoo's
picks). Fails on any JavaScript console error and on any request that leaves the machine."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import hexa_sym as hx
from browser import chromium

# every test needs the module's run and page and a headless Chromium (~8 s before the first click): the
# fast lane keeps the explorer's tests without a browser (tests/explore/test_explore.py)
pytestmark = pytest.mark.slow

TOL = 1e-12


def _front(run_dir):
    with open(run_dir / "front.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], float)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """(browser, run dir, html path): one nsga2 run of 200 evaluations, its explorer, one browser session."""
    from hexa_sym.explore import write_explorer
    from hexa_sym.optim.runs.runner import optimize
    d = tmp_path_factory.mktemp("explore")
    run = d / "run"
    optimize("nsga2", budget=200, seed=0, out=run)
    html = write_explorer(run, d / "explorer.html")
    with chromium() as b:
        b.open(html)
        b.driver.set_script_timeout(30)
        from selenium.webdriver.support.ui import WebDriverWait
        WebDriverWait(b.driver, 60).until(lambda drv: drv.execute_script(
            "return !!(window.hexaExplorer && window.hexaExplorer.ready)"))
        yield b, run, html
        assert b.console_errors() == []


def _js(b, script, *args):
    return b.driver.execute_script(script, *args)


def _panel(b) -> dict:
    """Every number cell of the design panel: data-key -> (shown text, embedded value)."""
    cells = _js(b, "return Array.from(document.querySelectorAll('#panel td[data-key]'))"
                   ".map(td => [td.dataset.key, td.textContent, td.dataset.value]);")
    return {k: (float(t), float(v)) for k, t, v in cells}


def _selected(b) -> int:
    return _js(b, "return window.hexaExplorer.state.selected;")


def test_page_is_self_contained(page):
    b, _, html = page
    assert html.stat().st_size < 15e6
    assert b.external(b.requests()) == []


def test_mjcf_download_is_the_export(page):
    """The page's MJCF of a design is hexa_sym.mjcf's text for it, character for character."""
    from hexa_sym.mjcf import mjcf_text
    b, _, html = page
    X = np.array(_js(b, "return window.hexaExplorer.data.designs.X;"), float)
    for i in (0, len(X) - 1):
        text = b.driver.execute_async_script(
            "const done = arguments[arguments.length - 1]; window.hexaExplorer.mjcfOf(arguments[0]).then(done);", i)
        assert text == mjcf_text(hx.Design.from_array(X[i]))
    assert b.console_errors() == []
    text = html.read_text(encoding="utf-8")
    assert "<script src=" not in text and "<link " not in text     # every script and style is inline


def test_click_a_point_opens_its_design(page):
    """A real mouse click on a front point; the panel's numbers are global_indices/constraint_values'."""
    from selenium.webdriver.common.action_chains import ActionChains
    b, run, _ = page
    header, rows = _front(run)
    k = len(rows) // 2
    # the pixel of point k of the first trace, from plotly's own axes
    x, y = _js(b, """const gd = document.getElementById('front'), fl = gd._fullLayout;
        const t = gd.data[0], i = t.customdata.indexOf(arguments[0]);
        return [fl.xaxis._offset + fl.xaxis.l2p(t.x[i]), fl.yaxis._offset + fl.yaxis.l2p(t.y[i])];""",
               _js(b, "return document.getElementById('front').data[0].customdata[arguments[0]];", k))
    el = b.driver.find_element("id", "front")
    w, h = el.size["width"], el.size["height"]
    ActionChains(b.driver).move_to_element_with_offset(el, int(x - w / 2), int(y - h / 2)).pause(0.3).click().perform()
    _js(b, "return 0;")
    i = _selected(b)
    assert i is not None, "the click did not select a design"
    cells = _panel(b)
    names = [v.name for v in hx.robots.get_robot("hexa").model().variables]
    X = np.array([cells[n][1] for n in names])
    assert any(np.array_equal(X, r[:5]) for r in rows), "the panel shows a design of the front"
    gi = hx.global_indices(X[None, :], "paper")
    cv = hx.constraint_values(X[None, :], "paper", mode="paper")
    for key, want in (("eta_J", gi.eta_J[0]), ("eta_M", gi.eta_M[0]), ("min_inv_kJ", gi.min_inv_kJ[0]),
                      ("min_inv_kM", gi.min_inv_kM[0])):
        shown, value = cells[key]
        assert abs(shown - want) <= TOL and abs(value - want) <= TOL, key
    for j, name in enumerate(cv.names):
        shown, value = cells["g:" + name]
        assert abs(shown - cv.G[0, j]) <= TOL and abs(value - cv.G[0, j]) <= TOL, name
    # the optimiser's own record of the design agrees (an independent path: pymoo's evaluation in the run)
    with open(run / "front_constraints.csv", newline="") as fh:
        G_run = np.array(list(csv.reader(fh))[1:], float)
    r = next(j for j, row in enumerate(rows) if np.array_equal(X, row[:5]))
    assert np.allclose(G_run[r], cv.G[0], rtol=0, atol=TOL)
    binding = _js(b, "return document.querySelector('#cons tr.binding td').textContent;")
    assert binding == cv.names[int(np.argmax(cv.G[0]))]


def test_maps_and_drawing_match_the_model(page):
    b, _, _ = page
    i = 0
    _js(b, "window.hexaExplorer.select(arguments[0]);", i)
    data = _js(b, "const d = window.hexaExplorer.data; return [d.designs.X[arguments[0]], d.map_poses, "
                  "d.designs.map_inv_kJ[arguments[0]], d.designs.map_inv_kM[arguments[0]], d.poses];", i)
    X, map_poses, mJ, mM, poses = (np.array(v, float) for v in data)
    li = hx.local_indices(X, map_poses)
    assert np.allclose(mJ, li.inv_kJ, rtol=0, atol=TOL) and np.allclose(mM, li.inv_kM, rtol=0, atol=TOL)
    model = hx.robots.get_robot("hexa").model()
    want = model.joint_positions(model.params(X[None, :])[0], poses)          # (N, legs, k, 3)
    for k in (0, 13, len(poses) - 1):
        got = np.array(_js(b, "return window.hexaExplorer.points(arguments[0], arguments[1]);", poses[k].tolist(), i))
        assert np.allclose(got.reshape(-1, 3), want[k].reshape(-1, 3), rtol=0, atol=TOL)
    # the pose slider redraws at the chosen pose and quotes the local indices there
    _js(b, "const s = document.getElementById('pose'); s.value = '13'; s.dispatchEvent(new Event('input'));")
    info = _js(b, "return document.getElementById('pose-info').textContent;")
    k = int(np.flatnonzero((map_poses == poses[13]).all(axis=1))[0])
    assert info.startswith("pose 14/") and repr(float(li.inv_kJ[k])) in info


def test_picks_equal_pymoo(page):
    from pymoo.mcdm.high_tradeoff import HighTradeoffPoints
    from pymoo.mcdm.pseudo_weights import PseudoWeights
    b, run, _ = page
    header, rows = _front(run)
    F = rows[:, [header.index("eta_J"), header.index("eta_M")]]
    Xpage = np.array(_js(b, "return window.hexaExplorer.data.designs.X;"), float)

    def row_of(i):
        return next(j for j, r in enumerate(rows) if np.array_equal(r[:5], Xpage[i]))

    _js(b, "document.getElementById('pick-knee').click();")
    knee = row_of(_selected(b))
    high = HighTradeoffPoints().do(-F)
    if high is not None:
        assert knee in set(np.atleast_1d(high).tolist())
    for c in (0, 30, 50, 85, 100):
        _js(b, "const s = document.getElementById('pw-0'); s.value = String(arguments[0]); "
               "s.dispatchEvent(new Event('input'));", c)
        assert row_of(_selected(b)) == int(PseudoWeights(np.array([c / 100, 1 - c / 100])).do(-F)), c
    for x in np.quantile(F[:, 0], [0.0, 0.4, 0.9]):
        i = _js(b, "return window.hexaExplorer.pickEps(arguments[0]);", float(x))
        ok = F[:, 0] >= x
        assert F[row_of(i), 1] == F[ok, 1].max()


def test_brush_compare_and_download(page):
    b, run, _ = page
    header, rows = _front(run)
    lo = float(np.median(rows[:, header.index("eta_J")]))
    # brush the η_J axis (the dimension after the design variables) as a drag would
    _js(b, "Plotly.restyle('parcoords', {'dimensions[5].constraintrange': [[arguments[0], 1]]});", lo)
    sel = _js(b, "return document.getElementById('front').data[0].selectedpoints;")
    Xpage = np.array(_js(b, "return window.hexaExplorer.data.designs.X;"), float)
    cd = _js(b, "return document.getElementById('front').data[0].customdata;")
    objs = np.array(_js(b, "return window.hexaExplorer.data.designs.objectives;"), float)
    assert sorted(sel) == [j for j, i in enumerate(cd) if objs[i, 0] >= lo]
    _js(b, "Plotly.restyle('parcoords', {'dimensions[5].constraintrange': null});")
    for i in (0, 1, 2):
        _js(b, "window.hexaExplorer.select(arguments[0]); document.getElementById('add-compare').click();", i)
    n_cols = _js(b, "return document.querySelectorAll('#compare-table tr:first-child th').length;")
    assert n_cols == 1 + 3
    doc = _js(b, "return JSON.stringify(window.hexaExplorer.designJSON(1));")
    d = json.loads(doc)
    assert [d["design"][n] for n in header[:5]] == Xpage[1].tolist()
    cv = hx.constraint_values(Xpage[1][None, :], "paper")
    assert [d["constraints"][n] for n in cv.names] == cv.G[0].tolist()
    assert b.external(b.requests()) == []


def test_downloads_raise_no_error(page):
    b, _, _ = page
    _js(b, "window.hexaExplorer.select(0); document.getElementById('download-json').click(); "
           "document.getElementById('download-mjcf').click();")
    b.driver.execute_async_script("setTimeout(arguments[arguments.length - 1], 500);")
    assert b.console_errors() == []
    assert b.external(b.requests()) == []


def test_every_robot_drawing_in_the_browser(page, tmp_path):
    """robotPoints generated from every registered robot's leg_points agrees with joint_positions."""
    from hexa_sym.explore.sx_js import js_function
    from hexa_sym.robots import ROBOTS
    b, _, _ = page
    rng = np.random.default_rng(5)
    funcs = "".join(js_function(e.model().points_function(), f"pts_{k}") for k, e in enumerate(ROBOTS.values()))
    f = tmp_path / "robots.html"
    f.write_text(f"<!DOCTYPE html><html><body><script>{funcs}</script></body></html>")
    b.open(f)
    for k, e in enumerate(ROBOTS.values()):
        model = e.model()
        p = model.params(e.design.parse(e.example).as_array()[None, :])[0]
        q = np.column_stack([rng.uniform(-0.05, 0.05, (4, 3)), np.zeros((4, 3)) if model.translational
                             else np.radians(rng.uniform(-10, 10, (4, 3)))])
        q[:, :3] += np.asarray(model.workspace_centre)              # the robot's own task cube
        want = model.joint_positions(p, q)
        assert np.isfinite(want).all()
        for j in range(len(q)):
            got = np.array(_js(b, f"return Array.from(pts_{k}(arguments[0], arguments[1]));", q[j].tolist(), p.tolist()))
            assert np.allclose(got.reshape(-1, 3), want[j].reshape(-1, 3), rtol=0, atol=TOL), e.name
    assert b.console_errors() == [] and b.external(b.requests()) == []


def test_three_objective_page(page, tmp_path):
    """A front with a third objective column: a 3-D view and three pairwise views, without errors."""
    from hexa_sym.explore import write_explorer
    b, run, _ = page
    header, rows = _front(run)
    f = tmp_path / "front3.csv"
    with open(f, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header + ["compactness"])
        for r in rows:
            w.writerow([repr(float(v)) for v in r] + [repr(float(-r[4]))])
    html = write_explorer(f, tmp_path / "three.html", problem="hexa-paper", mjcf=False)
    b.open(html)
    from selenium.webdriver.support.ui import WebDriverWait
    WebDriverWait(b.driver, 60).until(lambda drv: drv.execute_script(
        "return !!(window.hexaExplorer && window.hexaExplorer.ready)"))
    assert _js(b, "return document.querySelectorAll('#front > div.js-plotly-plot').length;") == 4
    assert _js(b, "return document.querySelector('#front > div').data[0].type;") == "scatter3d"
    _js(b, "const s = document.getElementById('pw-1'); s.value = '5'; s.dispatchEvent(new Event('input'));")
    i = _selected(b)
    from pymoo.mcdm.pseudo_weights import PseudoWeights
    F = np.column_stack([rows[:, 5], rows[:, 6], -rows[:, 4]])
    w0 = _js(b, "return Number(document.getElementById('pw-0').value);") / 20
    want = int(PseudoWeights(np.array([w0, 0.25, 1 - w0 - 0.25])).do(-F))
    X = np.array(_js(b, "return window.hexaExplorer.data.designs.X[arguments[0]];", i), float)
    assert np.array_equal(X, rows[want, :5])
    assert b.console_errors() == [] and b.external(b.requests()) == []


def test_six_d_page_with_an_unreaching_design(page, tmp_path):
    """gough-stewart-6d with a design that misses part of the task: NaN objectives show as nan, the pose
    slider runs over every pose of the 6-D grid, and nothing raises in the page."""
    from hexa_sym.explore import write_explorer
    from hexa_sym.robots import get_robot
    b, _, _ = page
    e = get_robot("gough-stewart")
    x = e.design.parse(e.example).as_array()
    gi = hx.global_indices(x[None, :], "hexa-6d", robot="gough-stewart")
    assert not np.isfinite(gi.eta_J[0])
    f = tmp_path / "front.csv"
    f.write_text(",".join([v.name for v in e.model().variables] + ["eta_J", "eta_M"]) + "\n"
                 + ",".join(repr(float(v)) for v in x) + ",0.0,0.0\n")
    html = write_explorer(f, tmp_path / "six.html", problem="gough-stewart-6d", mjcf=False)
    b.open(html)
    from selenium.webdriver.support.ui import WebDriverWait
    WebDriverWait(b.driver, 60).until(lambda drv: drv.execute_script(
        "return !!(window.hexaExplorer && window.hexaExplorer.ready)"))
    _js(b, "window.hexaExplorer.select(0); const s = document.getElementById('pose'); "
           "s.value = s.max; s.dispatchEvent(new Event('input'));")
    assert _panel(b)["eta_J"][0] != _panel(b)["eta_J"][0]            # nan
    marked = _js(b, "return document.getElementById('front').data.find(t => t.name.startsWith('infeasible')).customdata;")
    assert list(marked) == [0]                                        # it misses part of the task: g > 0
    n = len(hx.make_grid("hexa-6d").poses)
    assert _js(b, "return document.getElementById('pose-info').textContent;").startswith(f"pose {n}/{n}:")
    assert b.console_errors() == [] and b.external(b.requests()) == []
