"""Cached compilation of C sources (CasADi-generated code plus hand-written kernels) into a shared library.

The library is stored in a per-user cache directory and reused by every later process that asks for
the same build.  A build is identified by a SHA-256 over everything that determines the binary: the
text of every source and extra file, the compiler (path and ``--version`` output), the flags, the
CasADi version, and the platform (OS, machine, C library; plus the CPU model when a ``-march=native``
style flag makes the binary CPU-specific).

Concurrency and integrity
-------------------------
Several processes may build the same library at the same time (e.g. the workers of a parallel
optimisation starting together) and nobody may ever load a half-written file:

* each build runs in its own temporary folder inside the cache directory, so the final step is an
  ``os.replace`` (an atomic rename on the same file system) of a complete file;
* the library file is named after its own SHA-256 (``NAME-KEY-DIGEST.so``), so a path never changes
  content, and a process that already ``dlopen``-ed it is never affected by a rebuild;
* a small JSON sidecar ``NAME-KEY.json`` (key, digest, sizes, ...) is the commit record.  It is
  written to a temporary file and renamed into place *after* the library, so whenever it exists it
  names a complete file;
* on every cache hit the digest of the library is recomputed and compared with the sidecar; a
  corrupt, truncated or replaced file is logged and rebuilt (and :func:`load_library` checks the
  digest that the file name carries);
* an advisory lock (``fcntl.flock``, where available) makes concurrent builders of the same key
  wait for the first one instead of compiling in parallel; it is only an optimisation, correctness
  rests on the atomic renames.

Environment
-----------
``HEXA_SYM_CACHE_DIR``
    Cache directory (default ``$XDG_CACHE_HOME/hexa_sym``, else ``~/.cache/hexa_sym``).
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

import contextlib
import ctypes
import functools
import hashlib
import json
import logging
import os
import pathlib
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Iterator, Mapping, Sequence

from .errors import CompilerUnavailableError, HexaError

log = logging.getLogger(__name__)

__all__ = [
    "CACHE_DIR_ENV",
    "CompilationError",
    "build_shared_library",
    "cache_dir",
    "compiler_version",
    "default_cflags",
    "find_compiler",
    "load_library",
]

#: Environment variable overriding the cache directory.
CACHE_DIR_ENV = "HEXA_SYM_CACHE_DIR"

#: Version of the cache layout and key format; bump to invalidate every cached library.
CACHE_FORMAT = 1

#: Seconds a single compiler invocation may take before it is killed.
COMPILE_TIMEOUT = 1800.0

_GNU_LIKE_FLAGS = ("-O2", "-fPIC", "-shared", "-fno-math-errno", "-ffp-contract=off")
_GENERIC_FLAGS = ("-O2", "-fPIC", "-shared")
_NATIVE_FLAG = re.compile(r"^-m(arch|cpu|tune)=native$")
_SAFE_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+-]*$")
#: Suffixes of the files in ``sources`` that are put on the compiler command line (others: headers).
COMPILED_SUFFIXES = (".c", ".cc", ".cpp", ".cxx", ".s", ".S")

_PROBE_SOURCE = "int hexa_sym_probe(int x) { return 2 * x + 1; }\n"

#: Use the advisory build lock (tests switch it off to exercise truly concurrent builds).
_USE_BUILD_LOCK = True

_lock = threading.Lock()
_compiler_cache: dict[tuple, tuple[str, ...]] = {}
_version_cache: dict[tuple[str, ...], str] = {}


class CompilationError(HexaError, RuntimeError):
    """The C compiler failed (or timed out) on the given sources; the message holds its output."""


# --------------------------------------------------------------------------------------------
# Compiler detection
# --------------------------------------------------------------------------------------------

def _as_command(compiler: str | Sequence[str]) -> tuple[str, ...]:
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


def _library_suffix() -> str:
    if sys.platform == "darwin":
        return ".dylib"
    if sys.platform.startswith(("win", "cygwin", "msys")):
        return ".dll"
    return ".so"


def _run(cmd: Sequence[str], cwd: str | os.PathLike | None = None,
         timeout: float = COMPILE_TIMEOUT) -> subprocess.CompletedProcess:
    return subprocess.run(list(cmd), cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, errors="replace", timeout=timeout, check=False)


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
    cmd = find_compiler() if compiler is None else _as_command(compiler)
    with _lock:
        if cmd in _version_cache:
            return _version_cache[cmd]
    try:
        proc = _run([*cmd, "--version"], timeout=60)
        text = (proc.stdout + proc.stderr).strip() if proc.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        text = ""
    with _lock:
        _version_cache[cmd] = text
    return text


def _is_gnu_like(version_text: str) -> bool:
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
    if not _is_gnu_like(version):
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
    flags = list(_GNU_LIKE_FLAGS if _is_gnu_like(compiler_version(cmd)) else _GENERIC_FLAGS)
    with tempfile.TemporaryDirectory(prefix="hexa_sym_cc_probe_") as tmp:
        src = os.path.join(tmp, "probe.c")
        out = os.path.join(tmp, "probe" + _library_suffix())
        with open(src, "w", encoding="utf-8") as fh:
            fh.write(_PROBE_SOURCE)
        try:
            proc = _run([*cmd, *flags, "-o", out, "probe.c"], cwd=tmp, timeout=120)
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
            cmd = _as_command(cand)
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


# --------------------------------------------------------------------------------------------
# Cache directory and key
# --------------------------------------------------------------------------------------------

def cache_dir() -> pathlib.Path:
    """The cache directory (not created).

    Returns
    -------
    pathlib.Path
        ``$HEXA_SYM_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/hexa_sym``, else
        ``~/.cache/hexa_sym``.
    """
    env = os.environ.get(CACHE_DIR_ENV)
    if env:
        return pathlib.Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = pathlib.Path(xdg).expanduser() if xdg else pathlib.Path.home() / ".cache"
    return base / "hexa_sym"


@functools.lru_cache(maxsize=None)
def _casadi_version() -> str:
    try:
        import casadi  # noqa: PLC0415 - optional, only to version the cache key
    except Exception:  # pragma: no cover - casadi is a dependency, but the key must not fail
        return "unavailable"
    return str(getattr(casadi, "__version__", "unknown"))


def _cpu_model() -> str:
    """A description of the CPU, for keys of CPU-specific (-march=native) builds."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            info = fh.read()
        fields = {}
        for line in info.splitlines():
            k, _, v = line.partition(":")
            k = k.strip().lower()
            if k in ("model name", "flags", "features", "cpu part", "cpu implementer") and k not in fields:
                fields[k] = " ".join(v.split())
        if fields:
            return json.dumps(fields, sort_keys=True)
    except OSError:
        pass
    return f"{platform.processor()}|{platform.machine()}"


