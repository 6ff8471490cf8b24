"""The docs site as a reader sees it: offline, with its math rendered, its results and a usable API reference.

* No control character in docs/ or in any docstring of the package (a ``\\a`` or ``\\t`` written in a
  non-raw string becomes BEL or TAB and breaks the formula).
* One ``mkdocs build --strict`` per session (module fixture), then: the built HTML loads no script,
  stylesheet or image from outside the site; the study READMEs and their figures are pages; mentions of
  ``studies/...`` are links; the API reference has one page per layer and documents each object once,
  with full signatures, links for the ``docs/`` references and no RST leftovers; the CLI help fits the
  page (80 columns).
* Headless Chromium opens the key pages: the math is typeset (no raw TeX left in the text, MathJax
  elements present), every image loaded, no request left the machine and the console has no error. The
  screenshots are kept in the test's temporary folder.
"""
from __future__ import annotations

import ast
import html
import importlib.util
import os
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
CONTROL = re.compile(r"[\x00-\x09\x0b-\x1f\x7f]")          # every C0 control but the newline, and DEL
TEXT_SUFFIXES = (".md", ".py", ".js", ".css", ".html", ".yml", ".yaml", ".txt")


def _control_hits(text: str) -> list[str]:
    return [f"line {text.count(chr(10), 0, m.start()) + 1}: {m.group()!r}" for m in CONTROL.finditer(text)]


def test_control_characters_are_found():
    assert _control_hits("$\\cos\x07lpha$\nok\n\there") == ["line 1: '\\x07'", "line 3: '\\t'"]
    assert _control_hits("plain\nlines\n") == []


def test_no_control_characters_in_docs():
    bad = []
    for p in sorted(DOCS.rglob("*")):
        if p.is_file() and p.suffix in TEXT_SUFFIXES:
            bad += [f"{p.relative_to(ROOT)} {h}" for h in _control_hits(p.read_text(encoding="utf-8"))]
    assert not bad, "control characters in docs/ (write the backslash: \\alpha, \\theta):\n" + "\n".join(bad)


