"""MkDocs hooks of the hexa_sym docs site (listed under ``hooks:`` in mkdocs.yml).

* The CLI reference (cli.md) is rendered from the real argparse parser, :func:`hexa_sym.cli.build_parser`,
  at every build, so it cannot drift from the code: the marker ``<!-- hexa-cli-reference -->`` in cli.md
  is replaced by ``hexa --help`` and ``hexa <command> --help`` for every sub-command.
* The paper-study figures are served from where the study keeps them (``studies/paper_2016/figures``):
  each PNG is added to the site as ``figures/paper_2016/<name>.png``, so pages link them with a relative
  path and ``mkdocs build --strict`` checks those links like any other. Nothing is copied into docs/.

Nothing here touches the network.
"""
from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

from mkdocs.structure.files import File

MARKER = "<!-- hexa-cli-reference -->"
STUDY_FIGURES = ("studies/paper_2016/figures", "figures/paper_2016")


@contextlib.contextmanager
def _fixed_terminal(columns: int = 100):
    """argparse wraps help to the terminal width; fix it (and switch colour off) for a reproducible page."""
    saved = {k: os.environ.get(k) for k in ("COLUMNS", "NO_COLOR", "PYTHON_COLORS")}
    os.environ.update(COLUMNS=str(columns), NO_COLOR="1", PYTHON_COLORS="0")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    # argparse has no public accessor for its sub-parsers
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def cli_reference_markdown() -> str:
    """Markdown of ``hexa --help`` and every ``hexa <command> --help``, one section per command."""
    from hexa_sym.cli import build_parser
    with _fixed_terminal():
        parser = build_parser()
        parts = ["## hexa {#hexa}", "", "```text", parser.format_help().rstrip(), "```", ""]
        for name, sub in _subcommands(parser).items():
            parts += [f"## hexa {name} {{#hexa-{name}}}", "", "```text", sub.format_help().rstrip(), "```", ""]
    return "\n".join(parts)


def on_config(config):
    # document the checkout being built (as mkdocstrings does with `paths: [.]`), not whatever is installed
    root = str(Path(config["config_file_path"]).parent)
    if root not in sys.path:
        sys.path.insert(0, root)
    return config


def on_files(files, config):
    root = Path(config["config_file_path"]).parent
    src, dest = STUDY_FIGURES
    for png in sorted((root / src).glob("*.png")):
        files.append(File.generated(config, f"{dest}/{png.name}", abs_src_path=str(png)))
    return files


def on_page_markdown(markdown, page, config, files):
    if MARKER in markdown:
        markdown = markdown.replace(MARKER, cli_reference_markdown())
    if API_MARKER in markdown:
        markdown = markdown.replace(API_MARKER, api_reference_markdown(Path(config["config_file_path"]).parent))
    return markdown


# --------------------------------------------------------------------------- API reference
API_MARKER = "<!-- hexa-api-reference -->"

#: Sections of the API page: (title, anchor, modules in reading order). Public modules not listed here are
#: appended under "Other modules", so the page never silently misses one.
API_SECTIONS = (
    ("Package", "package", ("hexa_sym",)),
    ("Designs and model options", "designs", ("hexa_sym.robots.hexa.design", "hexa_sym.robots.hexa.options", "hexa_sym.robots.poses")),
    ("Indices and workspace grids", "indices", ("hexa_sym.indices", "hexa_sym.workspace")),
    ("Constraints and the design problem", "problem", ("hexa_sym.indices.constraints", "hexa_sym.problems.hexa_problem")),
    ("Optimisers", "optimisers", ("hexa_sym.optim", "hexa_sym.optim.runner", "hexa_sym.optim.result",
                                  "hexa_sym.optim.moba", "hexa_sym.optim.eps_ipopt",
                                  "hexa_sym.optim.reference", "hexa_sym.optim.compare",
                                  "hexa_sym.optim.metrics", "hexa_sym.optim.rundir")),
    ("Paper data and the paper study", "study", ("hexa_sym.robots.hexa.paper", "hexa_sym.study")),
    ("Symbolic and numpy models", "models", ("hexa_sym.robots.hexa.model", "hexa_sym.robots.hexa.numpy_model")),
    ("Compiled evaluator", "compiled", ("hexa_sym.compiled.codegen", "hexa_sym.compiled.compile", "hexa_sym.compiled.evaluator",
                                        "hexa_sym.compiled.reduce")),
    ("Command line", "cli", ("hexa_sym.cli", "hexa_sym.cli.optim", "hexa_sym.cli.figures")),
    ("Errors and helpers", "errors", ("hexa_sym.errors", "hexa_sym.serialize")),
)


def public_modules(root: Path) -> list[str]:
    """Dotted names of every public module of the hexa_sym package under ``root`` (no import needed)."""
    pkg = root / "hexa_sym"
    names = []
    for path in sorted(pkg.rglob("*.py")):
        rel = path.relative_to(root).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts) or "__pycache__" in path.parts:
            continue
        names.append(".".join(parts))
    return names


def api_reference_markdown(root: Path) -> str:
    existing = set(public_modules(root))
    listed, parts = set(), []
    for title, anchor, modules in API_SECTIONS:
        present = [m for m in modules if m in existing]
        listed.update(modules)
        if not present:
            continue
        parts += [f"## {title} {{#{anchor}}}", ""]
        for m in present:
            parts += [f"::: {m}", "    options:", "      heading_level: 3",
                      "      members: false" if m == "hexa_sym" else "      show_submodules: false", ""]
    others = sorted(existing - listed)
    if others:
        parts += ["## Other modules {#other}", ""]
        for m in others:
            parts += [f"::: {m}", "    options:", "      heading_level: 3", ""]
    return "\n".join(parts)