def _check_file_name(fname: str, what: str) -> None:
    if not isinstance(fname, str) or not _SAFE_NAME.match(fname) or fname in (".", ".."):
        raise ValueError(f"{what} {fname!r}: must be a plain file name (letters, digits, _ . + -)")


def _build_key(sources: Mapping[str, str], extra_files: Mapping[str, str], name: str,
               cmd: tuple[str, ...], flags: list[str], ldlibs: list[str],
               file_cflags: Mapping[str, list[str]]) -> tuple[str, dict]:
    """Return the hex SHA-256 identifying the build, and the description that was hashed."""
    all_flags = [*flags, *(f for extra in file_cflags.values() for f in extra)]
    native = any(_NATIVE_FLAG.match(f) for f in all_flags)
    desc = {
        "format": CACHE_FORMAT,
        "name": name,
        "sources": {k: hashlib.sha256(v.encode("utf-8")).hexdigest() for k, v in sorted(sources.items())},
        "extra_files": {k: hashlib.sha256(v.encode("utf-8")).hexdigest()
                        for k, v in sorted(extra_files.items())},
        "compiler": list(cmd),
        "compiler_version": compiler_version(cmd),
        "cflags": list(flags),
        "ldlibs": list(ldlibs),
        "file_cflags": {k: list(v) for k, v in sorted(file_cflags.items())},
        "casadi": _casadi_version(),
        "platform": [sys.platform, platform.machine(), *platform.libc_ver(), platform.system()],
        "cpu": _cpu_model() if native else None,
    }
    blob = json.dumps(desc, sort_keys=True, separators=(",", ":")).encode("utf-8")
    return hashlib.sha256(blob).hexdigest(), desc


