"""Evaluation that scales out on Dask (``dask.distributed``): every piece of Dask glue of hexa_sym.

Two kinds of work go to Dask workers:

* **Population evaluation** (:func:`evaluate_population`): one population of designs is split into chunks
  of ``chunk_size`` rows and each chunk is evaluated by the problem's ``evaluate_designs`` (every
  problem of :mod:`hexa_sym.problems`, whatever its robot) on a worker. :func:`evaluate_problem` is the
  one place a problem's population goes through: on its ``executor`` when it has one, else here. The problem is sent once per
  client as a task of its own (its pickled state, without the evaluator), so a chunk task carries only its
  rows; each worker rebuilds the evaluator from its own compiled-library cache (``$HEXA_SYM_CACHE_DIR`` of
  the worker process, the same cache key as a local run: a worker that has the library loads it, one that
  has not builds it once). Every design row is evaluated independently of the others, so the objectives
  and constraints are bitwise equal to a single-process evaluation.
* **Whole runs** (:func:`run_tasks`): independent jobs (an optimiser run per algorithm × seed × problem)
  run as one task each; the results come back in submission order.

Starting points (:func:`client_for`): ``workers=N`` starts a :class:`~distributed.LocalCluster` of N
single-threaded worker processes on this machine (no set-up; N = 1 or None means local, no Dask),
``scheduler=ADDRESS`` connects to a running scheduler, and ``executor=`` takes a
:class:`distributed.Client` made by the caller (it is used, never closed).

Fault tolerance: every task is submitted with ``retries`` (default :data:`DEFAULT_RETRIES`) and Dask
reschedules the tasks of a worker that dies on the remaining workers, so a run survives a killed
worker with the same result. A scheduler that cannot be reached within ``timeout`` seconds raises
:class:`~hexa_sym.errors.SchedulerUnreachableError` instead of hanging.

Progress: :func:`run_tasks` drives a tqdm bar (stderr) from :func:`distributed.as_completed` when
``progress`` is true and logs one INFO line per finished task either way, like local work.
"""
from __future__ import annotations

import contextlib
import logging
import math
import pickle
import sys
import uuid
import weakref
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from hexa_sym.errors import DaskUnavailableError, InvalidOptionError, SchedulerUnreachableError

__all__ = ["client_for", "local_cluster", "evaluate_population", "evaluate_problem", "run_tasks", "n_worker_threads",
           "default_chunk_size", "check_chunk_size", "DEFAULT_RETRIES", "DEFAULT_TIMEOUT"]

log = logging.getLogger(__name__)

#: Times a task is retried after it failed (an exception, or its worker died) before the run fails.
DEFAULT_RETRIES = 3
#: Seconds to wait for a scheduler (and for a LocalCluster's workers) before giving up.
DEFAULT_TIMEOUT = 5.0
#: Chunks per worker thread when no chunk size is given (more chunks: less lost work per killed worker).
CHUNKS_PER_THREAD = 2
#: Local worker processes per CPU core at most (``workers=N``): more only queue for the same cores.
MAX_WORKERS_PER_CORE = 4


def _dask():
    try:
        import distributed
    except ImportError as exc:   # pragma: no cover - dask is in the test extra
        raise DaskUnavailableError(
            f"distributed evaluation needs dask.distributed ({exc}); install it with "
            "pip install 'hexa_sym[dask]'") from None
    return distributed


def _check_workers(workers) -> int | None:
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or int(workers) < 1:
        raise InvalidOptionError(f"workers must be a positive integer, got {workers!r}")
    import os
    most = MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)
    if int(workers) > most:
        raise InvalidOptionError(f"workers={int(workers)} local worker processes is more than {MAX_WORKERS_PER_CORE} "
                                 f"per CPU core of this machine ({most}); give at most {most}, or start a Dask "
                                 "cluster on more machines and give its scheduler address instead")
    return int(workers)


def _check_address(address: str) -> str:
    """A scheduler address Dask can parse (``tcp://HOST:PORT``, ``HOST:PORT``, ``tls://...``), else an error."""
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port
    from distributed.comm.registry import get_backend
    try:
        scheme, loc = parse_address(address)
        get_backend(scheme)
        if scheme == "inproc":
            raise ValueError("an inproc address names a scheduler inside one process, never another one")
        if scheme in ("tcp", "tls", "ws", "wss"):
            parse_host_port(loc)
    except (ValueError, TypeError) as exc:
        raise InvalidOptionError(f"scheduler address {address!r} is not a Dask address ({exc}); give "
                                 "tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786)") from None
    return address


