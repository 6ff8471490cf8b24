"""optimize() / compare() / `hexa optimize|compare`: determinism, budgets, run directories, kill-and-resume."""
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hexa_sym.cli import main
from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER
from hexa_sym.errors import InvalidOptionError
from hexa_sym.optim import compare, load_run, optimize
from hexa_sym.optim.runs import loop, runner
from hexa_sym.optim.runs.rundir import load_checkpoint
from hexa_sym.optim.runs.runner import FRONT_COLUMNS, HISTORY_COLUMNS, RunDirError, hypervolume
from hexa_sym.problems.hexa_problem import HexaProblem


def _pick_backend() -> str:
    """The default backend when it works here, else CasADi's VM (the compiled evaluator may be missing)."""
    try:
        HexaProblem(backend="compiled")
        return "compiled"
    except Exception:  # noqa: BLE001 - any failure to build it means: test with the VM
        return "casadi"


BACKEND = _pick_backend()
SMALL_MOBA = dict(n=30, m=10, nsp=5)          # 30 evaluations, then 10*5 + 20 = 70 per iteration
SMALL_NSGA = dict(pop_size=20)
SMALL_EPS = dict(n_levels=2, n_starts=8)
REPO = Path(__file__).resolve().parents[2]


def _check_front(res):
    assert res.X.shape[1] == 5 and res.F.shape == (len(res.X), 2) and len(res.X) > 0
    assert np.all(res.F > 0)                                   # positive eta, maximised
    assert np.all(res.X >= BOUNDS_LOWER - 1e-12) and np.all(res.X <= BOUNDS_UPPER + 1e-12)
    assert res.G is not None and np.all(res.G <= 0)            # feasible
    F = res.F
    for i in range(len(F)):                                    # mutually non-dominated and distinct
        others = np.delete(F, i, axis=0)
        assert not np.any(np.all(others >= F[i], axis=1))
    assert np.all(np.diff(F[:, 1]) <= 0)                       # sorted by decreasing eta_M
    # F is what the model says about X
    F2, _, _ = HexaProblem(backend="casadi").evaluate_designs(res.X)
    np.testing.assert_allclose(-F2, F, rtol=1e-9, atol=1e-12)


# ------------------------------------------------------------------------------ determinism and budgets
def test_moba_seeded_determinism_and_budget():
    a = optimize("moba-paper", budget=600, seed=1, backend=BACKEND, **SMALL_MOBA)
    b = optimize("moba-paper", budget=600, seed=1, backend=BACKEND, **SMALL_MOBA)
    c = optimize("moba-paper", budget=600, seed=2, backend=BACKEND, **SMALL_MOBA)
    assert np.array_equal(a.X, b.X) and np.array_equal(a.F, b.F)
    assert not (a.F.shape == c.F.shape and np.array_equal(a.F, c.F))
    assert a.n_evals == 600                                    # exactly the budget: 30 + 8*70, then 10 more
    assert [h["n_evals"] for h in a.history] == [30 + 70 * k for k in range(9)] + [600]
    assert a.algo == "moba-paper" and a.seed == 1 and a.wall_time > 0
    assert set(HISTORY_COLUMNS) <= set(a.history[0])
    assert a.history[-1]["hypervolume"] == pytest.approx(hypervolume(a.F))
    assert a.history[-1]["best_eta_J"] == a.F[:, 0].max()
    _check_front(a)


def test_moba_defaults_are_table1():
    from hexa_sym.optim.algorithms.moba import MOBA
    alg, _ = loop.make_run_algorithm("moba-paper", runner.resolve_options("moba-paper", {}), 0, 20000)
    assert isinstance(alg, MOBA) and (alg.n, alg.m, alg.nsp) == (150, 70, 30)
    assert alg.ngh == [0.02, 0.02, 2.0, 0.02, 0.02]


def test_nsga2_seeded_determinism_and_budget():
    a = optimize("nsga2", budget=410, seed=3, backend=BACKEND, **SMALL_NSGA)
    b = optimize("nsga2", budget=410, seed=3, backend=BACKEND, **SMALL_NSGA)
    c = optimize("nsga2", budget=410, seed=4, backend=BACKEND, **SMALL_NSGA)
    assert np.array_equal(a.X, b.X) and np.array_equal(a.F, b.F)
    assert not (a.F.shape == c.F.shape and np.array_equal(a.F, c.F))
    assert a.n_evals == 410                                     # 20 + 19*20, then half a generation
    _check_front(a)
    p = optimize("nsga2", budget=410, seed=3, backend=BACKEND, front="population", **SMALL_NSGA)
    assert len(p.F) <= 20 and hypervolume(p.F) <= hypervolume(a.F)   # archive ⊇ final population
    _check_front(p)


def test_eps_ipopt_deterministic():
    a = optimize("eps-ipopt", budget=500, backend=BACKEND, **SMALL_EPS)
    b = optimize("eps-ipopt", budget=500, seed=7, backend=BACKEND, **SMALL_EPS)
    assert np.array_equal(a.X, b.X) and np.array_equal(a.F, b.F) and a.n_evals == b.n_evals
    assert a.algo == "eps-ipopt" and a.seed is None and a.n_evals > 0
    assert a.n_evals == a.info["n_fun_evals"] + a.info["n_jac_evals"] + a.info["n_exact_evals"]
    assert a.history[-1]["n_evals"] == a.n_evals
    _check_front(a)