def _sha256_file(path: pathlib.Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _verified_entry(sidecar: pathlib.Path, key: str, quiet: bool = False) -> pathlib.Path | None:
    """The cached library described by ``sidecar`` if it exists and matches, else None.

    A sidecar that exists but does not match (unreadable, wrong key, missing or corrupt library) is
    logged as a warning (at debug level if ``quiet``).
    """
    warn = log.debug if quiet else log.warning
    try:
        raw = sidecar.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except OSError as exc:
        warn("cannot read cache record %s (%s); rebuilding", sidecar, exc)
        return None
    try:
        meta = json.loads(raw)
        lib = sidecar.parent / meta["library"]
        if meta["key"] != key or pathlib.Path(meta["library"]).name != meta["library"]:
            raise ValueError("record does not match this build")
        size = lib.stat().st_size
        if size != meta["size"]:
            raise ValueError(f"size {size} bytes, recorded {meta['size']}")
        digest = _sha256_file(lib)
        if digest != meta["sha256"]:
            raise ValueError(f"sha256 {digest[:16]}..., recorded {meta['sha256'][:16]}...")
    except FileNotFoundError:
        warn("cached library named by %s is missing; rebuilding", sidecar)
        return None
    except (ValueError, KeyError, TypeError, OSError) as exc:
        warn("cached library for %s is corrupt or stale (%s); rebuilding", sidecar.name, exc)
        return None
    return lib


@contextlib.contextmanager
def _build_lock(path: pathlib.Path, timeout: float) -> Iterator[None]:
    """Advisory exclusive lock on ``path`` (best effort: no-op where fcntl is unavailable)."""
    try:
        import fcntl  # noqa: PLC0415 - POSIX only
    except ImportError:  # pragma: no cover - Windows
        fcntl = None
    if fcntl is None or not _USE_BUILD_LOCK:
        yield
        return
    try:
        fh = open(path, "a+b")  # noqa: SIM115 - closed below
    except OSError as exc:
        log.debug("no build lock %s (%s)", path, exc)
        yield
        return
    locked = False
    try:
        deadline = time.monotonic() + timeout
        delay = 0.01
        while True:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                locked = True
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    log.warning("build lock %s still held after %.0f s; building anyway", path, timeout)
                    break
                time.sleep(delay)
                delay = min(delay * 2, 0.5)
            except OSError as exc:  # e.g. a file system without locks
                log.debug("cannot lock %s (%s); building without the lock", path, exc)
                break
        yield
    finally:
        if locked:
            with contextlib.suppress(OSError):
                fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
        fh.close()


def _write_atomic(path: pathlib.Path, text: str, tmp_dir: pathlib.Path) -> None:
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".json", dir=tmp_dir)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        with contextlib.suppress(OSError):
            os.chmod(tmp, 0o644)  # mkstemp makes it 0600; the library next to it is world-readable
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _remove_stale_temp_dirs(root: pathlib.Path, max_age: float = 24 * 3600.0) -> None:
    """Remove build folders left behind by killed processes (older than ``max_age`` seconds)."""
    now = time.time()
    try:
        entries = list(root.glob(".build-*"))
    except OSError:
        return
    for entry in entries:
        try:
            if now - entry.stat().st_mtime > max_age:
                shutil.rmtree(entry, ignore_errors=True)
        except OSError:
            pass


# --------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------

