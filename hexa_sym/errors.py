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


class PoseOutsideDomainError(InvalidPoseError):
    """A pose outside the robot's domain: the platform centre on the base plane or on the other side of it
    than the robot's ``domain_side`` (z ≤ 0 for a robot above its base, z ≥ 0 for one hanging below it)."""


class InvalidOptionError(HexaError, ValueError):
    """An option (grid, branch, backend, ...) that hexa_sym does not know."""


class GridSizeError(InvalidOptionError):
    """A grid or orientation rule beyond the size limits (:mod:`hexa_sym.workspace.limits`), refused before
    anything is allocated."""


class CompilerUnavailableError(HexaError, RuntimeError):
    """No working C compiler: generated code cannot be built (the evaluator falls back to CasADi's VM)."""


class OutputPathError(HexaError, OSError):
    """An output path that cannot be used: an existing file, a path below a file, read-only, not creatable."""


class RunDirError(InvalidOptionError):
    """A run directory that cannot be used as asked (exists already, missing files, config mismatch)."""


class RunDirBusyError(RunDirError):
    """Another live process holds the run directory's lock."""


class CheckpointError(RunDirError):
    """A checkpoint that fails its format, checksum or signature check (or a damaged manifest)."""


class CheckpointMismatchError(CheckpointError):
    """A checkpoint written under another manifest (copied from another run directory)."""


class CheckpointKeyError(HexaError, RuntimeError):
    """The per-user key that signs checkpoints cannot be created, read or trusted."""


class CliError(HexaError, ValueError):
    """A command-line usage error, reported by ``hexa`` on one line with exit status 2."""


class SchedulerUnreachableError(HexaError, RuntimeError):
    """No Dask scheduler answered at the given address in time (start one, or fix the address)."""


class DaskUnavailableError(HexaError, ImportError):
    """dask.distributed is not installed (install the ``dask`` extra)."""