def test_bad_options_are_errors():
    with pytest.raises(InvalidOptionError, match="foo"):
        optimize("moba", budget=100, foo=1)
    with pytest.raises(InvalidOptionError, match="pop_size"):
        optimize("moba", budget=100, pop_size=10)
    with pytest.raises(InvalidOptionError, match="n_nondominated"):
        optimize("nsga2", budget=100, n_nondominated=10)
    with pytest.raises(InvalidOptionError, match="algo"):
        optimize("pso", budget=100)
    with pytest.raises(InvalidOptionError, match="budget"):
        optimize("moba", budget=29, backend=BACKEND, **SMALL_MOBA)          # below the first generation
    with pytest.raises(InvalidOptionError, match="budget"):
        optimize("moba", budget=0)
    assert main(["optimize", "--algo", "nsga2", "--budget", "100", "-o", "bogus=3", "--quiet"]) == 2
    assert main(["optimize", "--budget", "100"]) == 2                      # no --algo and no --resume


def test_n_nondominated_stops_moba():
    r = optimize("moba", budget=5000, seed=0, backend=BACKEND, n_nondominated=3, **SMALL_MOBA)
    assert len(r.F) >= 3 and r.n_evals < 5000 - 70 and r.info["stop_reason"] == "n_nondominated"


# ------------------------------------------------------------------------------ run directories
def _read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_run_dir_files_and_resume_rules(tmp_path):
    d = tmp_path / "run"
    r = optimize("moba-paper", budget=300, seed=4, out=d, backend=BACKEND, **SMALL_MOBA)
    for name in ("manifest.json", "front.csv", "front_constraints.csv", "history.csv", "checkpoint.pkl",
                 "summary.json"):
        assert (d / name).is_file(), name
    assert not list(d.glob(".*.tmp"))
    man = json.loads((d / "manifest.json").read_text())
    assert man["algo"] == "moba-paper" and man["budget"] == 300 and man["seed"] == 4 and man["grid"] == "paper"
    assert man["mode"] == "paper" and man["options"]["n"] == 30 and man["options"]["nsp"] == 5
    assert man["options"]["ngh"] == [0.02, 0.02, 2.0, 0.02, 0.02]
    assert {"hexa_sym", "casadi", "numpy", "pymoo", "moocore"} <= set(man["versions"])
    assert man["python"] and man["platform"] and man["started"]
    head, rows = _read_csv(d / "front.csv")
    assert tuple(head) == FRONT_COLUMNS
    np.testing.assert_array_equal(np.array(rows, float), np.hstack([r.X, r.F]))   # exact doubles
    head, rows = _read_csv(d / "history.csv")
    assert tuple(head) == HISTORY_COLUMNS and len(rows) == len(r.history) == r.info["n_gen"]
    assert [int(x[1]) for x in rows] == [h["n_evals"] for h in r.history]
    ck = load_checkpoint(d)
    assert ck["done"] and np.array_equal(ck["result"].F, r.F)
    assert json.loads((d / "summary.json").read_text())["n_evals"] == r.n_evals

    # a finished run is returned as stored; load_run reads it too
    again = optimize(resume=d)
    assert np.array_equal(again.F, r.F) and again.wall_time == r.wall_time
    assert np.array_equal(load_run(d).X, r.X)
    # mismatching settings are errors naming the setting; matching ones are fine
    with pytest.raises(RunDirError, match="algo"):
        optimize("nsga2", resume=d)
    with pytest.raises(RunDirError, match="budget"):
        optimize("moba-paper", 400, resume=d)
    with pytest.raises(RunDirError, match="option n="):
        optimize(resume=d, n=31)
    with pytest.raises(RunDirError, match="seed"):
        optimize(resume=d, seed=5)
    assert np.array_equal(optimize("moba-paper", 300, 4, resume=d, n=30, grid="paper").F, r.F)
    with pytest.raises(RunDirError, match="already holds a run"):
        optimize("moba-paper", budget=300, out=d, backend=BACKEND, **SMALL_MOBA)
    with pytest.raises(RunDirError, match="not a run directory"):
        optimize(resume=tmp_path / "nothing")
    assert main(["optimize", "--resume", str(d), "--algo", "eps-ipopt", "--quiet"]) == 2


