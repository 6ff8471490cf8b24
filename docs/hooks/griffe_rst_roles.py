"""Griffe extension of the docs build: Sphinx roles in docstrings rendered as plain code.

The package's numpydoc docstrings use Sphinx roles (:func:`hexa_sym.make_grid`, :class:`~x.y.Z`) for
readers of the source and of ``help()``. Markdown does not know them, so this extension rewrites each
role to an inline code span of the name (the last component for a ``~`` target, as Sphinx shows it).
Loaded by mkdocstrings (mkdocs.yml, ``extensions:``).
"""
from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|obj|exc|const|ref|term):`(~?)([^`<]+?)(?:\s*<[^>]*>)?`")


def strip_roles(text: str) -> str:
    """``:func:`~a.b.c``` → ```c```, ``:class:`a.B``` → ```a.B```."""
    return ROLE.sub(lambda m: f"`{m.group(2).rsplit('.', 1)[-1] if m.group(1) else m.group(2)}`", text)


class RstRoles(griffe.Extension):
    """Replace Sphinx roles by code spans in every docstring griffe loads."""

    def on_instance(self, *, node, obj, agent, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = strip_roles(obj.docstring.value)
