"""Optimisers: multi-objective Bees Algorithm, NSGA-II, epsilon-constraint IPOPT."""
from .compare import CompareResult, compare
from .result import OptimizeResult
from .runner import REF_POINT, load_run, optimize

__all__ = ["optimize", "compare", "load_run", "OptimizeResult", "CompareResult", "REF_POINT"]
