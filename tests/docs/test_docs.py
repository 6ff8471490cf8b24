"""The repository explains itself: docs/ builds, and nothing points to a document outside the repository.

* No file refers to the developers' private specification (the word is assembled below so that this file
  does not match its own check).
* Every ``docs/<page>.md#anchor`` written in the code, tests, READMEs or generated text names an existing
  page and one of its headings (the heading ids are computed as MkDocs' toc extension computes them).
* The built site (``mkdocs build --strict``, once per session) is checked in ``test_docs_site.py``.
"""
from __future__ import annotations

import importlib.util
import re
import subprocess
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
FORBIDDEN = "SP" + "EC"
SKIP_DIRS = {".git", "site", "__pycache__", ".venv", "build", "dist", "results", "out", ".pytest_cache"}
DOC_REF = re.compile(r"docs/((?:[\w-]+/)*[\w-]+\.md)(?:#([\w-]+))?")


def _repo_text_files() -> list[Path]:
    """Tracked text files (git ls-files), or every text file of the tree when it is not a git checkout."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, timeout=30)
        paths = [ROOT / p for p in out.stdout.decode().split("\0") if p]
    except (OSError, subprocess.SubprocessError):
        paths = [p for p in ROOT.rglob("*") if p.is_file()
                 and not SKIP_DIRS.intersection(p.relative_to(ROOT).parts)]
    files = []
    for p in paths:
        if not p.is_file() or p.suffix in (".png", ".pdf", ".pkl", ".so", ".o", ".a"):
            continue
        try:
            p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        files.append(p)
    return files


def _slugify(text: str) -> str:
    """MkDocs' default heading id (Python-Markdown's toc.slugify with separator '-')."""
    value = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    value = re.sub(r"[^\w\s-]", "", value).strip().lower()
    return re.sub(r"[-\s]+", "-", value)


def heading_ids(page: Path) -> set[str]:
    """Ids of the headings of a Markdown page: explicit ``{#id}`` attributes or the slug of the text."""
    ids, fenced = set(), False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
            continue
        m = None if fenced else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        text = m.group(1)
        attr = re.search(r"\{[^}]*#([\w-]+)[^}]*\}\s*$", text)
        ids.add(attr.group(1) if attr else _slugify(re.sub(r"\{[^}]*\}\s*$", "", text)))
    return ids


def test_heading_ids_follow_mkdocs_rules(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("# Title\n\n## Mass model\n\n```text\n# not a heading\n```\n\n"
                    "## J, J_d and the characteristic length\n\n### Inverse kinematics and the branch {#ik}\n")
    assert heading_ids(page) == {"title", "mass-model", "j-j_d-and-the-characteristic-length", "ik"}


def test_nothing_refers_to_the_private_specification():
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in _repo_text_files()
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if FORBIDDEN in line]
    assert not hits, f"references to a document users do not have (point to docs/ instead): {hits}"


def test_docs_references_point_to_existing_pages_and_headings():
    refs, bad = 0, []
    for p in _repo_text_files():
        if DOCS in p.parents:
            continue                     # inside docs/ the MkDocs build checks links itself
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            for page, anchor in DOC_REF.findall(line):
                refs += 1
                target = DOCS / page
                where = f"{p.relative_to(ROOT)}:{i}: docs/{page}" + (f"#{anchor}" if anchor else "")
                if not target.is_file():
                    bad.append(f"{where} (no such page)")
                elif anchor and anchor not in heading_ids(target):
                    bad.append(f"{where} (no such heading)")
    assert refs > 20, "the code should point readers to the docs"
    assert not bad, "broken references into docs/:\n" + "\n".join(bad)


@pytest.mark.skipif(importlib.util.find_spec("griffe") is None, reason="griffe (docs extra) is not installed")
def test_sphinx_roles_become_code_spans():
    spec = importlib.util.spec_from_file_location("griffe_rst_roles", DOCS / "hooks" / "griffe_rst_roles.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = "use :func:`hexa_sym.make_grid`, :class:`~pymoo.core.problem.Problem` or :data:`REF_POINT`"
    assert mod.strip_roles(text) == "use `hexa_sym.make_grid`, `Problem` or `REF_POINT`"
