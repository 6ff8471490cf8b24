"""The two sweep directions of an ε-constraint run elsewhere: in two forked processes, or as two Dask tasks.

After the end points (:meth:`~hexa_sym.optim.algorithms.eps_ipopt.sweep.EpsSweep.end_points`), the two sweeps of
``sweep="both"`` are independent. :func:`run_forked` runs each in a forked process, which inherits the
run's state. A Dask task cannot take that state (the NLPs hold CasADi callbacks, which do not pickle), so
:func:`run_dask` sends :meth:`EpsSweep.snapshot` (the problem, the engine model, the settings, the
objective scales, the counter and the engine's last evaluations) and each task rebuilds the state with
:meth:`EpsSweep.from_snapshot`. Either way each sweep returns its solve records and counts, and
:func:`merge` adds them to the run in job order, so both give the same result.
"""
from __future__ import annotations

import logging

from hexa_sym import interrupt

__all__ = ["run_forked", "run_dask", "merge", "can_fork"]

log = logging.getLogger(__name__)

#: The run a forked process inherits (set only while the pool runs).
_FORKED = None


def can_fork() -> bool:
    """Whether processes can be forked here (POSIX)."""
    import multiprocessing as mp
    return "fork" in mp.get_all_start_methods()


def run_forked(sweep, jobs) -> None:
    """Each sweep job (:meth:`EpsSweep.run_sweep` arguments) in its own forked process; merged in order."""
    import multiprocessing as mp
    global _FORKED
    _FORKED = sweep
    pool = None
    try:
        # the workers ignore Ctrl-C: the parent gets it (here, in map) and terminates them below
        with interrupt.forking():                 # the workers start with Ctrl-C blocked, then ignore it
            pool = mp.get_context("fork").Pool(len(jobs), initializer=interrupt.ignore_in_worker)
        outs = pool.map(_forked_sweep, jobs)
    finally:
        if pool is not None:                      # also when a Ctrl-C arrived as the block ended
            pool.terminate()
            pool.join()
        _FORKED = None
    merge(sweep, outs)


def run_dask(sweep, jobs, client) -> None:
    """Each sweep job as a Dask task on a state rebuilt from the run's snapshot; merged as the forked ones."""
    from hexa_sym.distributed import run_tasks
    snap = sweep.snapshot()
    outs = run_tasks(client, _snapshot_sweep, [{"snap": snap, "job": job} for job in jobs],
                     names=[f"sweep {job[1]}" for job in jobs], desc="eps-ipopt sweeps", logger=log)
    merge(sweep, outs)


def merge(sweep, outs) -> None:
    """Add the (points, history, by_kind, n) of sweeps run elsewhere to ``sweep``, in job order."""
    base = sweep.counter.n
    for points, history, by_kind, n in outs:
        off = len(sweep.points)
        for h in history:
            h["point"] += off
            h["n_evals"] = sweep.counter.n + (h["n_evals"] - base)
        sweep.counter.n += n - base
        for k, v in by_kind.items():
            sweep.counter.by_kind[k] += v
        sweep.points += points
        sweep.history += history
        if sweep.progress is not None:
            for rec in points:
                sweep.progress(rec)


def _forked_sweep(job):
    """In a forked worker: run one sweep on the inherited state; return its records and counts."""
    return _sweep_records(_FORKED, job)


def _snapshot_sweep(snap: dict, job):
    """In a Dask task: run one sweep on the state rebuilt from a snapshot; return its records and counts."""
    from hexa_sym.optim.algorithms.eps_ipopt.sweep import EpsSweep
    return _sweep_records(EpsSweep.from_snapshot(snap), job)


def _sweep_records(sw, job):
    n0, k0, p0 = sw.counter.n, dict(sw.counter.by_kind), len(sw.points)
    h0 = len(sw.history)
    sw.progress = None
    sw.run_sweep(*job)
    by_kind = {k: sw.counter.by_kind[k] - k0[k] for k in k0}
    hist = [dict(h, point=h["point"] - p0) for h in sw.history[h0:]]
    return sw.points[p0:], hist, by_kind, n0 + (sw.counter.n - n0)
