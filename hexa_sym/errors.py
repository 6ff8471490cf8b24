"""Exception types of hexa_sym.

Every exception says what is wrong and what to change. All input errors derive from
:class:`ValueError` so that generic callers can catch them the usual way.
"""


class HexaError(Exception):
    """Base class of every hexa_sym-specific exception."""


class InvalidDesignError(HexaError, ValueError):
    """A design vector that does not describe a buildable Hexa (bad length, angle, or geometry)."""


class InvalidPoseError(HexaError, ValueError):
    """A pose array of the wrong shape or with non-finite entries."""


class InvalidOptionError(HexaError, ValueError):
    """An option (grid, branch, backend, ...) that hexa_sym does not know."""


class CompilerUnavailableError(HexaError, RuntimeError):
    """No working C compiler: generated code cannot be built (the evaluator falls back to CasADi's VM)."""


class SchedulerUnreachableError(HexaError, RuntimeError):
    """No Dask scheduler answered at the given address in time (start one, or fix the address)."""


class DaskUnavailableError(HexaError, ImportError):
    """dask.distributed is not installed (install the ``dask`` extra)."""
