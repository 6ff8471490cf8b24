"""Checkpoints every CHECKPOINT_SECONDS, not every generation: far fewer writes, the same front, a resume
from the last one to the uninterrupted front, and a clear error for a bad HEXA_SYM_CHECKPOINT_SECONDS."""
import numpy as np
import pytest

from hexa_sym.errors import InvalidOptionError
from hexa_sym.optim import optimize
from hexa_sym.optim.runs import loop

from test_runner import BACKEND, SMALL_MOBA


def _counted(monkeypatch, crash_at=None):
    real, calls = loop.save_checkpoint, []

    def counting(run_dir, state):
        calls.append(len(state.get("history", [])))
        if crash_at is not None and len(calls) == crash_at:
            raise KeyboardInterrupt
        real(run_dir, state)
    monkeypatch.setattr(loop, "save_checkpoint", counting)
    return calls


def test_default_interval_saves_far_fewer_checkpoints_and_the_same_front(monkeypatch, tmp_path):
    ref = optimize("moba", budget=1500, seed=3, grid=2, backend=BACKEND, **SMALL_MOBA)
    monkeypatch.delenv("HEXA_SYM_CHECKPOINT_SECONDS")
    assert loop.checkpoint_interval() == loop.CHECKPOINT_SECONDS
    monkeypatch.setattr(loop, "CHECKPOINT_SECONDS", 3600.0)     # no time-based save in this short run
    calls = _counted(monkeypatch)
    res = optimize("moba", budget=1500, seed=3, grid=2, backend=BACKEND, out=tmp_path / "run", **SMALL_MOBA)
    n_gen = len(res.history)
    assert n_gen > 10 and calls == [n_gen]        # only the finished loop's state (then the runner's own)
    assert np.array_equal(res.F, ref.F) and np.array_equal(res.X, ref.X)


def test_a_run_killed_after_its_last_checkpoint_resumes_to_the_same_front(monkeypatch, tmp_path):
    ref = optimize("moba", budget=1500, seed=4, grid=2, backend=BACKEND, **SMALL_MOBA)
    monkeypatch.setenv("HEXA_SYM_CHECKPOINT_SECONDS", "0")
    calls = _counted(monkeypatch, crash_at=6)            # killed at its 6th checkpoint of the loop
    with pytest.raises(KeyboardInterrupt):
        optimize("moba", budget=1500, seed=4, grid=2, backend=BACKEND, out=tmp_path / "run", **SMALL_MOBA)
    assert len(calls) == 6
    monkeypatch.setattr(loop, "save_checkpoint", loop.save_checkpoint)
    res = optimize(resume=tmp_path / "run")
    assert np.array_equal(res.F, ref.F) and np.array_equal(res.X, ref.X) and res.n_evals == ref.n_evals


@pytest.mark.parametrize("text", ["-1", "soon", "nan", "inf"])
def test_a_bad_interval_is_a_clear_error(monkeypatch, text):
    monkeypatch.setenv("HEXA_SYM_CHECKPOINT_SECONDS", text)
    with pytest.raises(InvalidOptionError, match="HEXA_SYM_CHECKPOINT_SECONDS must be a number of seconds"):
        loop.checkpoint_interval()