@contextlib.contextmanager
def client_for(workers: int | None = None, scheduler: str | None = None, executor=None,
               timeout: float = DEFAULT_TIMEOUT) -> Iterator[Any]:
    """Context manager giving the Dask client to use, or ``None`` for local (single-process) work.

    Parameters
    ----------
    workers : int, optional
        N > 1: start a LocalCluster of N worker processes with one thread each (closed at exit).
        N = 1 or None: no Dask (yields ``None``).
    scheduler : str, optional
        Address of a running scheduler (``tcp://host:port`` or ``host:port``); the client is closed at
        exit, the cluster is left running.
    executor : distributed.Client, optional
        A client made by the caller: yielded as is and not closed.
    timeout : float
        Seconds to wait for the scheduler.

    Yields
    ------
    distributed.Client or None

    Raises
    ------
    InvalidOptionError
        More than one of workers > 1, scheduler and executor given, or a bad ``workers``.
    SchedulerUnreachableError
        No scheduler answered at ``scheduler`` within ``timeout`` seconds.
    DaskUnavailableError
        dask.distributed is not installed.
    """
    workers = _check_workers(workers)
    given = [name for name, v in (("workers", workers if workers and workers > 1 else None),
                                  ("scheduler", scheduler), ("executor", executor)) if v is not None]
    if len(given) > 1:
        raise InvalidOptionError(f"give only one of {' and '.join(given)}: each names where the work runs")
    if executor is not None:
        yield executor
        return
    if scheduler is None and (workers is None or workers == 1):
        yield None
        return
    dist = _dask()
    if scheduler is not None:
        address = str(scheduler).strip()
        if not address:
            raise InvalidOptionError("scheduler address is empty; give tcp://HOST:PORT")
        _check_address(address)
        try:
            client = dist.Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerUnreachableError(
                f"no Dask scheduler answered at {address} within {timeout:g} s ({exc}); start one with "
                "'dask scheduler' and give its address (tcp://HOST:PORT), or use --workers N for a local "
                "cluster") from None
        log.info("connected to the Dask scheduler at %s (%d workers)", address, n_worker_threads(client))
        try:
            yield client
        finally:
            client.close()
        return
    with local_cluster(workers, timeout) as client:
        yield client


@contextlib.contextmanager
def local_cluster(n_workers: int, timeout: float = DEFAULT_TIMEOUT) -> Iterator[Any]:
    """A client of a new LocalCluster of ``n_workers`` single-threaded worker processes (closed at exit).

    :func:`client_for` uses it for ``workers=N > 1``; benchmarks use it for one worker too.
    """
    n_workers = _check_workers(n_workers)
    dist = _dask()
    import dask
    # non-daemonic workers: a task may start processes of its own (the reference sweeps fork two)
    with dask.config.set({"distributed.worker.daemon": False}):
        cluster = dist.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                    dashboard_address=":0")   # any free port: never a clash
    try:
        client = dist.Client(cluster, timeout=timeout, set_as_default=False)
        try:
            client.wait_for_workers(n_workers, timeout=max(timeout, 60.0))
            log.info("started a local Dask cluster of %d worker processes", n_workers)
            yield client
        except KeyboardInterrupt:
            _stop_workers_now(cluster)
            raise
        finally:
            client.close()
    finally:
        cluster.close()


def _stop_workers_now(cluster) -> None:
    """After Ctrl-C: kill the local cluster's worker processes (this process started them) instead of
    waiting for their running tasks, and keep the shutdown's warnings about it off the terminal."""
    import os
    import signal
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(getattr(getattr(nanny, "process", None), "process", None), "pid", None)
        if pid:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


def n_worker_threads(client) -> int:
    """Total threads of the client's workers (at least 1)."""
    return max(1, sum(int(v) for v in client.nthreads().values()))


def default_chunk_size(n_rows: int, client) -> int:
    """Rows per chunk when none is given: :data:`CHUNKS_PER_THREAD` chunks per worker thread."""
    return max(1, math.ceil(n_rows / (CHUNKS_PER_THREAD * n_worker_threads(client))))


def check_chunk_size(chunk_size) -> int | None:
    """``chunk_size`` as an int (None stays None); anything but a positive integer is an error."""
    if chunk_size is None:
        return None
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or int(chunk_size) < 1:
        raise InvalidOptionError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    return int(chunk_size)


# ------------------------------------------------------------------------------ population evaluation
def _load_problem(payload: bytes):
    """Worker side: the problem from its pickled state (the evaluator is rebuilt from the worker's cache)."""
    return pickle.loads(payload)


