"""The C toolchain: find a working compiler, its version, its default flags, and run it.

Environment
-----------
``CC``
    C compiler command (may include arguments, e.g. ``"ccache gcc"``); default: the first working
    one of ``cc``, ``gcc``, ``clang`` on ``PATH``.

Compile flags
-------------
The default is ``-O2 -fPIC -shared -fno-math-errno -ffp-contract=off`` for GCC and Clang (GCC also
gets ``-fno-semantic-interposition``, so calls inside the library are direct and inlinable):

* ``-O2`` rather than ``-O3``: CasADi's generated code is long straight-line code on which higher
  optimisation gains nothing at run time but costs compile time (GCC 12, measured: a 270 kB,
  12.9k-instruction CasADi function compiles in 1.1 / 1.9 / 2.1 s at ``-O1`` / ``-O2`` / ``-O3``, a
  3.2 MB, 137k-instruction one in 7.5 / 116 / 143 s, with the same run time at every level), and
  the Jacobi kernel of ``hexa_kernels.c`` is faster at ``-O2`` than at ``-O3`` (1.02 vs 1.17 us per
  6x6 call).  For big generated files pass ``file_cflags={"gen.c": ["-O1"]}``.
* no ``-march=native``: the binary would be specific to the CPU that built it, and a cache directory
  on a shared home (cluster nodes with different CPUs) would then crash other machines with illegal
  instructions, and it buys little (the kernel gets 1-8% faster here).  Pass it in ``cflags`` if
  wanted; the CPU model then enters the cache key.
* ``-ffp-contract=off``: no fused multiply-add contraction, so results are bit-reproducible across
  compilers and CPUs (GCC contracts by default wherever the target has FMA, e.g. on aarch64, which
  changes the last bits of every result).
* ``-fno-math-errno``: ``sqrt`` never sets ``errno`` (nobody reads it), which lets the compiler inline
  and vectorise it; it does not change any result.
"""
from __future__ import annotations

import ctypes
import logging
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
from typing import Sequence

from hexa_sym.errors import CompilerUnavailableError, HexaError

log = logging.getLogger(__name__)

__all__ = ["COMPILE_TIMEOUT", "CompilationError", "as_command", "compiler_version", "default_cflags",
           "find_compiler", "is_gnu_like", "library_suffix", "run_command"]

#: Seconds a single compiler invocation may take before it is killed.
COMPILE_TIMEOUT = 1800.0

_GNU_LIKE_FLAGS = ("-O2", "-fPIC", "-shared", "-fno-math-errno", "-ffp-contract=off")
_GENERIC_FLAGS = ("-O2", "-fPIC", "-shared")

_PROBE_SOURCE = "int hexa_sym_probe(int x) { return 2 * x + 1; }\n"

_lock = threading.Lock()
_compiler_cache: dict[tuple, tuple[str, ...]] = {}
_version_cache: dict[tuple[str, ...], str] = {}


class CompilationError(HexaError, RuntimeError):
    """The C compiler failed (or timed out) on the given sources; the message holds its output."""


def as_command(compiler: str | Sequence[str]) -> tuple[str, ...]:
    """A compiler command (string split like a shell, or a sequence) with its executable's absolute path."""
    if isinstance(compiler, (str, os.PathLike)):
        parts = shlex.split(os.fspath(compiler))
    else:
        parts = [os.fspath(p) for p in compiler]
    if not parts:
        raise CompilerUnavailableError("empty compiler command")
    exe = shutil.which(parts[0])
    if exe is None:
        raise CompilerUnavailableError(f"C compiler {parts[0]!r} not found on PATH")
    return (os.path.abspath(exe), *parts[1:])


def library_suffix() -> str:
    """File suffix of a shared library on this platform (".so", ".dylib" or ".dll")."""
    if sys.platform == "darwin":
        return ".dylib"
    if sys.platform.startswith(("win", "cygwin", "msys")):
        return ".dll"
    return ".so"


#: The compiler processes running now (any thread): :func:`kill_running` stops them on Ctrl-C.
_RUNNING: set = set()
#: Set by :func:`kill_running` until :func:`allow_running`: no new compiler process starts meanwhile.
_STOPPED = [False]


def run_command(cmd: Sequence[str], cwd: str | os.PathLike | None = None,
         timeout: float = COMPILE_TIMEOUT) -> subprocess.CompletedProcess:
    """Run ``cmd`` (no shell) capturing its text output; the one place the toolchain starts processes.

    The command runs in a process group of its own (POSIX), so that a timeout or Ctrl-C kills the compiler
    driver and the passes it started (``cc1``, ``as``, ``ld``), which would otherwise hold the output pipes
    open until they finish.
    """
    posix = os.name == "posix"
    with subprocess.Popen(list(cmd), cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          errors="replace", start_new_session=posix) as proc:
        _RUNNING.add(proc)
        try:
            if _STOPPED[0]:          # Ctrl-C while this one was starting
                raise KeyboardInterrupt
            out, err = proc.communicate(timeout=timeout)
        except BaseException:        # a timeout, or Ctrl-C in this thread: the compiler goes too
            _kill(proc)
            proc.wait()
            raise
        finally:
            _RUNNING.discard(proc)
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def _kill(proc) -> None:
    """Kill ``proc`` and its process group (the compiler's passes)."""
    try:
        if os.name == "posix":
            os.killpg(proc.pid, signal.SIGKILL)
        else:                        # pragma: no cover - Windows
            proc.kill()
    except OSError:
        pass


