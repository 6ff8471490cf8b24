"""Ctrl-C inside CasADi: stop at once and raise :class:`KeyboardInterrupt` after the CasADi call.

A :class:`KeyboardInterrupt` raised while CasADi runs (inside a callback of an IPOPT solve, or while it
generates C code) does not stop it: CasADi catches it as an evaluation error and carries on, IPOPT
returns a failure status that a sweep records as a failed point, and the run goes on as if nothing had
happened. So around such calls :func:`deferred` replaces Python's SIGINT handler by one that only sets a
flag, which the NLP's callbacks read (:func:`requested`): the evaluation callbacks skip their work (they
return zeros), and the iteration callback asks IPOPT to stop (``User_Requested_Stop``). When the call
returns, :func:`deferred` restores the handler and raises :class:`KeyboardInterrupt`, which the caller
(the ``hexa`` command: one line, exit status 2) handles as any other Ctrl-C. Outside these calls the usual
handler raises at once.

The handler is replaced only in the main thread and only when a Python handler is installed (Python's
default, or a program's own such as IPython's, which then gets the deferred signal); a process that
ignores SIGINT keeps ignoring it (the forked sweep workers do: their parent stops them).
"""
from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator

__all__ = ["deferred", "requested", "ignore_in_worker", "cli_handler", "check"]

_requested = False
#: Set by the CLI's handler at every SIGINT: an interrupt that some library swallowed is raised again at
#: the next :func:`check` (before a compilation, a solve, a file write, and when the command returns).
_seen = False


def requested() -> bool:
    """Whether Ctrl-C (SIGINT) arrived during the current :func:`deferred` call."""
    return _requested


def _defer(signum, frame) -> None:
    global _requested
    _requested = True


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Context of one CasADi call (an IPOPT solve, a code generation): SIGINT sets :func:`requested`; at the
    end it is delivered to the handler that was installed before (Python's default raises KeyboardInterrupt)."""
    global _requested
    prev = signal.getsignal(signal.SIGINT) if threading.current_thread() is threading.main_thread() else None
    install = callable(prev) and prev is not _defer          # not SIG_IGN / SIG_DFL, not nested
    if install:
        signal.signal(signal.SIGINT, _defer)
    try:
        yield
    except Exception:
        if _requested:           # the solver failed on the skipped evaluations: report the interrupt
            _requested = False
            _deliver(prev)
        raise
    finally:
        if install:
            signal.signal(signal.SIGINT, prev)
    if _requested:
        _requested = False
        _deliver(prev)


def _deliver(prev) -> None:
    """Hand the deferred SIGINT to the handler it was meant for (raise KeyboardInterrupt by default)."""
    if callable(prev) and prev is not signal.default_int_handler and prev is not _defer:
        prev(signal.SIGINT, None)
    raise KeyboardInterrupt


def _cli_handler(signum, frame) -> None:
    global _seen
    _seen = True
    raise KeyboardInterrupt


@contextlib.contextmanager
def cli_handler() -> Iterator[None]:
    """While a ``hexa`` command runs: Python's default SIGINT behaviour (raise KeyboardInterrupt), which
    also remembers the signal for :func:`check`; the previous handler and state come back at the end.
    Nothing changes where SIGINT is ignored or handled by someone else, or outside the main thread."""
    global _seen
    main = threading.current_thread() is threading.main_thread()
    install = main and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if install:
        signal.signal(signal.SIGINT, _cli_handler)
    try:
        yield
    finally:
        if install:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            _seen = False


def check() -> None:
    """Raise KeyboardInterrupt if the ``hexa`` command got a SIGINT that was swallowed (CasADi catches a
    KeyboardInterrupt raised inside its calls and carries on). A no-op in library use."""
    if _seen:
        raise KeyboardInterrupt


def ignore_in_worker() -> None:
    """Initializer of a forked worker: ignore SIGINT (the parent gets it too, and stops the workers), then
    take back the signals :func:`forking` blocked, so a Ctrl-C that came before this ran is never seen."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@contextlib.contextmanager
def forking():
    """Block SIGINT while worker processes are forked: a worker is born with it blocked (and pending ones
    are not inherited) until :func:`ignore_in_worker` ignores it, so a Ctrl-C in the fork's first
    instants cannot kill a worker with a half-printed traceback; the parent gets it when the block ends."""
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
