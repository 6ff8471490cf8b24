"""Ctrl-C during an IPOPT solve: stop the solve at once and raise :class:`KeyboardInterrupt` after it.

A :class:`KeyboardInterrupt` raised inside a CasADi callback does not stop IPOPT: CasADi catches it as an
evaluation error, IPOPT carries on (or returns a failure status that the sweep records as a failed
point), and the run goes on as if nothing happened. So while a solve runs, :func:`solving` replaces
Python's SIGINT handler by one that only sets a flag; the NLP's callbacks read it
(:func:`requested`): the evaluation callbacks skip their work (they return zeros), and the iteration callback asks IPOPT to
stop (``User_Requested_Stop``). When the solver returns, :func:`solving` restores the handler and raises
:class:`KeyboardInterrupt`, which the caller (the ``hexa`` command: one line, exit status 2) handles as
any other Ctrl-C. Outside a solve the usual handler raises at once.

The handler is replaced only in the main thread and only when a Python handler is installed (Python's
default, or a program's own such as IPython's, which then gets the deferred signal); a process that
ignores SIGINT keeps ignoring it (the forked sweep workers do: their parent stops them).
"""
from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator

__all__ = ["solving", "requested", "ignore_in_worker"]

_requested = False


def requested() -> bool:
    """Whether Ctrl-C (SIGINT) arrived during the current solve."""
    return _requested


def _defer(signum, frame) -> None:
    global _requested
    _requested = True


@contextlib.contextmanager
def solving() -> Iterator[None]:
    """Context of one IPOPT solve: SIGINT sets :func:`requested`; at the end it is delivered to the handler
    that was installed before (Python's default raises KeyboardInterrupt)."""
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


def ignore_in_worker() -> None:
    """Initializer of a forked worker: ignore SIGINT (the parent gets it too, and stops the workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