def build_shared_library(sources: Mapping[str, str], *, name: str,
                         extra_files: Mapping[str, str] = (),
                         cflags: Sequence[str] | None = None,
                         compiler: str | Sequence[str] | None = None,
                         ldlibs: Sequence[str] = ("-lm",),
                         file_cflags: Mapping[str, Sequence[str]] = ()) -> pathlib.Path:
    """Compile C sources into a shared library, or return the cached one.

    Parameters
    ----------
    sources : mapping of str to str
        File name -> source text.  Files ending in one of :data:`COMPILED_SUFFIXES` (``.c`` ...)
        are compiled and linked into the library; the others (headers) are only written next to
        them, like ``extra_files``.
    name : str
        Base name of the library file (letters, digits, ``_ . + -``).
    extra_files : mapping of str to str, optional
        File name -> text of files written next to the sources but not compiled (headers).
    cflags : sequence of str, optional
        Compile-and-link flags, replacing :func:`default_cflags` (so they must include ``-shared``
        and ``-fPIC`` or the platform's equivalent).
    compiler : str or sequence of str, optional
        Compiler command; default :func:`find_compiler`.
    ldlibs : sequence of str, default ("-lm",)
        Libraries, placed after the sources on the command line.
    file_cflags : mapping of str to sequence of str, optional
        Extra flags for single source files, appended after ``cflags`` when that file is compiled
        (a later ``-O`` wins with GCC and Clang), e.g. ``{"model_gen.c": ["-O1"]}``: a 3.2 MB
        CasADi-generated file takes 7.5 s at ``-O1`` but 116 s at ``-O2`` (GCC 12) and runs equally
        fast.  With several compiled files or any ``file_cflags``, every file is compiled to an
        object file on its own, in parallel, and the objects are then linked.

    Returns
    -------
    pathlib.Path
        Path of the library in the cache directory; the file at that path never changes content.

    Raises
    ------
    CompilerUnavailableError
        No working C compiler.
    CompilationError
        The compiler failed or timed out; the message holds its command line and output.
    ValueError
        No file to compile, or a file name that is not a plain file name.
    OSError
        The cache directory cannot be created or written.
    """
    if not isinstance(name, str) or not _SAFE_NAME.match(name):
        raise ValueError(f"library name {name!r}: must be letters, digits, _ . + -")
    sources = dict(sources)
    extra_files = dict(extra_files) if extra_files else {}
    if not any(f.endswith(COMPILED_SUFFIXES) for f in sources):
        raise ValueError("build_shared_library needs at least one source file to compile (.c, ...)")
    for fname in sources:
        _check_file_name(fname, "source file name")
    for fname in extra_files:
        _check_file_name(fname, "extra file name")
    file_cflags = dict(file_cflags) if file_cflags else {}
    unknown = set(file_cflags) - {f for f in sources if f.endswith(COMPILED_SUFFIXES)}
    if unknown:
        raise ValueError(f"file_cflags for files that are not compiled sources: {sorted(unknown)}")
    for fname, extra in file_cflags.items():
        if isinstance(extra, str) or not all(isinstance(f, str) for f in extra):
            raise TypeError(f"file_cflags[{fname!r}] must be a sequence of str, not {extra!r}")
    file_cflags = {k: list(v) for k, v in file_cflags.items()}
    clash = set(sources) & set(extra_files)
    if clash:
        raise ValueError(f"file names given both as sources and extra files: {sorted(clash)}")
    for fname, text in [*sources.items(), *extra_files.items()]:
        if not isinstance(text, str):
            raise TypeError(f"content of {fname!r} must be str, not {type(text).__name__}")

    cmd = find_compiler() if compiler is None else _as_command(compiler)
    flags = list(default_cflags(cmd) if cflags is None else cflags)
    libs = list(ldlibs)
    key, desc = _build_key(sources, extra_files, name, cmd, flags, libs, file_cflags)
    stem = f"{name}-{key[:24]}"

    root = cache_dir()
    root.mkdir(parents=True, exist_ok=True)
    sidecar = root / f"{stem}.json"

    lib = _verified_entry(sidecar, key)
    if lib is not None:
        log.debug("cache hit %s", lib)
        return lib

    with _build_lock(root / f"{stem}.lock", timeout=COMPILE_TIMEOUT + 60.0):
        # another process may have finished the same build while we waited for the lock
        if sidecar.exists():
            lib = _verified_entry(sidecar, key, quiet=True)
            if lib is not None:
                log.debug("cache hit %s (built by another process)", lib)
                return lib
        _remove_stale_temp_dirs(root)
        return _compile_into_cache(sources, extra_files, cmd, flags, libs, file_cflags, key, desc,
                                   root, stem, sidecar)


def _run_compiler(argv: list[str], cwd: pathlib.Path, stem: str, what: str) -> str:
    """Run one compiler command; return its stderr (warnings), raise CompilationError on failure."""
    try:
        proc = _run(argv, cwd=cwd)
    except subprocess.TimeoutExpired as exc:
        raise CompilationError(
            f"compiling {stem} timed out after {COMPILE_TIMEOUT:.0f} s: {' '.join(argv)}") from exc
    except OSError as exc:
        raise CompilerUnavailableError(f"cannot run the C compiler {argv[0]}: {exc}") from exc
    if proc.returncode != 0:
        output = "\n".join(t for t in (proc.stderr.strip(), proc.stdout.strip()) if t)
        raise CompilationError(
            f"compiling {stem} failed ({what}, exit status {proc.returncode}): {' '.join(argv)}\n"
            f"{output[-20000:]}")
    return proc.stderr.strip()


