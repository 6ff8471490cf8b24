"""Smoke test of the paper study (hexa_sym.study / ``hexa figures``) in a configuration smaller than --quick."""
from __future__ import annotations

import csv
import json
import struct

import numpy as np
import pytest

from hexa_sym.cli import main
from hexa_sym.errors import InvalidOptionError
from hexa_sym.robots.hexa.paper import TABLE2
from hexa_sym.study import FIGURES, QUICK, run_paper_study

# quick mode, shrunk further so the test takes well under a minute
TINY = dict(budget=4600, realistic_budget=2400, eps_levels=2, realistic_eps_levels=2, map_n=11,
            refine_nodes=(2, 3, 5), refine_cells=(1, 2, 4), reference_grid="gauss:6")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_study")
    summary = run_paper_study(out, quick=True, seed=0, n_threads=2, **TINY)
    return out, summary


def _png_size(path):
    with open(path, "rb") as fh:
        head = fh.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


@pytest.mark.slow
def test_every_file_is_written(study):
    out, s = study
    expected = [f"{stem}.{ext}" for stem in FIGURES for ext in ("png", "pdf")]
    expected += ["table2.csv", "table2.md", "summary.json", "front_moba.csv", "front_eps_ipopt.csv",
                 "front_moba_realistic.csv", "front_eps_ipopt_realistic.csv", "table2_reevaluated.csv"]
    for name in expected:
        p = out / name
        assert p.is_file() and p.stat().st_size > 0, name
    assert sorted(s["files"]) == sorted(expected)
    assert all(stem.startswith(f"fig{n:02d}_") for stem, n in zip(FIGURES, range(6, 16)))
    # column width: 3.5 in at 200 dpi (bbox "tight" trims or pads a little)
    for stem in FIGURES:
        w, h = _png_size(out / f"{stem}.png")
        assert 560 <= w <= 780, (stem, w)
        assert h < 700, (stem, h)


@pytest.mark.slow
def test_front_csvs_hold_what_the_model_says(study):
    """The front CSVs are the plotted fronts: re-evaluating their designs gives their eta columns."""
    import hexa_sym
    out, s = study
    for stem, key, mode in (("front_moba", "front", "paper"), ("front_eps_ipopt", "eps_front", "paper"),
                            ("front_moba_realistic", None, "realistic")):
        with open(out / f"{stem}.csv", newline="") as fh:
            rows = list(csv.reader(fh))
        assert rows[0] == ["r_B", "r_P", "theta_P_deg", "l1", "l2", "eta_J", "eta_M"]
        A = np.array(rows[1:], float)
        assert len(A) > 0 and np.all(np.diff(A[:, 6]) <= 0)              # decreasing eta_M, as plotted
        g = hexa_sym.global_indices(A[:, :5], grid="paper", backend="casadi")
        np.testing.assert_allclose(np.column_stack([g.eta_J, g.eta_M]), A[:, 5:], rtol=1e-9)
        if key is not None:
            assert len(A) == s[key]["n_points"]
            np.testing.assert_allclose(A[0, 5:], [s[key]["first"]["eta_J"], s[key]["first"]["eta_M"]])
    with open(out / "table2_reevaluated.csv", newline="") as fh:
        t = list(csv.DictReader(fh))
    assert [int(r["point"]) for r in t] == TABLE2[:, 0].astype(int).tolist()
    np.testing.assert_array_equal([float(r["eta_J_printed"]) for r in t], TABLE2[:, 1])
    g = hexa_sym.global_indices(np.array([[float(r[c]) for c in ("r_B", "r_P", "theta_P_deg", "l1", "l2")]
                                          for r in t]), grid="paper", backend="casadi")
    np.testing.assert_allclose([float(r["eta_M"]) for r in t], g.eta_M, rtol=1e-9)


