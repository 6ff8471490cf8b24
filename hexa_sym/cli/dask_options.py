"""``--workers N`` and ``--scheduler ADDRESS``: the Dask options of the commands that can scale out.

Used by ``hexa optimize``, ``hexa compare`` and ``hexa figures`` (not ``hexa reference``, whose two sweeps fork from
the end-point state; see docs/distributed.md): :func:`add_options`
adds the two options to a sub-parser, :func:`client` opens the matching
:func:`hexa_sym.distributed.client_for` context (None: run in this process).
"""
from __future__ import annotations

import argparse
import contextlib

from hexa_sym.cli import positive_int
from hexa_sym.distributed import DEFAULT_TIMEOUT, client_for


def add_options(p: argparse.ArgumentParser, what: str = "the work") -> None:
    """Add ``--workers`` and ``--scheduler`` to sub-parser ``p``."""
    g = p.add_argument_group("scale-out on Dask (docs/distributed.md)")
    g.add_argument("--workers", type=positive_int, default=None, metavar="N",
                   help=f"run {what} on a local Dask cluster of N worker processes (N > 1; 1 = here, no Dask)")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help=f"run {what} on the Dask cluster whose scheduler is at ADDRESS (tcp://HOST:PORT); "
                        f"an unreachable scheduler is an error after {DEFAULT_TIMEOUT:g} s")


def client(args) -> contextlib.AbstractContextManager:
    """The Dask client for the parsed ``args`` (a context manager yielding a Client or None)."""
    return client_for(workers=getattr(args, "workers", None), scheduler=getattr(args, "scheduler", None))
