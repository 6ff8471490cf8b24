"""The CLI's one error path: every expected failure is one line on stderr and exit status 2; bugs status 1."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import hexa_sym
from hexa_sym import cli
from hexa_sym.cli import main

REPO = Path(__file__).resolve().parents[2]
P60 = "r_B=0.1912,r_P=0.1498,theta_P=119.9891,l1=0.25,l2=0.4162"
ENV = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
HEXA = [sys.executable, "-m", "hexa_sym.cli"]


def _one_error_line(capsys, *words) -> str:
    out = capsys.readouterr()
    err = out.err.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    assert err.startswith("hexa: error: ") and "; " in err, err      # what is wrong; what to do
    for w in words:
        assert w in err, (w, err)
    return err


def test_version(capsys):
    assert main(["--version"]) == 0
    assert hexa_sym.__version__ in capsys.readouterr().out
    p = subprocess.run([*HEXA, "--version"], capture_output=True, text=True, env=ENV)
    assert p.returncode == 0 and p.stdout.strip() == f"hexa (hexa_sym) {hexa_sym.__version__}"


@pytest.mark.parametrize("argv, words", [
    ([], ["required"]),
    (["bogus"], ["invalid choice"]),
    (["evaluate"], ["--design"]),
    (["optimize", "--algo", "nsga2", "--threads", "0"], ["--threads", "positive"]),
    (["optimize", "--algo", "nsga2", "--threads", "-2"], ["--threads", "-2"]),
    (["optimize", "--algo", "nsga2", "--threads", "two"], ["--threads", "'two'"]),
    (["compare", "--out", "x", "--threads", "0"], ["--threads"]),
    (["figures", "--out", "x", "--threads", "0"], ["--threads"]),
    (["figures", "--out", "x", "--seed", "-1"], ["--seed"]),
    (["optimize", "--algo", "nsga2", "--budget", "0"], ["--budget"]),
    (["optimize", "--algo", "moba", "--budget", "100", "-o", "n=abc"], ["option n", "integer", "'abc'"]),
    (["optimize", "--algo", "moba", "-o", "n=1.5"], ["option n", "integer"]),
    (["optimize", "--algo", "moba", "-o", "abandon=3"], ["abandon", "true or false"]),
    (["optimize", "--algo", "nsga2", "-o", "pop_size=0"], ["pop_size", ">= 2", "0"]),
    (["optimize", "--algo", "nsga2", "-o", "pop_size=-5"], ["pop_size"]),
    (["optimize", "--algo", "nsga2", "-o", "front=best"], ["front", "'archive'"]),
    (["optimize", "--algo", "nsga2", "-o", "pop_size=3", "-o", "pop_size=4"], ["pop_size", "twice"]),
    (["optimize", "--algo", "nsga2", "-o", "pop_size"], ["KEY=VALUE"]),
    (["optimize", "--algo", "nsga2", "-o", "bogus=3"], ["bogus", "accepted: "]),
    (["optimize", "--algo", "moba-paper", "-o", "m=200"], ["m", "must not exceed n"]),
    (["optimize", "--algo", "eps-ipopt", "-o", "n_levels=0"], ["n_levels"]),
    (["optimize", "--algo", "moba", "-o", "n=NaN"], ["finite"]),
    (["compare", "--out", "x", "-o", "nsga2.pop_size=1"], ["pop_size"]),
    (["compare", "--out", "x", "-o", "moba.n=3", "-o", "moba.n=4"], ["moba.n", "twice"]),
    (["compare", "--out", "x", "--seeds", "5-2"], ["--seeds"]),
    (["compare", "--out", "x", "--seeds", "1,1"], ["twice"]),
    (["evaluate", "--design", P60 + ",r_B=0.2"], ["r_B", "twice"]),
    (["evaluate", "--design", P60.replace("theta_P=", "theta_P_deg=") + ",theta_P=100"], ["twice"]),
    (["evaluate", "--design", P60 + ",r_Q=1"], ["r_Q", "r_B, r_P, theta_P, l1, l2"]),
    (["evaluate", "--design", P60.replace("r_B=0.1912", "r_B=nan")], ["r_B", "finite"]),
    (["evaluate", "--design", P60.replace("r_B=0.1912", "r_B=inf")], ["r_B"]),
    (["evaluate", "--design", P60 + ",density=-1"], ["density", "kg/m³"]),
    (["optimize", "--resume", "no/such/run"], ["not a run directory"]),
    (["optimize", "--algo", "nsga2", "--trust"], ["--resume"]),
    # Dask options: refused before anything connects or starts
    (["optimize", "--algo", "moba", "--budget", "100", "--scheduler", "bogus"], ["'bogus'", "tcp://HOST:PORT"]),
    (["optimize", "--algo", "moba", "--budget", "100", "--scheduler", "http://127.0.0.1:1"], ["'http'"]),
    (["optimize", "--algo", "moba", "--budget", "100", "--scheduler", "tcp://localhost"], ["missing port"]),
    (["optimize", "--algo", "moba", "--budget", "100", "--scheduler", "inproc://x"], ["inproc"]),
    (["reference", "--out", "x", "--scheduler", "bogus"], ["not a Dask address"]),
    (["optimize", "--algo", "moba", "--budget", "100", "--workers", "100000"], ["100000", "per CPU core"]),
    (["compare", "--out", "x", "--workers", "100000"], ["100000", "at most"]),
])
def test_bad_input_is_one_line_status_2(argv, words, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    _one_error_line(capsys, *words)


@pytest.mark.parametrize("cmd", [
    ["codegen"], ["figures", "--quick"], ["optimize", "--algo", "nsga2", "--budget", "100"],
    ["compare", "--budget", "100", "--seeds", "1"], ["reference", "--problem", "hexa-paper", "--levels", "2"]])
@pytest.mark.parametrize("where", ["file", "below_file", "read_only", "not_creatable"])
def test_unusable_out_is_one_line_status_2(cmd, where, tmp_path, capsys, monkeypatch):
    f = tmp_path / "afile"
    f.write_text("not a folder")
    if where == "file":
        out = f
    elif where == "below_file":
        out = f / "sub" / "dir"
    elif where == "read_only":
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        out = ro / "out"
        if os.access(ro, os.W_OK):           # root ignores permissions: simulate what a user would see
            real = Path.mkdir

            def mkdir(self, *a, **k):
                if str(self).startswith(str(ro)):
                    raise PermissionError(13, "Permission denied", str(self))
                return real(self, *a, **k)
            monkeypatch.setattr(Path, "mkdir", mkdir)
    else:
        out = Path("/proc/hexa_sym_no_such/out")        # cannot be created by anyone
    t0 = time.perf_counter()
    assert main([*cmd, "--out", str(out)]) == 2
    assert time.perf_counter() - t0 < 5, "the path must be refused before any work"
    _one_error_line(capsys, "--out", str(out))


def test_unexpected_exception_is_a_bug_status_1(monkeypatch, capsys):
    def boom(args):
        raise ZeroDivisionError("division by zero")
    monkeypatch.setattr(cli, "cmd_table2", boom)
    assert main(["table2"]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "bug" in err and "-v" in err and "ZeroDivisionError" in err
    assert main(["-v", "table2"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "ZeroDivisionError" in err and "bug" in err


def test_expected_error_has_no_traceback_even_with_v(capsys):
    assert main(["-v", "evaluate", "--design", "r_B=abc"]) == 2
    _one_error_line(capsys, "non-numeric")


def test_os_error_inside_a_command_is_one_line(monkeypatch, capsys, tmp_path):
    def full(args):
        raise OSError(28, "No space left on device", str(tmp_path / "fig06.png"))
    monkeypatch.setattr(cli, "cmd_table2", full)
    assert main(["table2"]) == 2
    _one_error_line(capsys, "No space left on device", "fig06.png")


def test_keyboard_interrupt_in_process(monkeypatch, capsys):
    def interrupted(args):
        raise KeyboardInterrupt
    monkeypatch.setattr(cli, "cmd_table2", interrupted)
    assert main(["table2"]) == 2
    _one_error_line(capsys, "interrupted", "--resume")


def _history_rows(path: Path) -> int:
    try:
        return max(0, len(path.read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


@pytest.mark.slow
def test_ctrl_c_during_optimize_then_resume(tmp_path):
    run = tmp_path / "run"
    args = ["optimize", "--algo", "moba", "--budget", "4000", "--quiet", "-o", "n=30", "-o", "m=10",
            "-o", "nsp=5", "--out", str(run)]
    proc = subprocess.Popen([*HEXA, *args], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        while _history_rows(run / "history.csv") < 1:
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() - t0 < 60
            time.sleep(0.01)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 2, err
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("hexa: error")]
    assert len(lines) == 1 and "interrupted" in lines[0] and "Traceback" not in err
    p = subprocess.run([*HEXA, "optimize", "--resume", str(run), "--quiet"], env=ENV, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr


@pytest.mark.slow
def test_broken_pipe_is_one_line(tmp_path):
    """`hexa optimize ... | head -1`: the reader has gone before hexa writes."""
    proc = subprocess.Popen([*HEXA, "optimize", "--algo", "nsga2", "--budget", "40", "-o", "pop_size=20"],
                            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()                        # like `head` exiting
    err = proc.stderr.read()
    proc.wait(timeout=120)
    assert proc.returncode == 2, err
    assert "Traceback" not in err and "Exception ignored" not in err
    lines = [ln for ln in err.strip().splitlines() if not ln.startswith("hexa [")]    # not the progress lines
    assert len(lines) == 1 and "pipe" in lines[0] and lines[0].startswith("hexa: error: "), err
    shell = subprocess.run(f"{' '.join(HEXA)} table2 --json | head -c 10; exit ${{PIPESTATUS[0]}}",
                           shell=True, executable="/bin/bash", env=ENV, capture_output=True, text=True)
    assert "Traceback" not in shell.stderr and shell.returncode in (0, 2)


@pytest.mark.slow
def test_progress_lines_without_tty_and_quiet(tmp_path):
    run = tmp_path / "run"
    p = subprocess.run([*HEXA, "optimize", "--algo", "nsga2", "--budget", "40", "-o", "pop_size=20", "--out",
                        str(run)], env=ENV, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "optimise: nsga2 done in" in p.stderr
    q = subprocess.run([*HEXA, "-q", "optimize", "--algo", "nsga2", "--budget", "40", "-o", "pop_size=20"],
                       env=ENV, capture_output=True, text=True, timeout=120)
    assert q.returncode == 0 and q.stderr == "", q.stderr
