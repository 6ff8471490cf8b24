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

Where the cache is, and when a cached library may be loaded (only from a folder owned by the user and not
writable by group or others; otherwise from a private temporary cache, with one warning), is decided by
:mod:`hexa_sym.compiled.cache`; finding and running the compiler by :mod:`hexa_sym.compiled.toolchain`.

Environment
-----------
``HEXA_SYM_CACHE_DIR``
    Cache directory (default ``$XDG_CACHE_HOME/hexa_sym``, else ``~/.cache/hexa_sym``).
``CC``
    C compiler command (see :mod:`hexa_sym.compiled.toolchain`).
"""
from __future__ import annotations

import ctypes
import json
import logging
import os
import pathlib
import re
import shutil
import signal
import subprocess
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor, wait
from typing import Mapping, Sequence

from hexa_sym.compiled import cache

from hexa_sym.compiled import toolchain
from hexa_sym.compiled.cache import CACHE_DIR_ENV, cache_dir
from hexa_sym import interrupt
from hexa_sym.errors import CompilerUnavailableError
from hexa_sym.serialize import atomic_write_text
from hexa_sym.compiled.toolchain import COMPILE_TIMEOUT, CompilationError, compiler_version, default_cflags, find_compiler

log = logging.getLogger(__name__)

__all__ = [
    "CACHE_DIR_ENV",
    "COMPILED_SUFFIXES",
    "CompilationError",
    "build_shared_library",
    "cache_dir",
    "compiler_version",
    "default_cflags",
    "find_compiler",
    "load_library",
]

#: Suffixes of the files in ``sources`` that are put on the compiler command line (others: headers).
COMPILED_SUFFIXES = (".c", ".cc", ".cpp", ".cxx", ".s", ".S")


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
    CacheUnavailableError
        Neither the cache directory nor a temporary folder can be used (a :class:`CompilerUnavailableError`;
        an unusable or untrusted cache directory alone only switches to a private temporary cache, with
        one warning: see :mod:`hexa_sym.compiled.cache`).
    """
    cache.check_file_name(name, "library name")
    sources = dict(sources)
    extra_files = dict(extra_files) if extra_files else {}
    if not any(f.endswith(COMPILED_SUFFIXES) for f in sources):
        raise ValueError("build_shared_library needs at least one source file to compile (.c, ...)")
    for fname in sources:
        cache.check_file_name(fname, "source file name")
    for fname in extra_files:
        cache.check_file_name(fname, "extra file name")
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

    cmd = find_compiler() if compiler is None else toolchain.as_command(compiler)
    flags = list(default_cflags(cmd) if cflags is None else cflags)
    libs = list(ldlibs)
    key, desc = cache.build_key(sources, extra_files, name, cmd, flags, libs, file_cflags)
    stem = f"{name}-{key[:24]}"

    root = cache.usable_cache_dir()
    sidecar = root / f"{stem}.json"

    lib = cache.verified_entry(sidecar, key)
    if lib is not None:
        log.debug("cache hit %s", lib)
        return lib

    with cache.build_lock(root / f"{stem}.lock", timeout=COMPILE_TIMEOUT + 60.0):
        # another process may have finished the same build while we waited for the lock
        if sidecar.exists():
            lib = cache.verified_entry(sidecar, key, quiet=True)
            if lib is not None:
                log.debug("cache hit %s (built by another process)", lib)
                return lib
        cache.remove_stale_temp_dirs(root)
        return _compile_into_cache(sources, extra_files, cmd, flags, libs, file_cflags, key, desc,
                                   root, stem, sidecar)


#: Compile speed used for the first-use estimate when no earlier build of the same library is recorded
#: (GCC 12 -O2 on the generated Hexa sources: 191 kB in 5.6 s on the development machine, idle).
_BYTES_PER_SECOND = 3.4e4


def _expected_time(root: pathlib.Path, name: str, n_bytes: int) -> str:
    """'takes about N s', from earlier builds of ``name`` recorded in the cache, else from the source size."""
    seconds = []
    for sidecar in root.glob(f"{name}-*.json"):
        try:
            meta = json.loads(sidecar.read_text(encoding="utf-8"))
            seconds.append(float(meta["compile_seconds"]) * n_bytes / max(1, sum(meta["source_bytes"].values())))
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            continue
    est = max(seconds) if seconds else n_bytes / _BYTES_PER_SECOND
    return f"typically about {max(1, round(est))} s"