@pytest.mark.slow
def test_table2_reevaluation(study):
    out, s = study
    t = s["table2"]
    eJ, eM = np.array(t["eta_J"]), np.array(t["eta_M"])
    devJ = np.abs(eJ / TABLE2[:, 1] - 1)
    devM = np.abs(eM / TABLE2[:, 2] - 1)
    assert devJ[0] <= 0.002                      # row 1: 0.15 % low
    assert np.all(devJ[1:] <= 0.0002)            # rows 2-9: within 0.02 %
    assert np.all(devM <= 0.01)                  # all rows within 1 %
    # the printed trend: +0.5 % at point 1 to -0.8 % at point 120
    assert t["dev_M_pct"][0] > 0 > t["dev_M_pct"][-1]

    with open(out / "table2.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    paper = [r for r in rows if r["table"] == "paper_reevaluated"]
    ours = [r for r in rows if r["table"] == "our_front"]
    assert [int(r["point"]) for r in paper] == TABLE2[:, 0].astype(int).tolist()
    np.testing.assert_allclose([float(r["eta_J"]) for r in paper], eJ, rtol=1e-5)
    np.testing.assert_allclose([float(r["eta_J_printed"]) for r in paper], TABLE2[:, 1])
    assert 1 <= len(ours) <= 9 and int(ours[0]["point"]) == 1
    # our front is numbered like the paper's: decreasing eta_M
    em = [float(r["eta_M"]) for r in ours]
    assert em == sorted(em, reverse=True)
    md = (out / "table2.md").read_text(encoding="utf-8")
    assert "| 60 | 0.1912 | 0.1498 | 119.9891 |" in md


@pytest.mark.slow
def test_summary_and_claims(study):
    out, s = study
    on_disk = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert on_disk["mode"] == "quick" and on_disk["config"]["budget"] == TINY["budget"]
    assert on_disk["front"]["n_points"] >= 1 and on_disk["front"]["n_evals"] <= TINY["budget"]
    claims = {c["id"]: c for c in on_disk["claims"]}
    for c in claims.values():
        assert set(c) >= {"stated", "measured", "holds", "criterion"} and isinstance(c["holds"], bool)
    # the claims that do not depend on the optimiser's budget
    for cid in ("table2-eta_J", "table2-eta_M", "fig12-centre-max", "fig12-means", "fig12-min",
                "fig13-centre-max", "fig13-means", "fig12-13-nonsingular", "theta120-coincident"):
        assert claims[cid]["holds"], claims[cid]
    # planes of the maps for Table 2 point 60: 1/k_J means rise, 1/k_M means fall with height
    mJ = [p["mean"] for p in on_disk["maps"]["inv_kJ"]["planes"]]
    mM = [p["mean"] for p in on_disk["maps"]["inv_kM"]["planes"]]
    assert mJ[0] < mJ[1] < mJ[2] and mM[0] > mM[1] > mM[2]
    # the paper's 3^3-node average lies below the converged integral (docs/robots/hexa.md#quadrature)
    g = on_disk["grid_refinement"]
    j3 = g["nodes"]["n"].index(3)
    assert all(a < b for a, b in zip(g["nodes"]["eta_J"][j3], g["reference"]["eta_J"]))
    # realistic mode keeps the platform joints apart: theta_P well below 120 degrees
    real = on_disk["realistic"]
    if real["eps"]["n_points"]:
        assert real["eps"]["theta_P_range"][1] < 115.0


def test_bad_override_is_an_error(tmp_path):
    with pytest.raises(InvalidOptionError, match="unknown study option"):
        run_paper_study(tmp_path, quick=True, budjet=10)
    with pytest.raises(InvalidOptionError, match="map_n"):
        run_paper_study(tmp_path, quick=True, map_n=10)
    assert QUICK.budget < 100_000


def test_cli_user_errors(tmp_path, capsys):
    f = tmp_path / "a_file"
    f.write_text("x")
    assert main(["figures", "--out", str(f), "--quick"]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert main(["figures", "--out", str(tmp_path / "o"), "--threads", "0"]) == 2
    assert "positive integer" in capsys.readouterr().err