def _docstrings(path: Path):
    """(name, text) of every docstring of a module file: module, classes, functions, attribute docstrings."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            doc = ast.get_docstring(node, clean=False)
            if doc is not None:
                yield getattr(node, "name", "<module>"), doc
        if isinstance(node, (ast.Module, ast.ClassDef)):
            body = node.body
            for prev, stmt in zip(body, body[1:]):      # attribute docstrings: a string right after an assignment
                if isinstance(prev, (ast.Assign, ast.AnnAssign)) and isinstance(stmt, ast.Expr) \
                        and isinstance(stmt.value, ast.Constant) and isinstance(stmt.value.value, str):
                    yield f"attribute at line {stmt.lineno}", stmt.value.value


def test_no_control_characters_in_docstrings():
    modules = sorted((ROOT / "hexa_sym").rglob("*.py"))
    assert len(modules) > 50
    bad = [f"{p.relative_to(ROOT)} {name}: {_control_hits(doc)}" for p in modules
           for name, doc in _docstrings(p) if _control_hits(doc)]
    assert not bad, "control characters in docstrings (use a raw string r\"\"\"...\"\"\" for LaTeX):\n" + "\n".join(bad)


# ------------------------------------------------------------------------------------------- the build hooks
def _hook(name: str):
    spec = importlib.util.spec_from_file_location(name, DOCS / "hooks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.skipif(importlib.util.find_spec("griffe") is None, reason="griffe (docs extra) is not installed")
def test_docstrings_are_rewritten_for_the_site_only():
    g = _hook("griffe_rst_roles")
    assert g.link_doc_refs("the pose (docs/robots/hexa.md#geometry).") == \
        "the pose ([robots/hexa.md#geometry](../robots/hexa.md#geometry))."
    assert g.site_docstring("see ``docs/distributed.md``") == "see [distributed.md](../distributed.md)"
    assert g.link_doc_refs("[x](docs/units.md) and hexa_sym/docs/units.md") == "[x](docs/units.md) and hexa_sym/docs/units.md"
    assert g.site_docstring("x : ``int``\n    the ``n`` value") == "x : int\n    the `n` value"
    assert g.prose_types_to_descriptions("name : the `robot=` value\nn : int\n    count") == \
        "name\n    the `robot=` value\nn : int\n    count"
    assert g.prose_types_to_descriptions("Returns\n-------\nGrid for `x`; another\n    more\n") == \
        "Returns\n-------\nGrid\n    Grid for `x`; another\n    more\n"

    class Module:
        members = {"DEFAULT_BUDGET": type("A", (), {"value": 20000})()}
    assert g.sentinel_default("_Default(DEFAULT_BUDGET)", Module) == "20000"
    assert g.sentinel_default("_Default('paper')", Module) == "'paper'"
    assert g.sentinel_default("None", Module) is None


def test_cli_help_is_folded_to_80_columns():
    fold = _hook("build_hooks").fold
    line = "  [--algo {" + ",".join(f"algorithm{i}" for i in range(12)) + "}]"
    folded = fold(line).splitlines()
    assert len(folded) > 1 and all(len(x) <= 80 for x in folded)
    assert "".join(x.strip() for x in folded) == line.strip()        # nothing lost, only line breaks
    assert all(x.startswith("    ") for x in folded[1:])              # continued two columns further in
    assert fold("short line") == "short line"


def test_a_study_readme_section_is_included_whole():
    section = _hook("site_assets")._section
    text = "# T\n\n## A\n\n| x |\n|---|\n| 1 |\n\n### A.1\n\nmore\n\n## B\n\nother\n"
    assert section(text, "A") == "## A\n\n| x |\n|---|\n| 1 |\n\n### A.1\n\nmore\n"
    with pytest.raises(ValueError, match="no heading"):
        section(text, "C")


# ------------------------------------------------------------------------------------------- the built site
def _mkdocs_available() -> bool:
    return all(importlib.util.find_spec(m) is not None
               for m in ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python", "mathjax"))


needs_mkdocs = pytest.mark.skipif(not _mkdocs_available(),
                                  reason="the docs extra (pip install '.[docs]') is not installed")


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("docs") / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                       cwd=ROOT, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return out


class _Sources(HTMLParser):
    """Every resource a page loads: script src, link href (stylesheets, icons, preloads), img/source/iframe src."""

    def __init__(self):
        super().__init__()
        self.loads: list[str] = []
        self.links: list[str] = []
        self.images: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("script", "img", "source", "iframe", "video", "audio", "embed") and a.get("src"):
            self.loads.append(a["src"])
        if tag == "img" and a.get("src"):
            self.images.append(a["src"])
        if tag == "img" and a.get("srcset"):
            self.loads.append(a["srcset"])
        if tag == "link" and a.get("href"):
            self.loads.append(a["href"])
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])


def _parse(page: Path) -> _Sources:
    p = _Sources()
    p.feed(page.read_text(encoding="utf-8"))
    return p


def _external(url: str) -> bool:
    return bool(re.match(r"^(?:[a-z][a-z0-9+.-]*:)?//", url, re.I)) or url.startswith(("http:", "https:"))


def _text(page: Path) -> str:
    s = re.sub(r"<(script|style)\b.*?</\1>", " ", page.read_text(encoding="utf-8"), flags=re.S)
    return html.unescape(re.sub(r"<[^>]+>", " ", s))


@pytest.mark.slow
@needs_mkdocs
def test_built_pages_load_nothing_from_outside(site):
    pages = sorted(site.rglob("*.html"))
    assert len(pages) > 30
    bad = [f"{p.relative_to(site)}: {u}" for p in pages for u in _parse(p).loads if _external(u)]
    assert not bad, "external resources in the built site:\n" + "\n".join(bad[:40])
    for css in site.rglob("*.css"):
        text = css.read_text(encoding="utf-8", errors="replace")
        assert not re.search(r"url\(\s*['\"]?(?:https?:)?//|@import\s+(?:url\()?['\"]?(?:https?:)?//", text), css
    home = (site / "index.html").read_text(encoding="utf-8")
    assert "assets/mathjax/tex-chtml.js" in home and (site / "assets" / "mathjax" / "tex-chtml.js").is_file()
    assert 'data-md-component="source"' not in home          # the widget that calls the GitHub API
    assert 'href="https://github.com/hexa-sym/hexa_sym"' in home


@pytest.mark.slow
@needs_mkdocs
def test_results_are_on_the_site(site):
    studies = sorted(p.parent.name for p in (ROOT / "studies").glob("*/README.md"))
    assert {"optimisers", "paper_2016", "robot_comparison", "orientation"} <= set(studies)
    for name in studies:
        page = site / "studies" / name / "index.html"
        assert page.is_file(), name
        for png in (ROOT / "studies" / name).rglob("*.png"):
            assert (site / "studies" / name / png.relative_to(ROOT / "studies" / name)).is_file(), png
        imgs = _parse(page).images
        readme_imgs = re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", (ROOT / "studies" / name / "README.md").read_text())
        assert len(imgs) == len(readme_imgs), name
        for u in imgs:
            assert (page.parent / u).resolve().is_file(), (name, u)
    for fig in (ROOT / "studies" / "paper_2016" / "figures").glob("*.png"):     # the paper-study page's figures
        assert (site / "figures" / "paper_2016" / fig.name).is_file(), fig.name
    # the benchmark page shows the study's numbers (read from the README at build time) and its figures
    readme = (ROOT / "studies" / "optimisers" / "README.md").read_text(encoding="utf-8")
    row = next(line for line in readme.splitlines() if line.startswith("| MOBA |"))
    bench = site / "optimisers" / "benchmark" / "index.html"
    cells = [c.strip() for c in row.strip("|").split("|")]
    text = _text(bench)
    assert all(c in text for c in cells), cells
    assert len(_parse(bench).images) >= 2
    # mentions of studies/... are links: the README to the study's page, other files to the repository
    links = _parse(bench).links
    assert "../../studies/optimisers/" in links
    assert "https://github.com/hexa-sym/hexa_sym/blob/main/studies/optimisers/run.py" in links


def _api_pages(site: Path) -> dict[str, str]:
    return {p.parent.name: p.read_text(encoding="utf-8") for p in (site / "api").glob("*/index.html")}


@pytest.mark.slow
@needs_mkdocs
def test_api_reference_is_split_and_documents_each_object_once(site):
    pages = _api_pages(site)
    assert {"robots", "workspace", "indices", "problems", "optim", "compiled", "study", "cli", "support"} <= set(pages)
    assert max(len(s) for s in pages.values()) < 600_000
    ids = [i for s in pages.values() for i in re.findall(r'<h[2-6] id="(hexa_sym\.[\w.]+)"', s)]
    assert len(ids) == len(set(ids)), sorted({i for i in ids if ids.count(i) > 1})
    objects = [i.rsplit(".", 1)[-1] for i in ids]
    for name in ("GoughStewart", "RunDirError", "Design", "optimize", "global_indices", "make_grid"):
        assert objects.count(name) == 1, (name, [i for i in ids if i.endswith("." + name)])
    text = {k: _text(site / "api" / k / "index.html") for k in pages}
    for k, t in text.items():
        assert "`" not in t, (k, re.findall(r".{40}`.{20}", t)[:3])      # RST double backticks, code shown raw
        assert "_Default(" not in t, k                      # the sentinel's source text
        assert not re.search(r"(?<![\w/])docs/[\w/-]+\.md", t), (k, re.findall(r".{40}docs/[\w/-]+\.md.{20}", t)[:3])
    signatures = [html.unescape(re.sub(r"<[^>]+>", "", b)) for b in
                  re.findall(r'doc-signature highlight"><pre><span></span><code>(.*?)</code>', pages["optim"], re.S)]
    optimize = next(sig for sig in signatures if sig.startswith("optimize("))
    assert re.match(r"optimize\(\s*algo=None,\s*budget=20000,\s*seed=0,", optimize), optimize
    assert "**algo_options" in optimize and optimize.rstrip().endswith(")")      # the whole signature
    for param in ("options", "backend", "centre", "half_side"):
        assert re.search(rf"\b{param}\b", text["indices"] + text["workspace"]), param
    index = (site / "api" / "index.html").read_text(encoding="utf-8")
    import hexa_sym
    for name in hexa_sym.__all__:
        assert f"hexa_sym.{name}" in index, name
    assert index.count('href="../api/') + index.count('href="') > len(hexa_sym.__all__)


@pytest.mark.slow
@needs_mkdocs
def test_cli_page_lists_every_command_and_option_within_80_columns(site):
    from hexa_sym.cli import build_parser
    page = (site / "cli" / "index.html").read_text(encoding="utf-8")
    sub = next(a for a in build_parser()._actions if hasattr(a, "choices") and isinstance(a.choices, dict))
    for name, parser in sub.choices.items():
        assert f'id="hexa-{name}"' in page, name
        for action in parser._actions:
            for opt in action.option_strings:
                assert opt in page, (name, opt)
    blocks = re.findall(r"<pre[^>]*>(.*?)</pre>", page, re.S)
    assert blocks
    long = [line for b in blocks for line in html.unescape(re.sub(r"<[^>]+>", "", b)).splitlines() if len(line) > 80]
    assert not long, long[:5]


# ------------------------------------------------------------------------------------------- in the browser
KEY_PAGES = ("index.html", "tutorial/index.html", "robots/hexa/index.html", "results/index.html",
             "optimisers/benchmark/index.html")

RENDER_STATE = """
const done = arguments[arguments.length - 1];
const finish = () => {
  const body = document.querySelector('article') || document.body;
  const clone = body.cloneNode(true);
  clone.querySelectorAll('pre, code, mjx-container, script, style').forEach(e => e.remove());
  done({text: clone.innerText,
        math: document.querySelectorAll('mjx-container').length,
        arith: document.querySelectorAll('.arithmatex').length,
        errors: document.querySelectorAll('mjx-merror, [data-mjx-error]').length,
        // a glyph without its CSS (no ::before content) shows blank: typeset, but not rendered
        blank: Array.from(document.querySelectorAll('mjx-c'))
                    .filter(c => getComputedStyle(c, '::before').content === 'none').length,
        images: Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])});
};
const wait = (n) => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    MathJax.startup.promise.then(() => setTimeout(finish, 100));
  } else if (n > 0) { setTimeout(() => wait(n - 1), 100); } else { finish(); }
};
if (document.readyState === 'complete') wait(100); else window.addEventListener('load', () => wait(100));
"""


@pytest.mark.slow
@needs_mkdocs
def test_key_pages_render_offline_in_chromium(site, tmp_path_factory):
    from browser import chromium

    shots = tmp_path_factory.mktemp("docs_screenshots")
    seen = {}
    with chromium(width=1280, height=900) as b:
        b.driver.set_script_timeout(60)
        for rel in KEY_PAGES:
            page = site / rel
            b.open(page)
            state = b.driver.execute_async_script(RENDER_STATE)
            b.driver.save_screenshot(str(shots / (rel.replace("/", "_").replace(".html", ".png"))))
            requests, errors = b.requests(), b.console_errors()
            assert not b.external(requests), (rel, b.external(requests))
            assert not errors, (rel, errors)
            if state["arith"]:
                assert state["math"] >= state["arith"], (rel, state["math"], state["arith"])
            assert state["errors"] == 0, rel
            assert state["blank"] == 0, (rel, f"{state['blank']} blank math glyphs")
            for raw in ("\\(", "\\[", "$$"):
                assert raw not in state["text"], (rel, raw, state["text"][max(0, state["text"].find(raw) - 80):][:200])
            for src, complete, width in state["images"]:
                assert complete and width > 0, (rel, src)
            seen[rel] = state
    # the pages with formulas and figures really have them
    assert seen["robots/hexa/index.html"]["math"] > 20 and seen["optimisers/benchmark/index.html"]["math"] > 10
    assert len(seen["results/index.html"]["images"]) >= 4
    assert len(seen["optimisers/benchmark/index.html"]["images"]) >= 2
    print(f"screenshots: {shots}")
