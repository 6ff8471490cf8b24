"""Griffe extension of the docs build: the package's docstrings, written for ``help()``, made fit for the site.

The docstrings are numpydoc, written for readers of the source and of ``help()``. This extension (loaded by
mkdocstrings, mkdocs.yml ``extensions:``) changes only what the site shows, never the source:

* Sphinx roles (:func:`hexa_sym.make_grid`, :class:`~x.y.Z`) become inline code spans of the name (the
  last component for a ``~`` target, as Sphinx shows it).
* RST double backticks become Markdown code spans (``x`` → `x`), so type cells and prose show code, not
  doubled backquotes.
* An item ``name : text`` whose "type" is prose with code in it gets that text as its description
  (the site shows types as code, where the backquotes would show).
* ``docs/<page>.md#anchor`` (plain or in backticks) becomes a link to that page of the site. The API pages
  sit one folder below the docs root (``api/<layer>.md``), so the link is ``../<page>.md#anchor`` and
  ``mkdocs build --strict`` checks it like any other link.
* A default given as the "not given" sentinel, ``_Default(X)``, shows as its value ``X`` (the value of
  the constant when ``X`` names one), as ``help()`` shows it.
"""
from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|obj|exc|const|ref|term):`(~?)([^`<]+?)(?:\s*<[^>]*>)?`")
DOUBLE_TICKS = re.compile(r"``([^`]+?)``")
DOC_REF = re.compile(r"(?<![\w/\[])(?<!\]\()`?docs/((?:[\w-]+/)*[\w-]+\.md)(#[\w-]+)?`?(?![\w/])")
SENTINEL = re.compile(r"_Default\((.*)\)")
#: A numpydoc item line ``name : text`` whose "type" is prose with code in it (``name : the ``x`` value``).
PROSE_TYPE = re.compile(r"^(\s*)(\*{0,2}[A-Za-z_]\w*(?:, \*{0,2}[A-Za-z_]\w*)*) : (.*`.*)$")
#: Where the API pages sit relative to the docs root (one folder down: api/<layer>.md).
API_PAGE_PREFIX = "../"


def strip_roles(text: str) -> str:
    """``:func:`~a.b.c``` → ```c```, ``:class:`a.B``` → ```a.B```."""
    return ROLE.sub(lambda m: f"`{m.group(2).rsplit('.', 1)[-1] if m.group(1) else m.group(2)}`", text)


def link_doc_refs(text: str, prefix: str = API_PAGE_PREFIX) -> str:
    """``docs/robots/hexa.md#geometry`` → ``[robots/hexa.md#geometry](../robots/hexa.md#geometry)``."""
    return DOC_REF.sub(lambda m: f"[{m.group(1)}{m.group(2) or ''}]({prefix}{m.group(1)}{m.group(2) or ''})", text)


def prose_types_to_descriptions(text: str) -> str:
    """``name : the `x` value`` → ``name`` with ``the `x` value`` as the first line of its description.

    A type that is one code span (``n : `int```) loses its backquotes instead. An unnamed item of a Returns
    or Yields section whose line is prose with code in it gets its first word as the type and the line
    as its description.

    Several docstrings use numpydoc's type slot for a short description. The site shows a type as code,
    where the backquotes of the prose would show as they are, so such an item's text moves to the
    description column (which renders Markdown).
    """
    lines = text.splitlines()
    out, section, base = [], None, ""
    for i, line in enumerate(lines):
        following = lines[i + 1] if i + 1 < len(lines) else ""
        if line.strip() and re.fullmatch(r"\s*-{3,}\s*", following):          # a numpydoc section title
            section, base = line.strip(), line[:len(line) - len(line.lstrip())]
        m = PROSE_TYPE.match(line)
        if not m and section in ("Returns", "Yields") and "`" in line and line.strip() \
                and line[:len(line) - len(line.lstrip())] == base:
            # an unnamed return whose "type" line is prose: its first word as the type, the line as description
            kind = re.match(r"[\w.\[\]]+", line.strip())
            if kind:
                out += [f"{base}{kind.group()}", f"{base}    {line.strip()}"]
                continue
        if not m:
            out.append(line)
            continue
        indent, kind = m.group(1), m.group(3).strip()
        if re.fullmatch(r"`[^`]+`", kind):           # a type written as code: plain text in the type cell
            out.append(f"{indent}{m.group(2)} : {kind.strip('`')}")
            continue
        body = re.match(r"\s*", following).group() if following.strip() and \
            len(following) - len(following.lstrip()) > len(indent) else indent + "    "
        out += [f"{indent}{m.group(2)}", f"{body}{m.group(3)}"]
    return "\n".join(out) + ("\n" if text.endswith("\n") else "")


def site_docstring(text: str) -> str:
    """The docstring as the site shows it (roles, double backticks and docs/ references rewritten)."""
    return link_doc_refs(prose_types_to_descriptions(DOUBLE_TICKS.sub(r"`\1`", strip_roles(text))))


def sentinel_default(default: str, module) -> str | None:
    """``_Default(DEFAULT_BUDGET)`` → ``20000`` (the constant's value), ``_Default("paper")`` → ``"paper"``."""
    m = SENTINEL.fullmatch(default)
    if not m:
        return None
    inner = m.group(1).strip()
    if inner.isidentifier() and module is not None and inner in module.members:
        try:
            value = module.members[inner].value
        except (AttributeError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            value = None
        if value is not None:
            return str(value)
    return inner


class RstRoles(griffe.Extension):
    """Rewrite every docstring griffe loads for the site, and show the sentinel defaults as their values."""

    def on_instance(self, *, node, obj, agent, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = site_docstring(obj.docstring.value)

    def on_package(self, *, pkg, **kwargs) -> None:
        def walk(obj):
            for member in list(obj.members.values()):
                if member.is_alias:
                    continue
                if member.is_function:
                    for p in member.parameters:
                        if p.default is not None:
                            shown = sentinel_default(str(p.default), member.module)
                            if shown is not None:
                                p.default = shown
                if member.is_module or member.is_class:
                    walk(member)
        walk(pkg)
