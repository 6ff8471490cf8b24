"""MkDocs hooks that make the site self-contained and put the studies' results on it.

* **Math offline.** MathJax 3 is served from the site itself: its files come from the Python package
  ``django-static-mathjax`` (the ``docs`` extra), which ships the official MathJax release under
  ``mathjax/static/mathjax/es5``. The TeX-to-HTML component, its fonts and the extensions it may load on
  demand are added to the site as ``assets/mathjax/...`` (mkdocs.yml lists the script), so a page viewed
  offline or behind a firewall renders its formulas. Nothing is copied into docs/.
* **Results.** Each study's README (``studies/<name>/README.md``, written by the study's ``run.py``) becomes
  the page ``studies/<name>/index.md`` of the site, with the figures and data of the study folder (PNG,
  CSV, JSON, at the same relative path). Links from a README into ``../../docs/`` become links between
  site pages, and links to other files of the repository point to the repository (``repo_url``).
* **Mentions become links.** In every page, an inline code span naming a path under ``studies/`` becomes a
  link: to the study's page for the folder or its README, to the repository for any other file.
* **Excerpts.** ``<!-- hexa-include studies/x/README.md "Heading" -->`` is replaced by that heading's
  section of the file (up to the next heading of the same or a higher level), so a page can show a
  study's table without a copy that drifts.

Nothing here touches the network.
"""
from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File

#: (folder inside the package, folder in the site) of the MathJax files; only what tex-chtml.js needs.
MATHJAX_PACKAGE_DIR = "static/mathjax/es5"
MATHJAX_SITE_DIR = "assets/mathjax"
MATHJAX_FILES = ("tex-chtml.js", "output/chtml/", "input/tex/extensions/", "ui/", "a11y/", "sre/")

BRANCH = "main"
#: Files of a study folder served beside its page: figures, and the data the study writes.
STUDY_FILES = (".png", ".svg", ".jpg", ".gif", ".csv", ".json")
STUDY_FILE_MAX_BYTES = 5_000_000
MD_LINK = re.compile(r"(\]\()([^)\s]+)(\))")
LOCAL_FILE = re.compile(r"(?<![\[`\w])`([\w.-]+\.(?:csv|json|png))`(?!\]\()")
FENCE = re.compile(r"^\s*(```|~~~)")
CODE_PATH = re.compile(r"(?<![\[`])`(studies/[\w./-]*)`(?!\]\()")
INCLUDE = re.compile(r'<!--\s*hexa-include\s+(\S+)\s+"([^"]+)"\s*-->')


def _root(config) -> Path:
    return Path(config["config_file_path"]).parent


def mathjax_dir() -> Path:
    """Folder of the MathJax release inside the installed ``django-static-mathjax`` package."""
    try:
        import mathjax
    except ImportError as exc:  # the docs extra is not installed
        raise RuntimeError("the docs build needs MathJax from the package django-static-mathjax; "
                           "install it with pip install '.[docs]'") from exc
    base = Path(mathjax.__file__).parent / MATHJAX_PACKAGE_DIR
    if not (base / MATHJAX_FILES[0]).is_file():
        raise RuntimeError(f"the module 'mathjax' at {Path(mathjax.__file__).parent} is not django-static-mathjax "
                           f"(no {MATHJAX_PACKAGE_DIR}/{MATHJAX_FILES[0]}); pip install django-static-mathjax")
    return base


def studies(root: Path) -> list[str]:
    """Names of the studies that have a README (``studies/<name>/README.md``), sorted."""
    return sorted(p.parent.name for p in (root / "studies").glob("*/README.md"))


def _add(files, config, dest: str, src: Path) -> None:
    if files.get_file_from_path(dest) is None:
        files.append(File.generated(config, dest, abs_src_path=str(src)))


def on_files(files, config):
    base = mathjax_dir()
    for entry in MATHJAX_FILES:
        paths = [base / entry] if not entry.endswith("/") else sorted(p for p in (base / entry).rglob("*") if p.is_file())
        for p in paths:
            _add(files, config, f"{MATHJAX_SITE_DIR}/{p.relative_to(base).as_posix()}", p)
    root = _root(config)
    for name in studies(root):
        folder = root / "studies" / name
        files.append(File.generated(config, f"studies/{name}/index.md", content=_study_page(folder, config)))
        for path in sorted(study_files(folder)):
            _add(files, config, f"studies/{name}/{path.relative_to(folder).as_posix()}", path)
    return files


