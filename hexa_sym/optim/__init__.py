"""Optimisers: multi-objective Bees Algorithm, pymoo's peers, epsilon-constraint IPOPT; their comparison.

The names below load on first use, so that ``hexa_sym.optim.algorithms`` (the registry of algorithm names,
used to build the command line) imports without pymoo. ``hexa_sym.optim.compare`` is the function
:func:`~hexa_sym.optim.compare.compare`, as it always was; the module of the same name is
``importlib.import_module("hexa_sym.optim.compare")``.
"""
import importlib
import sys
import types

_LAZY = {
    "optimize": "runner", "load_run": "runner", "REF_POINT": "runner",
    "compare": "compare", "CompareResult": "compare",
    "OptimizeResult": "result",
}

__all__ = ["optimize", "compare", "load_run", "OptimizeResult", "CompareResult", "REF_POINT"]


def __getattr__(name):
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{mod}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


class _Package(types.ModuleType):
    """Keeps ``compare`` the function even after the import system records the submodule of that name."""

    @property
    def compare(self):
        return importlib.import_module(f"{__name__}.compare").compare

    @compare.setter
    def compare(self, value):
        pass                     # the import system setting the submodule: the name stays the function


sys.modules[__name__].__class__ = _Package
