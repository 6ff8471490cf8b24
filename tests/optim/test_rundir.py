"""Run directories that cannot be corrupted: lock, validated manifest, signed checkpoints, kill -9 mid-write."""
import json
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import types
from pathlib import Path

import numpy as np
import pytest

from hexa_sym.cli import main
from hexa_sym.errors import CheckpointError, CheckpointKeyError, CheckpointMismatchError, RunDirBusyError, RunDirError
from hexa_sym.optim import load_run, optimize
from hexa_sym.optim.runs import compat, loop, rundir
from hexa_sym.problems.hexa_problem import HexaProblem

REPO = Path(__file__).resolve().parents[2]
SMALL = dict(pop_size=20)


def _backend() -> str:
    try:
        HexaProblem(backend="compiled")
        return "compiled"
    except Exception:  # noqa: BLE001 - no compiler here: test with the VM
        return "casadi"


BACKEND = _backend()


@pytest.fixture
def key(tmp_path, monkeypatch):
    """A fresh per-test signing key (the user's real key is never touched)."""
    k = tmp_path / "cfg" / "checkpoint.key"
    monkeypatch.setenv(rundir.KEY_FILE_ENV, str(k))
    return k


@pytest.fixture
def run(tmp_path, key):
    """A finished small NSGA-II run directory and its result."""
    d = tmp_path / "run"
    res = optimize("nsga2", budget=100, seed=2, out=d, backend=BACKEND, **SMALL)
    return d, res


