"""Optimisers: multi-objective Bees Algorithm, pymoo's peers, epsilon-constraint IPOPT; their comparison.

Three subpackages, imports pointing down the list:

- :mod:`hexa_sym.optim.algorithms`: the registry of algorithms (``ALGORITHMS``, one typed options class
  per algorithm) and the algorithms themselves: the Bees Algorithm (``moba``), the pymoo peers
  (``peers``), the ε-constraint sweep (``eps_ipopt``).
- :mod:`hexa_sym.optim.runs`: :func:`optimize`, the ask/tell loop, run directories and checkpoints, the
  run files, the result type.
- :mod:`hexa_sym.optim.benchmark`: the metrics, :func:`compare` with its report and plots, reference fronts.

The names below load on first use, so that ``hexa_sym.optim.algorithms`` (the registry, used to build the
command line) imports without pymoo.
"""
import importlib

_LAZY = {
    "optimize": "runs.runner", "load_run": "runs.runner", "REF_POINT": "benchmark.metrics",
    "compare": "benchmark.compare", "CompareResult": "benchmark.compare",
    "OptimizeResult": "runs.result",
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