def test_nsga2_resume_after_crash_is_bitwise_identical(tmp_path, monkeypatch):
    """Crash right after the 6th checkpoint (in-process), resume, compare with an uninterrupted run."""
    kw = dict(budget=300, seed=11, backend=BACKEND, **SMALL_NSGA)
    full = optimize("nsga2", out=tmp_path / "full", **kw)
    real = loop.save_checkpoint
    calls = {"n": 0}

    def crashing(run_dir, state):
        real(run_dir, state)
        calls["n"] += 1
        if calls["n"] == 6:
            raise KeyboardInterrupt

    monkeypatch.setattr(loop, "save_checkpoint", crashing)
    with pytest.raises(KeyboardInterrupt):
        optimize("nsga2", out=tmp_path / "cut", **kw)
    monkeypatch.setattr(loop, "save_checkpoint", real)
    assert not (tmp_path / "cut" / "front.csv").exists()
    res = optimize(resume=tmp_path / "cut")
    assert np.array_equal(res.X, full.X) and np.array_equal(res.F, full.F) and res.n_evals == full.n_evals
    assert (tmp_path / "cut" / "front.csv").read_bytes() == (tmp_path / "full" / "front.csv").read_bytes()
    assert [h["n_evals"] for h in res.history] == [h["n_evals"] for h in full.history]


def _history_rows(path: Path) -> int:
    try:
        return max(0, len(path.read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


@pytest.mark.slow
def test_kill_subprocess_and_resume(tmp_path):
    """kill -9 a running `hexa optimize` after >= 2 generations; --resume gives the identical front."""
    cut, full = tmp_path / "cut", tmp_path / "full"
    args = ["--algo", "moba", "--budget", "4000", "--seed", "5", "--quiet", "--backend", BACKEND,
            "-o", "n=30", "-o", "m=10", "-o", "nsp=5"]
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, "-m", "hexa_sym.cli", "optimize"]
    proc = subprocess.Popen(cmd + args + ["--out", str(cut)], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        t0 = time.monotonic()
        while _history_rows(cut / "history.csv") < 2:
            assert proc.poll() is None, f"run ended early: {proc.stderr.read().decode()[-2000:]}"
            assert time.monotonic() - t0 < 60, "no progress within 60 s"
            time.sleep(0.005)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert not (cut / "front.csv").exists(), "the run finished before it could be killed"
    ck = load_checkpoint(cut)
    n_done = len(ck["history"])
    assert not ck["done"] and n_done >= 1
    out = subprocess.run(cmd + ["--resume", str(cut), "--quiet"], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "front" in out.stdout and "evaluations" in out.stdout
    ref = optimize("moba", budget=4000, seed=5, out=full, backend=BACKEND, **SMALL_MOBA)
    assert (cut / "front.csv").read_bytes() == (full / "front.csv").read_bytes()
    res = load_run(cut)
    assert np.array_equal(res.F, ref.F) and res.n_evals == ref.n_evals == 4000          # exactly the budget
    assert [h["n_evals"] for h in res.history] == [h["n_evals"] for h in ref.history]
    assert len(json.loads((cut / "manifest.json").read_text())["resumed"]) == 1


# ------------------------------------------------------------------------------ compare
@pytest.mark.slow
def test_tiny_compare_writes_everything_and_resumes(tmp_path, capsys, monkeypatch):
    import importlib
    compare_mod = importlib.import_module("hexa_sym.optim.benchmark.compare")
    monkeypatch.setattr(compare_mod, "load_reference_front", lambda *a, **k: None)   # the union fallback
    opts = {"moba": SMALL_MOBA, "nsga2": SMALL_NSGA}
    out = tmp_path / "cmp"
    c = compare(budget=300, seeds=[0, 1], algos=["moba", "nsga2"], out=out, backend=BACKEND, options=opts)
    for name in ("compare.csv", "summary.csv", "rank_tests.csv", "compare.md", "fronts.png", "anytime.png",
                 "reference_front.csv"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    head, rows = _read_csv(out / "compare.csv")
    assert len(rows) == 4 and {r[0] for r in rows} == {"moba", "nsga2"}
    rec = [dict(zip(head, r)) for r in rows]
    for r in rec:
        assert 0 <= float(r["hv_subset_rel"]) <= float(r["hv_rel"]) <= 1 + 1e-12 and float(r["igd_plus"]) >= 0
        assert int(r["n_evals"]) == 300
    md = (out / "compare.md").read_text()
    assert "Table 2" in md and "MOBA" in md and "NSGA-II" in md and "IGD+" in md and "FALLBACK" in md
    assert c.table2["feasible"].all() and c.table2["hv"] > 0
    assert c.fallback and np.array_equal(c.reference_front, c.union)
    assert c.reference_hv >= max(r["hv"] for r in c.rows)
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        "moba-seed0", "moba-seed1", "nsga2-seed0", "nsga2-seed1"]
    # re-running (here through the CLI) skips the finished runs: same numbers, checkpoints untouched
    mtimes = {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*/checkpoint.pkl")}
    argv = ["compare", "--budget", "300", "--seeds", "0,1", "--out", str(out), "--backend", BACKEND,
            "--quiet", "--no-plots", "-o", "moba.n=30", "-o", "moba.m=10", "-o", "moba.nsp=5",
            "-o", "nsga2.pop_size=20", "--algos", "moba,nsga2"]
    assert main(argv) == 0
    assert "Table 2" in capsys.readouterr().out
    assert mtimes == {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*/checkpoint.pkl")}
    _, rows2 = _read_csv(out / "compare.csv")
    assert rows2 == rows
    # a different budget on the same folder is refused instead of mixing runs
    assert main(argv[:2] + ["400"] + argv[3:]) == 2