def _compile_into_cache(sources: dict[str, str], extra_files: dict[str, str], cmd: tuple[str, ...],
                        flags: list[str], libs: list[str], file_cflags: dict[str, list[str]],
                        key: str, desc: dict, root: pathlib.Path, stem: str,
                        sidecar: pathlib.Path) -> pathlib.Path:
    suffix = _library_suffix()
    build = pathlib.Path(tempfile.mkdtemp(prefix=f".build-{stem}-", dir=root))
    try:
        for fname, text in [*sources.items(), *extra_files.items()]:
            (build / fname).write_text(text, encoding="utf-8")
        out_name = f"out{suffix}"
        compiled = [f for f in sources if f.endswith(COMPILED_SUFFIXES)]
        n_bytes = sum(len(sources[f]) for f in compiled)
        log.info("compiling %s (%d source file(s), %.0f kB) with %s %s", stem, len(compiled),
                 n_bytes / 1e3, " ".join(cmd), " ".join(flags))
        t0 = time.perf_counter()
        messages = []
        if len(compiled) == 1 and not file_cflags:
            argv = [*cmd, *flags, "-o", out_name, *compiled, *libs]
            messages.append(_run_compiler(argv, build, stem, compiled[0]))
        else:
            # one object per source, in parallel (subprocess waits release the GIL), then link
            jobs = [([*cmd, *flags, *file_cflags.get(f, []), "-c", "-o", f"{f}.o", f], f) for f in compiled]
            workers = max(1, min(len(jobs), os.cpu_count() or 1))
            with ThreadPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(_run_compiler, argv, build, stem, f) for argv, f in jobs]
                messages += [fut.result() for fut in futures]  # re-raises the first failure
            argv = [*cmd, *flags, "-o", out_name, *(f"{f}.o" for f in compiled), *libs]
            messages.append(_run_compiler(argv, build, stem, "link"))
        elapsed = time.perf_counter() - t0
        out = build / out_name
        if not out.is_file():
            raise CompilationError(f"compiling {stem}: the compiler produced no {out_name}")
        text = "\n".join(m for m in messages if m)
        if text:
            log.debug("compiler messages for %s:\n%s", stem, text[-5000:])
        digest = _sha256_file(out)
        size = out.stat().st_size
        lib_name = f"{stem}-{digest[:16]}{suffix}"
        lib = root / lib_name
        os.replace(out, lib)  # atomic; a same-named file has the same content
        meta = {
            "key": key,
            "library": lib_name,
            "sha256": digest,
            "size": size,
            "source_bytes": {k: len(v.encode("utf-8")) for k, v in sources.items()},
            "extra_file_bytes": {k: len(v.encode("utf-8")) for k, v in extra_files.items()},
            "compile_seconds": round(elapsed, 3),
            "built_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "build": desc,
        }
        _write_atomic(sidecar, json.dumps(meta, indent=1, sort_keys=True), root)
        log.info("compiled %s in %.2f s -> %s (%d bytes)", stem, elapsed, lib, size)
        return lib
    finally:
        shutil.rmtree(build, ignore_errors=True)


_CACHED_LIB = re.compile(r"^.+-[0-9a-f]{24}-(?P<digest>[0-9a-f]{16})\.(so|dylib|dll)$")


def load_library(path: str | os.PathLike, *, verify: bool = True) -> ctypes.CDLL:
    """Load a shared library built by :func:`build_shared_library`.

    Parameters
    ----------
    path : str or path-like
        Path of the library.
    verify : bool, default True
        For a file named like a cache entry (``NAME-KEY-DIGEST.so``), check that its SHA-256 still
        starts with ``DIGEST`` before loading it.

    Returns
    -------
    ctypes.CDLL
        The loaded library (declare ``argtypes``/``restype`` of the functions before calling them).

    Raises
    ------
    CompilationError
        The cached file was damaged after it was built (call :func:`build_shared_library` again:
        it detects this and rebuilds).
    OSError
        The file does not exist or is not a loadable library for this process.
    """
    path = os.path.abspath(os.fspath(path))
    if not os.path.isfile(path):
        raise FileNotFoundError(f"shared library {path} does not exist")
    match = _CACHED_LIB.match(os.path.basename(path))
    if verify and match:
        digest = _sha256_file(pathlib.Path(path))
        if not digest.startswith(match["digest"]):
            log.warning("cached library %s is corrupt (sha256 %s...)", path, digest[:16])
            raise CompilationError(f"cached library {path} is corrupt (its sha256 does not match its "
                                   "name); build_shared_library will rebuild it")
    return ctypes.CDLL(path)