def _err(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    return err


# ------------------------------------------------------------------------------ atomic writer and key
def test_one_atomic_writer_in_the_package():
    """Every module that writes atomically uses serialize.atomic_write_bytes (no private copies)."""
    pkg = REPO / "hexa_sym"
    defs = [p.relative_to(pkg).as_posix() for p in pkg.rglob("*.py")
            if "def _atomic" in p.read_text() or "def _write_atomic" in p.read_text()]
    assert defs == []
    assert rundir.atomic_write_bytes.__module__ == "hexa_sym.serialize"


def test_key_created_private_and_refused_when_exposed(key):
    k1 = rundir.checkpoint_key()
    assert key.is_file() and (key.stat().st_mode & 0o777) == 0o600 and len(k1) == 32
    assert rundir.checkpoint_key() == k1                      # created once, then reused
    key.chmod(0o644)
    with pytest.raises(CheckpointKeyError, match="chmod 600"):
        rundir.checkpoint_key()
    key.chmod(0o600)
    key.write_bytes(b"short")
    with pytest.raises(CheckpointKeyError, match="damaged"):
        rundir.checkpoint_key()
    key.unlink()
    key.mkdir()
    with pytest.raises(CheckpointKeyError, match="is a folder"):
        rundir.checkpoint_key()


def test_key_file_env_override_and_default(tmp_path, monkeypatch):
    monkeypatch.setenv(rundir.KEY_FILE_ENV, str(tmp_path / "k"))
    assert rundir.key_path() == tmp_path / "k"
    monkeypatch.delenv(rundir.KEY_FILE_ENV)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    assert rundir.key_path() == tmp_path / "xdg" / "hexa_sym" / "checkpoint.key"


# ------------------------------------------------------------------------------ checkpoint checks
def test_signed_checkpoint_round_trip_and_layout(run):
    d, res = run
    raw = (d / rundir.CHECKPOINT).read_bytes()
    assert raw.startswith(rundir.MAGIC)
    assert int.from_bytes(raw[8:12], "big") == rundir.CHECKPOINT_FORMAT
    import hashlib
    import hmac
    payload = raw[rundir._HEADER.size:]
    assert raw[12:44] == hashlib.sha256(payload).digest()               # checksum of the pickle
    expect = hmac.new(rundir.checkpoint_key(), raw[:44], hashlib.sha256).digest()
    assert raw[44:76] == expect                                          # HMAC over magic|version|checksum
    assert np.array_equal(load_run(d).F, res.F)
    assert (d / rundir.CHECKPOINT).stat().st_mode & 0o077 == 0


def _flip(path: Path, offset: int) -> None:
    b = bytearray(path.read_bytes())
    b[offset] ^= 0xFF
    path.write_bytes(bytes(b))


@pytest.mark.parametrize("damage, word", [
    ("truncate", "damaged"), ("garbage", "not a hexa_sym checkpoint"), ("empty", "not a hexa_sym checkpoint"),
    ("payload_bit", "damaged"), ("checksum_bit", "damaged"), ("version", "format version 99"),
])
def test_damaged_checkpoint_refused_before_unpickling(run, damage, word, monkeypatch, capsys):
    d, _ = run
    p = d / rundir.CHECKPOINT
    if damage == "truncate":
        p.write_bytes(p.read_bytes()[:200])
    elif damage == "garbage":
        p.write_bytes(b"garbage\n" * 20)
    elif damage == "empty":
        p.write_bytes(b"")
    elif damage == "payload_bit":
        _flip(p, len(p.read_bytes()) - 5)
    elif damage == "checksum_bit":
        _flip(p, 20)
    else:
        b = bytearray(p.read_bytes())
        b[8:12] = (99).to_bytes(4, "big")
        p.write_bytes(bytes(b))
    with monkeypatch.context() as m:
        m.setattr(pickle, "loads", lambda *a, **k: pytest.fail("unpickled a checkpoint that failed"))
        with pytest.raises(CheckpointError, match=word) as info:
            optimize(resume=d)
    assert str(p) in str(info.value) and "--restart" in str(info.value)
    assert main(["optimize", "--resume", str(d)]) == 2
    err = _err(capsys)
    assert err.startswith("hexa: error: checkpoint") and "--restart" in err


def test_foreign_key_refused_then_trust_or_restart(run, tmp_path, monkeypatch, capsys):
    d, res = run
    monkeypatch.setenv(rundir.KEY_FILE_ENV, str(tmp_path / "colleague" / "checkpoint.key"))
    with monkeypatch.context() as m:
        m.setattr(pickle, "loads", lambda *a, **k: pytest.fail("unpickled an unverified checkpoint"))
        with pytest.raises(CheckpointError, match="not signed with your key"):
            optimize(resume=d)
        assert main(["optimize", "--resume", str(d), "--quiet"]) == 2
    err = _err(capsys)
    assert "--restart" in err and "--trust" in err
    with pytest.raises(CheckpointError, match="not signed with your key"):
        load_run(d)
    assert np.array_equal(load_run(d, trust=True).F, res.F)
    assert np.array_equal(optimize(resume=d, trust=True).F, res.F)           # loads the stored result
    again = optimize(resume=d, restart=True)                                 # recomputed from the manifest
    assert np.array_equal(again.F, res.F) and again.n_evals == res.n_evals
    assert np.array_equal(optimize(resume=d).F, res.F)                      # now signed with this key


def _set_writer_version(d, version: str) -> None:
    """Record ``version`` as the hexa_sym that wrote run directory ``d`` (its manifest's versions)."""
    man = json.loads((d / rundir.MANIFEST).read_text())
    man["versions"]["hexa_sym"] = version
    (d / rundir.MANIFEST).write_text(json.dumps(man))


def test_old_unsigned_checkpoint_names_the_writing_version(run, capsys):
    d, res = run
    state = rundir.load_checkpoint(d)
    (d / rundir.CHECKPOINT).write_bytes(pickle.dumps(state))                  # what hexa_sym 0.1.0 wrote
    _set_writer_version(d, "0.0.9")
    with pytest.raises(CheckpointError, match=r"unsigned checkpoint \(format 1\) written by hexa_sym 0\.0\.9"):
        optimize(resume=d)
    assert main(["optimize", "--resume", str(d)]) == 2
    err = _err(capsys)
    assert "0.0.9" in err and "--restart" in err and "--trust" in err
    assert np.array_equal(optimize(resume=d, trust=True).F, res.F)


@pytest.mark.slow
def test_checkpoint_of_the_0_1_layout_resumes(tmp_path, key, monkeypatch):
    """An interrupted run whose checkpoint names its classes by their 0.1 modules (hexa_sym.problem.HexaProblem,
    ...) loads with the classes of the 0.2 layout and resumes to the uninterrupted run's front."""
    kw = dict(budget=300, seed=3, backend=BACKEND, **SMALL)
    full = optimize("nsga2", out=tmp_path / "full", **kw)
    real = loop.save_checkpoint

    def crashing(run_dir, state):
        real(run_dir, state)
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(loop, "save_checkpoint", crashing)
        with pytest.raises(KeyboardInterrupt):
            optimize("nsga2", out=tmp_path / "cut", **kw)
    d = tmp_path / "cut"
    state = rundir.load_checkpoint(d)
    text = pickle.dumps(state, protocol=0)                   # protocol 0: module names are plain text lines
    for old, new in compat.MOVED_MODULES.items():
        text = text.replace(f"c{new}\n".encode(), f"c{old}\n".encode())
    assert b"chexa_sym.problem\n" in text                   # the old name is really in the file
    with monkeypatch.context() as m:
        m.setattr(rundir.pickle, "dumps", lambda *a, **k: text)
        rundir.save_checkpoint(d, state)
    assert b"hexa_sym.problems.hexa_problem" not in (d / rundir.CHECKPOINT).read_bytes()
    res = optimize(resume=d)
    assert np.array_equal(res.X, full.X) and np.array_equal(res.F, full.F) and res.n_evals == full.n_evals


def test_checkpoint_of_a_moved_module_names_the_writing_version(run, capsys, monkeypatch):
    """A checkpoint pickled with a class whose module this version no longer has (the 0.2.0 layout moved
    modules): a clear error naming the writing version, not a traceback."""
    d, _ = run
    gone = types.ModuleType("hexa_sym_removed_module")

    class Old:
        pass
    Old.__module__, Old.__qualname__ = gone.__name__, "Old"
    gone.Old = Old
    monkeypatch.setitem(sys.modules, gone.__name__, gone)
    state = rundir.load_checkpoint(d)
    rundir.save_checkpoint(d, {**state, "old": Old()})
    monkeypatch.delitem(sys.modules, gone.__name__)
    _set_writer_version(d, "0.1.0")
    with pytest.raises(CheckpointError, match=r"written by hexa_sym 0\.1\.0, whose classes"):
        optimize(resume=d)
    assert main(["optimize", "--resume", str(d)]) == 2
    err = _err(capsys)
    assert "0.1.0" in err and "--restart" in err and len(err.strip().splitlines()) == 1


def test_checkpoint_of_another_run_refused(run, tmp_path):
    d, _ = run
    other = tmp_path / "other"
    optimize("moba", budget=100, out=other, backend=BACKEND, n=30, m=10, nsp=5)
    (d / rundir.CHECKPOINT).write_bytes((other / rundir.CHECKPOINT).read_bytes())   # validly signed, wrong run
    with pytest.raises(CheckpointError, match="another run"):
        optimize(resume=d)


def test_restart_and_trust_rules(run, capsys):
    d, _ = run
    with pytest.raises(ValueError, match="not both"):
        optimize(resume=d, restart=True, trust=True)
    with pytest.raises(ValueError, match="resume"):
        optimize("nsga2", budget=100, restart=True)
    assert main(["optimize", "--algo", "nsga2", "--restart"]) == 2
    assert "--resume" in _err(capsys)


# ------------------------------------------------------------------------------ manifest checks
@pytest.mark.parametrize("edit, word", [
    (lambda t: t[: len(t) // 2], "not valid JSON"),
    (lambda t: "", "not valid JSON"),
    (lambda t: "[1, 2]", "not an object"),
    (lambda t: json.dumps({k: v for k, v in json.loads(t).items() if k != "budget"}), "budget missing"),
    (lambda t: json.dumps({**json.loads(t), "seed": "two"}), "seed is 'two'"),
    (lambda t: json.dumps({**json.loads(t), "budget": True}), "budget is True"),
    (lambda t: json.dumps({**json.loads(t), "algo": "pso"}), "refuses"),
])
def test_broken_manifest_named(run, edit, word, capsys):
    d, _ = run
    m = d / rundir.MANIFEST
    m.write_text(edit(m.read_text()))
    with pytest.raises(CheckpointError, match=word) as info:
        optimize(resume=d)
    assert str(m) in str(info.value)
    assert main(["optimize", "--resume", str(d)]) == 2
    assert str(m) in _err(capsys)


# ------------------------------------------------------------------------------ lock
def test_second_resume_refused_while_locked(run, capsys):
    d, _ = run
    with rundir.run_lock(d):
        assert (d / rundir.LOCK).read_text().strip() == str(os.getpid())
        with pytest.raises(RunDirBusyError, match=str(os.getpid())):
            optimize(resume=d)
        assert main(["optimize", "--resume", str(d)]) == 2
        assert "in use" in _err(capsys)
    assert (d / rundir.LOCK).read_text() == ""                               # released
    optimize(resume=d)


@pytest.mark.slow
def test_lock_held_by_another_process_and_stale_lock(run, tmp_path):
    d, _ = run
    holder = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(f"""
            import sys, time
            from hexa_sym.optim.runs import loop, rundir
            with rundir.run_lock({str(d)!r}):
                print("locked", flush=True)
                time.sleep(60)
        """)], stdout=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")))
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(RunDirBusyError, match=f"pid {holder.pid}"):
            optimize(resume=d)
        holder.send_signal(signal.SIGKILL)                 # dies holding it: the lock file keeps its pid
        holder.wait(timeout=10)
    finally:
        if holder.poll() is None:
            holder.kill()
            holder.wait()
    assert (d / rundir.LOCK).read_text().strip() == str(holder.pid)
    optimize(resume=d)                                     # the stale lock of a dead process is taken over


def test_lock_without_flock_uses_the_pid(run, monkeypatch):
    """On a file system without flock the pid in the lock file decides (live: refused; dead: taken over)."""
    import fcntl
    d, _ = run

    def no_flock(*a, **k):
        raise OSError(37, "No locks available")
    monkeypatch.setattr(fcntl, "flock", no_flock)
    (d / rundir.LOCK).write_text(f"{os.getppid()}\n")             # a live process (our parent)
    with pytest.raises(RunDirBusyError, match=str(os.getppid())):
        optimize(resume=d)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (d / rundir.LOCK).write_text(f"{dead.pid}\n")
    optimize(resume=d)


def test_out_and_resume_paths(tmp_path, key, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    for out in (f, f / "below"):
        assert main(["optimize", "--algo", "nsga2", "--budget", "100", "--out", str(out)]) == 2
        assert "--out" in _err(capsys)
    with pytest.raises(RunDirError, match="not a run directory"):
        optimize(resume=tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunDirError, match="no manifest.json"):
        optimize(resume=tmp_path / "empty")


# ------------------------------------------------------------------------------ kill -9 in a write
_KILLER = textwrap.dedent("""
    import os, signal, sys
    from hexa_sym.optim import optimize
    real, n = os.replace, [0]
    def replace(src, dst):
        if str(dst).endswith("checkpoint.pkl"):
            n[0] += 1
            if n[0] == int(sys.argv[2]):       # the temporary file is complete, the rename not yet done
                os.kill(os.getpid(), signal.SIGKILL)
        return real(src, dst)
    os.replace = replace
    optimize("nsga2", budget=300, seed=7, out=sys.argv[1], backend=sys.argv[3], pop_size=20)
""")


@pytest.mark.slow
def test_kill_9_during_a_checkpoint_write_then_resume(tmp_path, key):
    cut = tmp_path / "cut"
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, "-c", _KILLER, str(cut), "5", BACKEND], env=env, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == -signal.SIGKILL, p.stderr
    assert list(cut.glob(".checkpoint.pkl.*.tmp")), "the kill did not hit a checkpoint write"
    state = rundir.load_checkpoint(cut)                     # the previous checkpoint, intact and verified
    assert not state["done"] and len(state["history"]) == 3
    res = optimize(resume=cut)
    assert not list(cut.glob(".*.tmp"))
    ref = optimize("nsga2", budget=300, seed=7, out=tmp_path / "full", backend=BACKEND, **SMALL)
    assert np.array_equal(res.X, ref.X) and np.array_equal(res.F, ref.F) and res.n_evals == ref.n_evals
    assert (cut / "front.csv").read_bytes() == (tmp_path / "full" / "front.csv").read_bytes()


def test_checkpoint_of_another_seed_refused(run, tmp_path, capsys):
    """The same algorithm and settings but another seed: validly signed, bound to the other manifest."""
    d, res = run
    other = tmp_path / "seed3"
    optimize("nsga2", budget=100, seed=3, out=other, backend=BACKEND, **SMALL)
    (d / rundir.CHECKPOINT).write_bytes((other / rundir.CHECKPOINT).read_bytes())
    with pytest.raises(CheckpointMismatchError, match="belongs to another run") as info:
        optimize(resume=d)
    assert str(d / rundir.CHECKPOINT) in str(info.value) and "--restart" in str(info.value)
    with pytest.raises(CheckpointMismatchError):
        optimize(resume=d, trust=True)                 # trust is about the signature, not the run
    assert main(["optimize", "--resume", str(d), "--quiet"]) == 2
    err = _err(capsys)
    assert err.startswith("hexa: error: checkpoint") and "another run" in err and "--restart" in err
    again = optimize(resume=d, restart=True)
    assert np.array_equal(again.F, res.F)
    assert np.array_equal(optimize(resume=d).F, res.F)      # its own checkpoint again, bound to its manifest


def test_checkpoint_bound_across_resumes_and_legacy_accepted(tmp_path, key, monkeypatch, caplog):
    """A resume appends to the manifest's `resumed` list and still matches; a 0.2 checkpoint (no digest)
    resumes with a warning."""
    kw = dict(budget=300, seed=3, backend=BACKEND, **SMALL)
    full = optimize("nsga2", out=tmp_path / "full", **kw)
    real = loop.save_checkpoint

    def crashing(run_dir, state):
        real(run_dir, state)
        raise KeyboardInterrupt

    for name in ("cut", "legacy"):
        with monkeypatch.context() as m:
            m.setattr(loop, "save_checkpoint", crashing)
            with pytest.raises(KeyboardInterrupt):
                optimize("nsga2", out=tmp_path / name, **kw)
    d = tmp_path / "cut"
    man = json.loads((d / rundir.MANIFEST).read_text())
    man["resumed"] = ["2026-01-01T00:00:00+00:00"]              # an earlier resume: still the same run
    (d / rundir.MANIFEST).write_text(json.dumps(man))
    res = optimize(resume=d)
    assert np.array_equal(res.F, full.F) and res.n_evals == full.n_evals
    d = tmp_path / "legacy"
    state = rundir.load_checkpoint(d)
    payload = pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)          # what 0.2 signed: no digest
    with monkeypatch.context() as m:
        m.setattr(rundir, "_dir_manifest_digest", lambda run_dir: None)
        m.setattr(rundir.pickle, "dumps", lambda *a, **k: payload)
        rundir.save_checkpoint(d, state)
    assert rundir.MANIFEST_DIGEST_KEY.encode() not in (d / rundir.CHECKPOINT).read_bytes()
    with caplog.at_level("WARNING", logger="hexa_sym.optim.runs.rundir"):
        res = optimize(resume=d)
    assert "carries no manifest digest" in caplog.text
    assert np.array_equal(res.F, full.F) and res.n_evals == full.n_evals