def allow_running() -> None:
    """Let :func:`run_command` start processes again (at the start of a build)."""
    _STOPPED[0] = False


def kill_running() -> None:
    """Kill every compiler process :func:`run_command` started that still runs, and start no new one until
    :func:`allow_running` (after Ctrl-C: the compiler threads would otherwise run to their end)."""
    _STOPPED[0] = True
    for proc in list(_RUNNING):
        _kill(proc)


def compiler_version(compiler: str | Sequence[str] | None = None) -> str:
    """Output of ``COMPILER --version`` (cached per compiler command).

    Parameters
    ----------
    compiler : str or sequence of str, optional
        Compiler command; default :func:`find_compiler`.

    Returns
    -------
    str
        The stripped standard output and error of ``--version`` ("" if the compiler does not
        understand the option).
    """
    cmd = find_compiler() if compiler is None else as_command(compiler)
    with _lock:
        if cmd in _version_cache:
            return _version_cache[cmd]
    try:
        proc = run_command([*cmd, "--version"], timeout=60)
        text = (proc.stdout + proc.stderr).strip() if proc.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        text = ""
    with _lock:
        _version_cache[cmd] = text
    return text


def is_gnu_like(version_text: str) -> bool:
    t = version_text.lower()
    return any(word in t for word in ("gcc", "clang", "free software foundation", "llvm"))


def default_cflags(compiler: str | Sequence[str] | None = None) -> list[str]:
    """Default compile-and-link flags for ``compiler`` (see the module docstring for the choice).

    Parameters
    ----------
    compiler : str or sequence of str, optional
        Compiler command; default :func:`find_compiler`.

    Returns
    -------
    list of str
        ``-O2 -fPIC -shared -fno-math-errno -ffp-contract=off`` for GCC/Clang-like compilers (plus
        ``-fno-semantic-interposition`` for GCC), ``-O2 -fPIC -shared`` otherwise.
    """
    version = compiler_version(compiler)
    if not is_gnu_like(version):
        return list(_GENERIC_FLAGS)
    flags = list(_GNU_LIKE_FLAGS)
    if "clang" not in version.lower():
        # GCC: calls between functions of the library (the batch loop -> generated core, casadi_sq, the
        # kernels) are otherwise made through the PLT and never inlined, because -fPIC lets another
        # library interpose them; nobody does, and this is worth ~10 % of the batch evaluation
        # (measured in benchmarks/bench_evaluator.py). Clang already behaves this way.
        flags.append("-fno-semantic-interposition")
    return flags


def _probe(cmd: tuple[str, ...]) -> str | None:
    """Build and load a one-function shared library with ``cmd``; None if fine, else the reason."""
    flags = list(_GNU_LIKE_FLAGS if is_gnu_like(compiler_version(cmd)) else _GENERIC_FLAGS)
    with tempfile.TemporaryDirectory(prefix="hexa_sym_cc_probe_") as tmp:
        src = os.path.join(tmp, "probe.c")
        out = os.path.join(tmp, "probe" + library_suffix())
        with open(src, "w", encoding="utf-8") as fh:
            fh.write(_PROBE_SOURCE)
        try:
            proc = run_command([*cmd, *flags, "-o", out, "probe.c"], cwd=tmp, timeout=120)
        except (OSError, subprocess.SubprocessError) as exc:
            return f"cannot run: {exc}"
        if proc.returncode != 0 or not os.path.exists(out):
            return f"exit status {proc.returncode}: {(proc.stderr or proc.stdout).strip()[:2000]}"
        try:
            lib = ctypes.CDLL(out)
            fn = lib.hexa_sym_probe
            fn.restype = ctypes.c_int
            fn.argtypes = [ctypes.c_int]
            if fn(20) != 41:
                return "the probe library returned a wrong result"
        except OSError as exc:
            return f"the probe library does not load: {exc}"
    return None


def find_compiler(*, refresh: bool = False) -> tuple[str, ...]:
    """Find a working C compiler.

    ``$CC`` is used if set (and must work); otherwise the first of ``cc``, ``gcc``, ``clang`` on
    ``PATH`` that compiles, links and loads a tiny shared library.  The answer is cached per
    ``$CC``/``$PATH`` value for the lifetime of the process.

    Parameters
    ----------
    refresh : bool, default False
        Ignore the cached answer and probe again.

    Returns
    -------
    tuple of str
        The compiler command: absolute path of the executable followed by any arguments from ``$CC``.

    Raises
    ------
    CompilerUnavailableError
        No working compiler (or ``$CC`` is set to one that does not work).
    """
    env_cc = os.environ.get("CC", "").strip()
    key = (env_cc, os.environ.get("PATH", ""))
    with _lock:
        if not refresh and key in _compiler_cache:
            return _compiler_cache[key]
    reasons = []
    candidates = [env_cc] if env_cc else ["cc", "gcc", "clang"]
    for cand in candidates:
        try:
            cmd = as_command(cand)
        except CompilerUnavailableError as exc:
            reasons.append(str(exc))
            continue
        why = _probe(cmd)
        if why is None:
            log.debug("using C compiler %s", " ".join(cmd))
            with _lock:
                _compiler_cache[key] = cmd
            return cmd
        reasons.append(f"{' '.join(cmd)}: {why}")
    source = "$CC" if env_cc else "cc, gcc, clang on PATH"
    raise CompilerUnavailableError(
        f"no working C compiler ({source}): " + "; ".join(reasons)
        + ". Install gcc or clang, or set CC to a working compiler.")

