"""The design explorer: a front as one self-contained, interactive HTML page (``hexa explore``).

:func:`write_explorer` reads run, compare and reference directories or front CSVs
(:mod:`hexa_sym.explore.sources`), computes every number the page shows with the package's own functions
(:mod:`hexa_sym.explore.data`), and writes one HTML file that needs no network and no server
(:mod:`hexa_sym.explore.page`). See docs/explorer.md.
"""
from __future__ import annotations

import logging
import time
from pathlib import Path

from hexa_sym.explore.data import explorer_data
from hexa_sym.explore.sources import Front, Source, merge_sources, read_source

log = logging.getLogger(__name__)

__all__ = ["write_explorer", "explorer_html", "explorer_data", "read_source", "Source", "Front"]


def _mjcf_writer():
    """``design -> MJCF text`` when the package can export MJCF, else None."""
    try:
        from hexa_sym.mjcf import mjcf_text
    except ImportError:
        return None
    return mjcf_text


def explorer_html(sources, problem: str | None = None, mjcf: bool = True) -> tuple[str, dict]:
    """(HTML text, embedded data) of the explorer for one SOURCE or a list of them.

    Parameters
    ----------
    sources : path-like or list of path-like
        Run directories, compare directories, reference directories or front CSVs, all of one problem
        and grid.
    problem : str, optional
        The suite problem of bare front CSVs.
    mjcf : bool
        Embed each design's MJCF text (when the package can export MJCF).

    Raises
    ------
    InvalidOptionError
        a SOURCE that is none of these, damaged files, sources of different problems, no designs.
    """
    from hexa_sym.explore.page import render_page
    from hexa_sym.explore.sx_js import js_function
    from hexa_sym.problems import spec
    from hexa_sym.robots import get_robot
    items = [sources] if isinstance(sources, (str, Path)) else list(sources)
    src = merge_sources([read_source(s, problem) for s in items])
    data = explorer_data(src, mjcf=_mjcf_writer() if mjcf else None)
    model = get_robot(spec(src.problem).robot).model()
    return render_page(data, js_function(model.points_function(), "robotPoints")), data


def write_explorer(sources, out, problem: str | None = None, mjcf: bool = True) -> Path:
    """Write the explorer of ``sources`` (see :func:`explorer_html`) to the HTML file ``out``.

    Returns
    -------
    Path
        ``out``; the file is replaced atomically.
    """
    from hexa_sym.serialize import atomic_write_text
    t0 = time.perf_counter()
    html, data = explorer_html(sources, problem, mjcf)
    out = Path(out)
    atomic_write_text(out, html)
    log.info("explorer %s: %d designs, %.1f MB, %.1f s", out, len(data["designs"]["X"]),
             out.stat().st_size / 1e6, time.perf_counter() - t0)
    return out