def _run_compiler(argv: list[str], cwd: pathlib.Path, stem: str, what: str) -> str:
    """Run one compiler command; return its stderr (warnings), raise CompilationError on failure."""
    try:
        proc = toolchain.run_command(argv, cwd=cwd)
    except subprocess.TimeoutExpired as exc:
        raise CompilationError(
            f"compiling {stem} timed out after {COMPILE_TIMEOUT:.0f} s: {' '.join(argv)}") from exc
    except OSError as exc:
        raise CompilerUnavailableError(f"cannot run the C compiler {argv[0]}: {exc}") from exc
    if proc.returncode == -signal.SIGINT:   # Ctrl-C reached the compiler first: an interrupt, not a failure
        raise KeyboardInterrupt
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
    interrupt.check()        # a Ctrl-C that CasADi swallowed while generating the sources
    suffix = toolchain.library_suffix()
    build = pathlib.Path(tempfile.mkdtemp(prefix=f".build-{stem}-", dir=root))
    try:
        for fname, text in [*sources.items(), *extra_files.items()]:
            (build / fname).write_text(text, encoding="utf-8")
        out_name = f"out{suffix}"
        compiled = [f for f in sources if f.endswith(COMPILED_SUFFIXES)]
        n_bytes = sum(len(sources[f]) for f in compiled)
        log.info("compiling %s (%d source file(s), %.0f kB) into %s: first use of this build, %s; later "
                 "runs load it from the cache", stem, len(compiled), n_bytes / 1e3, root,
                 _expected_time(root, stem.rsplit("-", 1)[0], n_bytes))
        log.debug("compiler: %s %s", " ".join(cmd), " ".join(flags))
        t0 = time.perf_counter()
        messages = []
        if len(compiled) == 1 and not file_cflags:
            argv = [*cmd, *flags, "-o", out_name, *compiled, *libs]
            messages.append(_run_compiler(argv, build, stem, compiled[0]))
        else:
            # one object per source, in parallel (subprocess waits release the GIL), then link
            jobs = [([*cmd, *flags, *file_cflags.get(f, []), "-c", "-o", f"{f}.o", f], f) for f in compiled]
            workers = max(1, min(len(jobs), os.cpu_count() or 1))
            toolchain.allow_running()
            with ThreadPoolExecutor(max_workers=workers) as pool:
                try:
                    futures = [pool.submit(_run_compiler, argv, build, stem, f) for argv, f in jobs]
                    while wait(futures, timeout=0.1).not_done:   # wake up: Ctrl-C is seen at once
                        pass
                    messages += [fut.result() for fut in futures]  # re-raises the first failure
                except KeyboardInterrupt:     # before the pool's exit waits for its threads' compilers
                    toolchain.kill_running()
                    raise
            argv = [*cmd, *flags, "-o", out_name, *(f"{f}.o" for f in compiled), *libs]
            messages.append(_run_compiler(argv, build, stem, "link"))
        elapsed = time.perf_counter() - t0
        out = build / out_name
        if not out.is_file():
            raise CompilationError(f"compiling {stem}: the compiler produced no {out_name}")
        text = "\n".join(m for m in messages if m)
        if text:
            log.debug("compiler messages for %s:\n%s", stem, text[-5000:])
        digest = cache.sha256_file(out)
        size = out.stat().st_size
        lib_name = f"{stem}-{digest[:16]}{suffix}"
        lib = root / lib_name
        os.chmod(out, 0o755)  # never group/other-writable, whatever the umask (see hexa_sym.compiled.cache)
        interrupt.check()     # no library without its sidecar after a Ctrl-C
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
        atomic_write_text(sidecar, json.dumps(meta, indent=1, sort_keys=True))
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
        digest = cache.sha256_file(pathlib.Path(path))
        if not digest.startswith(match["digest"]):
            log.warning("cached library %s is corrupt (sha256 %s...)", path, digest[:16])
            raise CompilationError(f"cached library {path} is corrupt (its sha256 does not match its "
                                   "name); build_shared_library will rebuild it")
    return ctypes.CDLL(path)
