"""How the run directories beside this file were made, with hexa_sym 0.2.0 (kept for the record: it imports
the 0.2 module paths, so it runs only with that version).

Each run is cut after its fourth checkpoint (a crash right after the file was written), so the run
directory holds a manifest, a history and a checkpoint of a run halfway through its budget. The
checkpoints are signed with ``checkpoint.key`` beside this file (a key made for these test data only).

    HEXA_SYM_KEY_FILE=tests/data/runs_v0.2/checkpoint.key python tests/data/runs_v0.2/make_runs.py
"""
import shutil
from pathlib import Path

from hexa_sym.optim import loop, optimize

HERE = Path(__file__).resolve().parent
#: name -> (optimize keyword arguments, checkpoints written before the cut)
RUNS = {
    "moba": (dict(algo="moba", problem="hexa-paper", budget=240, seed=1, grid=2, n=20, m=6, nsp=4), 4),
    "nsga2": (dict(algo="nsga2", problem="hexa-paper", budget=240, seed=1, grid=2, pop_size=40), 4),
}


def cut_run(name: str) -> None:
    kw, n_checkpoints = RUNS[name]
    out = HERE / name
    shutil.rmtree(out, ignore_errors=True)
    real, count = loop.save_checkpoint, [0]

    def crashing(run_dir, state):
        real(run_dir, state)
        count[0] += 1
        if count[0] == n_checkpoints:
            raise KeyboardInterrupt

    loop.save_checkpoint = crashing
    try:
        optimize(out=out, **kw)
    except KeyboardInterrupt:
        pass
    finally:
        loop.save_checkpoint = real
    (out / "lock").unlink(missing_ok=True)


if __name__ == "__main__":
    for name in RUNS:
        cut_run(name)
