"""Ctrl-C (SIGINT) stops a command running IPOPT within 2 s: exit status 2, one error line, no output files.

A KeyboardInterrupt raised inside a CasADi callback does not stop IPOPT (CasADi catches it as an evaluation
error), so these tests send a real SIGINT to a real ``hexa`` process while its ε-constraint solves run, to
the whole process group as a terminal's Ctrl-C does (the forked sweep workers get it too), and to the main
process alone.
"""
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from hexa_sym.compiled.cache import cache_dir

REPO = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
HEXA = [sys.executable, "-m", "hexa_sym.cli"]
#: Logged (-v) once the start designs are screened, right before the first IPOPT solve.
SOLVING = "start designs screened"


def _interrupt(args, group: bool, after: float = 1.0):
    """Start ``hexa args -v``, wait until the solves run (+ ``after`` s), send SIGINT; (status, s, stderr)."""
    proc = subprocess.Popen([*HEXA, *args, "-v"], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    try:
        t0 = time.monotonic()
        while not any(SOLVING in ln for ln in lines):
            assert proc.poll() is None, "".join(lines)
            assert time.monotonic() - t0 < 120, "".join(lines)
            time.sleep(0.02)
        time.sleep(after)
        assert proc.poll() is None, "finished before the interrupt: " + "".join(lines)
        t_sig = time.monotonic()
        if group:
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        dt = time.monotonic() - t_sig
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    reader.join(timeout=5)
    return proc.returncode, dt, "".join(lines)


def _check_one_line(status, dt, err):
    assert status == 2, err
    assert dt < 2.0, f"took {dt:.2f} s to stop"
    problems = [ln for ln in err.splitlines() if not ln.startswith("hexa [")]      # not the -v progress lines
    assert len(problems) == 1, err
    assert problems[0].startswith("hexa: error: interrupted; "), err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err


@pytest.mark.parametrize("group", [True, False], ids=["ctrl-c", "kill-int"])
def test_ctrl_c_stops_hexa_reference(tmp_path, group):
    out = tmp_path / "ref"
    ref_dir = cache_dir() / "reference"
    before = {p: p.stat().st_mtime_ns for p in ref_dir.glob("hexa-paper-*")} if ref_dir.is_dir() else {}
    status, dt, err = _interrupt(["reference", "--problem", "hexa-paper", "--refresh", "--out", str(out)], group)
    _check_one_line(status, dt, err)
    assert not out.exists() or not any(out.iterdir())            # no front.csv, no reference.json
    after = {p: p.stat().st_mtime_ns for p in ref_dir.glob("*hexa-paper-*")} if ref_dir.is_dir() else {}
    assert after == before                                       # no new, replaced or temporary cache entry


@pytest.mark.slow
def test_ctrl_c_stops_hexa_reference_on_a_local_dask_cluster(tmp_path):
    """The sweeps run as Dask tasks in worker processes of a local cluster: they are killed, not awaited."""
    out = tmp_path / "ref"
    status, dt, err = _interrupt(["reference", "--problem", "hexa-paper", "--no-cache", "--workers", "2", "--out",
                                  str(out)], group=True, after=4.0)
    _check_one_line(status, dt, err)
    assert not any(out.iterdir())


@pytest.mark.parametrize("command", ["optimize", "compare"])
def test_ctrl_c_stops_optimize_and_compare_in_ipopt(tmp_path, command):
    out = tmp_path / "out"
    args = (["optimize", "--algo", "eps-ipopt", "--out", str(out)] if command == "optimize" else
            ["compare", "--budget", "2000", "--seeds", "1", "--algos", "eps-ipopt,moba", "--no-plots", "--out",
             str(out)])
    status, dt, err = _interrupt(args, group=True)
    _check_one_line(status, dt, err)
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    run = "" if command == "optimize" else "runs/eps-ipopt/"
    assert files == [run + "lock", run + "manifest.json"], files    # no front, summary or table of half a run


def test_solving_defers_sigint_to_the_end_of_the_solve():
    """Inside a solve SIGINT only sets the flag (what the callbacks read); it is raised when the solve ends,
    and a program's own handler gets it; outside a solve the handler is the one before."""
    from hexa_sym.optim.eps_ipopt import interrupt
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        with interrupt.solving():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            assert interrupt.requested()               # not raised inside: the callbacks see the flag
    assert not interrupt.requested() and signal.getsignal(signal.SIGINT) is before
    got = []
    old = signal.signal(signal.SIGINT, lambda s, f: got.append(s))
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupt.solving():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
                raise RuntimeError("the solver failed on the skipped evaluations")
        assert got == [signal.SIGINT]
        with interrupt.solving():
            pass                                       # no signal: nothing raised
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        with interrupt.solving():                      # an ignoring process keeps ignoring
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        assert not interrupt.requested()
    finally:
        signal.signal(signal.SIGINT, old)