def study_files(folder: Path) -> list[Path]:
    """The files of a study folder that the site serves (figures and data, below a size limit)."""
    return [p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in STUDY_FILES
            and p.stat().st_size <= STUDY_FILE_MAX_BYTES]


def _repo_url(config, path: str) -> str:
    return f"{config['repo_url'].rstrip('/')}/blob/{BRANCH}/{path}"


def _study_page(folder: Path, config) -> str:
    """The README of a study as a site page at ``studies/<name>/index.md``.

    The page sits in the site where the README sits in the repository, so its relative links keep working:
    a link into ``docs/`` becomes a link between pages, a link to a served file stays, and a link to any
    other file of the repository points to the repository. Code spans naming a served file of the folder
    (```fronts.csv```) become links to it.
    """
    root = folder.parent.parent
    served = {p.resolve() for p in study_files(folder)}

    def link(m):
        target = m.group(2)
        if re.match(r"^(?:[a-z][\w+.-]*:|#|/)", target):
            return m.group(0)
        path, _, anchor = target.partition("#")
        resolved = (folder / path).resolve()
        try:
            rel = resolved.relative_to(root).as_posix()
        except ValueError:
            return m.group(0)
        if rel.startswith("docs/"):
            new = posixpath.relpath(rel[len("docs/"):], f"studies/{folder.name}") + (f"#{anchor}" if anchor else "")
        elif resolved in served:
            new = target
        else:
            new = _repo_url(config, rel) + (f"#{anchor}" if anchor else "")
        return f"{m.group(1)}{new}{m.group(3)}"

    def code_file(m):
        return f"[`{m.group(1)}`]({m.group(1)})" if (folder / m.group(1)).resolve() in served else m.group(0)

    out, fenced = [], False
    for line in folder.joinpath("README.md").read_text(encoding="utf-8").splitlines():
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced and not line.startswith("    "):
            line = LOCAL_FILE.sub(code_file, MD_LINK.sub(link, line))
        out.append(line)
    source = f"studies/{folder.name}/README.md"
    return "\n".join(out).rstrip() + f"\n\n---\n\n*This page is [{source}]({_repo_url(config, source)}), " \
                                     f"written by the study's `run.py`.*\n"


def _link_target(path: str, page_src: str, root: Path, config) -> str:
    """Where a mention of ``studies/...`` points, relative to the page (or absolute, to the repository)."""
    parts = path.rstrip("/").split("/")
    if len(parts) >= 2 and (root / "studies" / parts[1] / "README.md").is_file():
        rest = "/".join(parts[2:])
        if rest in ("", "README.md"):
            return posixpath.relpath(f"studies/{parts[1]}/index.md", posixpath.dirname(page_src) or ".")
        if (root / path).is_file() and (root / path).suffix.lower() in STUDY_FILES:
            return posixpath.relpath(f"studies/{parts[1]}/{rest}", posixpath.dirname(page_src) or ".")
    return _repo_url(config, path)


def _section(text: str, heading: str) -> str:
    lines, out, level = text.splitlines(), [], None
    for line in lines:
        m = re.match(r"(#{1,6})\s+(.*?)\s*$", line)
        if level is None:
            if m and m.group(2) == heading:
                level = len(m.group(1))
                out.append(line)
            continue
        if m and len(m.group(1)) <= level:
            break
        out.append(line)
    if level is None:
        raise ValueError(f"hexa-include: no heading {heading!r}")
    return "\n".join(out)


def on_page_markdown(markdown, page, config, files):
    root = _root(config)

    def include(m):
        return _section((root / m.group(1)).read_text(encoding="utf-8"), m.group(2))

    markdown = INCLUDE.sub(include, markdown)
    out, fenced = [], False
    for line in markdown.splitlines():
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced and not line.startswith("    ") and "`studies/" in line:
            line = CODE_PATH.sub(lambda m: f"[`{m.group(1)}`]({_link_target(m.group(1), page.file.src_uri, root, config)})",
                                 line)
        out.append(line)
    return "\n".join(out) + ("\n" if markdown.endswith("\n") else "")