def _evaluate_chunk(problem, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    F, G, _ = problem.evaluate_designs(X)
    return F, G


#: problem -> {client id: the problem's future on that client}; entries go with their problem.
_PROBLEM_FUTURES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _problem_future(client, problem):
    """The problem as a task of its own on ``client``, made once per (problem, client).

    A task rather than scattered data: when every worker holding it dies, the scheduler recomputes it
    from the task's own arguments instead of failing the dependent chunks.
    """
    per_client = _PROBLEM_FUTURES.setdefault(problem, {})
    fut = per_client.get(id(client))
    if fut is None or fut.client is not client or fut.status in ("error", "cancelled", "lost"):
        payload = pickle.dumps(problem, protocol=pickle.HIGHEST_PROTOCOL)
        fut = per_client[id(client)] = client.submit(
            _load_problem, payload, key=f"hexa-problem-{uuid.uuid4().hex}", retries=DEFAULT_RETRIES)
    return fut


def evaluate_population(client, problem, X: np.ndarray, chunk_size: int | None = None,
                        retries: int = DEFAULT_RETRIES) -> tuple[np.ndarray, np.ndarray]:
    """Objectives and constraints of a population, evaluated in chunks on Dask workers.

    Parameters
    ----------
    client : distributed.Client
    problem : HexaProblem or RobotProblem
        Picklable problem; ``problem.evaluate_designs`` runs on the workers.
    X : (n, n_var) array
        Designs in the problem's variables (the Hexa: [r_B, r_P, theta_P_deg, l1, l2], metres, degrees).
    chunk_size : int, optional
        Rows per task (default :func:`default_chunk_size`).
    retries : int
        Retries of a failed chunk (an exception or a dead worker).

    Returns
    -------
    F : (n, 2) array
        −η_J, −η_M (0 where infeasible), bitwise equal to ``problem.evaluate_designs(X)[0]``.
    G : (n, k) array
        Constraint values (≤ 0 feasible), bitwise equal to ``problem.evaluate_designs(X)[1]``.
    """
    X = np.atleast_2d(np.asarray(X, float))
    n = len(X)
    size = check_chunk_size(chunk_size) or default_chunk_size(n, client)
    pf = _problem_future(client, problem)
    futures = [client.submit(_evaluate_chunk, pf, X[s:s + size], retries=int(retries), pure=False)
               for s in range(0, n, size)]
    parts = client.gather(futures)
    if not parts:
        return problem.evaluate_designs(X)[:2]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def evaluate_problem(problem, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F, G) of a population: on ``problem.executor`` (a Client) in chunks of ``problem.chunk_size`` when
    it is set (:func:`evaluate_population`), else by ``problem.evaluate_designs`` in this process.

    The one evaluation path of every problem's pymoo ``_evaluate``: the results are bitwise the same.
    """
    executor = getattr(problem, "executor", None)
    if executor is not None:
        return evaluate_population(executor, problem, X, getattr(problem, "chunk_size", None))
    F, G, _ = problem.evaluate_designs(X)
    return F, G


# ------------------------------------------------------------------------------ whole runs
def _call(fn: Callable, kwargs: dict):
    return fn(**kwargs)


def run_tasks(client, fn: Callable, jobs: Sequence[dict], names: Sequence[str] | None = None,
              retries: int = DEFAULT_RETRIES, progress: bool = False, desc: str = "runs",
              logger: logging.Logger | None = None) -> list:
    """Run ``fn(**kwargs)`` for every ``kwargs`` in ``jobs``, one Dask task each (or in this process).

    Parameters
    ----------
    client : distributed.Client or None
        None: run the jobs here, one after the other (the same results).
    fn : callable
        Module-level function (workers import it by name).
    jobs : sequence of dict
        Keyword arguments of each call.
    names : sequence of str, optional
        One label per job for the log lines (default ``job 0``, ``job 1``, ...).
    retries : int
        Retries of a failed task (an exception or a dead worker).
    progress : bool
        A tqdm bar on stderr, advanced as tasks finish.
    desc : str
        Label of the bar and of the log lines.
    logger : logging.Logger, optional
        Where the one INFO line per finished job goes (default this module's logger); callers pass their
        own, so the lines come out as their stage lines.

    Returns
    -------
    list
        ``fn``'s return values in the order of ``jobs``.

    Raises
    ------
    Exception
        The first task's exception that persisted through its retries (the other tasks are cancelled).
    """
    from tqdm.auto import tqdm
    jobs = list(jobs)
    out_log = logger or log
    names = list(names) if names is not None else [f"job {i}" for i in range(len(jobs))]
    bar = tqdm(total=len(jobs), unit="run", file=sys.stderr, disable=not progress, desc=desc,
               dynamic_ncols=True)
    results: list = [None] * len(jobs)
    try:
        if client is None:
            for i, kw in enumerate(jobs):
                results[i] = fn(**kw)
                bar.update(1)
                out_log.info("%s: %s done (%d of %d)", desc, names[i], i + 1, len(jobs))
            return results
        dist = _dask()
        futures = [client.submit(_call, fn, kw, retries=int(retries), pure=False,
                                 key=f"hexa-{desc.replace(' ', '-')}-{i}-{uuid.uuid4().hex[:8]}")
                   for i, kw in enumerate(jobs)]
        index = {f.key: i for i, f in enumerate(futures)}
        done = 0
        try:
            for fut in dist.as_completed(futures, loop=client.loop):
                i = index[fut.key]
                results[i] = fut.result()
                done += 1
                bar.update(1)
                out_log.info("%s: %s done (%d of %d)", desc, names[i], done, len(jobs))
        except KeyboardInterrupt:
            raise                     # the client's close releases the tasks (a local cluster's workers are
        except BaseException:         # killed at once): no cancel messages racing with the shutdown
            client.cancel(futures)
            raise
        return results
    finally:
        bar.close()
