"""The explorer page: one self-contained HTML file (plotly's JavaScript, the data and the page's code inline).

Nothing is fetched when the page is viewed: plotly's bundle comes from the ``plotly`` package
(:func:`plotly.offline.get_plotlyjs`), the robot's joint positions from its contract as generated
JavaScript (:func:`hexa_sym.explore.sx_js.js_function`), and the numbers from
:func:`hexa_sym.explore.data.explorer_data`.
"""
from __future__ import annotations

import json
import re
from importlib import resources

from hexa_sym.serialize import jsonable


def _asset(name: str) -> str:
    return resources.files("hexa_sym.explore").joinpath(name).read_text(encoding="utf-8")


def _script_safe(text: str) -> str:
    """Text that cannot close the script element it sits in."""
    return text.replace("</", "<\\/")


def render_page(data: dict, points_js: str) -> str:
    """The HTML text of the explorer for ``data`` (:func:`~hexa_sym.explore.data.explorer_data`) and the
    robot's joint-position function ``points_js`` (JavaScript declaring ``robotPoints(q, p)``)."""
    from plotly.offline import get_plotlyjs
    meta = data["meta"]
    parts = {
        "TITLE": f"{meta['problem']} ({meta['robot']})",
        "CSS": _asset("explorer.css"),
        "PLOTLY": get_plotlyjs(),
        "DATA": _script_safe(json.dumps(jsonable(data), separators=(",", ":"), allow_nan=False)),
        "POINTS": points_js,
        "APP": _asset("explorer.js"),
    }
    template = _asset("explorer.html")
    return re.sub(r"__(TITLE|CSS|PLOTLY|DATA|POINTS|APP)__", lambda m: parts[m.group(1)], template)
