"""Run-time choice of the SIMD level of the compiled kernels across poses (``codegen/hexa_simd.h``).

The batch loops evaluate the generated pose function and the inverse condition numbers on blocks of
poses, one pose per SIMD lane: 8 lanes with AVX2 (``"avx2"``), 16 with AVX-512 (``"avx512"``), or pose
by pose (``"off"``, the scalar path). ``"auto"`` (the default) takes the best level that the library was
compiled with and the CPU supports. Every level gives bitwise the same results; the choice only changes
the speed. The environment variable ``HEXA_SYM_SIMD`` (one of :data:`MODES`) sets the level of each
library when it is loaded; :meth:`SimdSwitch.set` changes it afterwards (for instance to time the
scalar path against the SIMD one in one run).
"""
from __future__ import annotations

import logging
import os
import platform
import weakref

from hexa_sym.errors import CompilerUnavailableError, InvalidOptionError

log = logging.getLogger(__name__)

__all__ = ["ENV_VAR", "MODES", "SimdSwitch", "set_all", "simd_file_cflags"]

#: Environment variable read when a compiled library is loaded.
ENV_VAR = "HEXA_SYM_SIMD"
#: Accepted levels.
MODES = ("auto", "off", "avx2", "avx512")
_CODE = {"auto": -1, "off": 0, "avx2": 2, "avx512": 3}
_NAME = {v: k for k, v in _CODE.items()}
#: Extra flags of the per-level translation units (GCC / Clang on x86-64).
_LEVEL_FLAGS = {"avx2": ["-mavx2", "-mfma", "-Wno-psabi"], "avx512": ["-mavx512f", "-Wno-psabi"]}


def simd_file_cflags(prefix: str) -> dict[str, list[str]]:
    """``file_cflags`` for :func:`hexa_sym.compiled.compile.build_shared_library`.

    Parameters
    ----------
    prefix : str
        Prefix of the per-level source files (``"hexa"``: ``hexa_simd_avx2.c``, ``hexa_simd_avx512.c``).

    Returns
    -------
    dict
        File name -> extra flags; empty (the per-level files then build as stubs and only ``"off"``
        is available) unless the machine is x86-64 and the compiler GCC- or Clang-like.
    """
    from hexa_sym.compiled.toolchain import compiler_version, find_compiler, is_gnu_like
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return {}
    try:
        if not is_gnu_like(compiler_version(find_compiler())):
            return {}
    except CompilerUnavailableError:
        return {}
    return {f"{prefix}_simd_{lvl}.c": flags for lvl, flags in _LEVEL_FLAGS.items()}


def _check(mode: str) -> str:
    if mode not in MODES:
        raise InvalidOptionError(f"simd must be one of {MODES}, got {mode!r}")
    return mode


class SimdSwitch:
    """The SIMD level of one loaded library (its ``<prefix>_simd_*`` functions).

    Parameters
    ----------
    lib : ctypes.CDLL
        The loaded library.
    prefix : str
        Prefix of its C functions (``"hexa"``).
    """

    def __init__(self, lib, prefix: str):
        self.name = os.path.basename(getattr(lib, "_name", "") or prefix)
        self._set = getattr(lib, f"{prefix}_simd_set")
        self._get = getattr(lib, f"{prefix}_simd_get")
        self._avail = getattr(lib, f"{prefix}_simd_available")
        self._width = getattr(lib, f"{prefix}_simd_width")
        env = os.environ.get(ENV_VAR, "auto").strip().lower() or "auto"
        if env not in MODES:
            raise InvalidOptionError(f"{ENV_VAR}={env!r} is not a SIMD level; set it to one of {MODES} or unset it")
        if self._set(_CODE[env]) < 0:
            log.warning("%s=%s is not available here (compiled levels and CPU: %s); using 'auto'",
                        ENV_VAR, env, ", ".join(self.available()))
            self._set(_CODE["auto"])
        _LOADED.add(self)

    def available(self) -> tuple[str, ...]:
        """The levels this library was compiled with and the CPU supports (``"off"`` always)."""
        return tuple(m for m in MODES[1:] if self._avail(_CODE[m]))

    @property
    def mode(self) -> str:
        """The level in use (never ``"auto"``: the level it resolved to)."""
        return _NAME[self._get()]

    @property
    def width(self) -> int:
        """Poses per block at the level in use (1 for ``"off"``)."""
        return int(self._width())

    def set(self, mode: str) -> str:
        """Use level ``mode`` (one of :data:`MODES`) from now on; returns the level in use.

        Raises
        ------
        InvalidOptionError
            for an unknown level, or one this library or CPU does not have (see :meth:`available`).
        """
        _check(mode)
        if self._set(_CODE[mode]) < 0:
            raise InvalidOptionError(f"simd={mode!r} is not available here (have: {', '.join(self.available())}); "
                                     "use 'auto' or 'off'")
        return self.mode


_LOADED: "weakref.WeakSet[SimdSwitch]" = weakref.WeakSet()


def set_all(mode: str) -> dict[str, str]:
    """Set level ``mode`` in every compiled library loaded so far (the Hexa's and each robot's).

    Parameters
    ----------
    mode : one of :data:`MODES`

    Returns
    -------
    dict
        Library file name -> the level now in use there.

    Raises
    ------
    InvalidOptionError
        for an unknown level, or one a loaded library or the CPU does not have.
    """
    _check(mode)
    return {sw.name: sw.set(mode) for sw in list(_LOADED)}
