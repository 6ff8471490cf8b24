"""The tutorial's Python blocks run as written, in order, as one script (docs/tutorial.md).

The blocks are taken from the page itself, so the page cannot drift from the code. Each block's own
assertions and the files it is meant to write are checked.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

TUTORIAL = Path(__file__).resolve().parents[2] / "docs" / "tutorial.md"


def python_blocks(text: str) -> list[str]:
    """The bodies of the ```python fenced blocks of a Markdown page, in order."""
    return re.findall(r"^```python\n(.*?)^```\s*$", text, flags=re.S | re.M)


def test_python_blocks_are_found():
    blocks = python_blocks("x\n```python\na = 1\n```\n```bash\nno\n```\n```python\nb = 2\n```\n")
    assert blocks == ["a = 1\n", "b = 2\n"]


@pytest.mark.slow
def test_tutorial_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    blocks = python_blocks(TUTORIAL.read_text(encoding="utf-8"))
    assert len(blocks) >= 6
    namespace: dict = {"__name__": "__tutorial__"}
    for i, block in enumerate(blocks, 1):
        exec(compile(block, f"{TUTORIAL.name}, python block {i}", "exec"), namespace)
    out = capsys.readouterr().out
    assert "refused:" in out                                  # the invalid design is rejected, not accepted
    assert "eta_J 0.44926" in out                             # the paper grid value the page quotes
    for name in ("my_design_inv_kJ.png", "my_front.png"):
        assert (tmp_path / name).stat().st_size > 10_000, name
    res = namespace["res"]
    assert len(res.F) > 0 and res.n_evals <= 3000
