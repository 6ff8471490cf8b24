"""The per-user cache of compiled libraries: where it is, whether it may be trusted, build keys, integrity.

Where
-----
``$HEXA_SYM_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/hexa_sym``, else ``~/.cache/hexa_sym``
(:func:`cache_dir`). :func:`usable_cache_dir` is what the builder uses: that folder when it can be
created and written, else a per-process temporary cache (removed at exit), with ONE warning per process
saying why and how to fix it. The results do not depend on which cache is used.

Trust
-----
Loading a shared library runs its code, so, as ssh treats its keys, a library is loaded from the cache
only when the cache directory is owned by the current user and not writable by group or others, and the
library file is owned by the user and not writable by group or others. A cache directory that fails the
check is not used at all: one warning, and the libraries are built in a private temporary cache
(``chmod go-w DIR`` makes the directory usable again). A single library file that fails it is rebuilt.

Integrity
---------
Build keys are SHA-256 hashes over everything that determines a binary (:func:`build_key`); a sidecar
``NAME-KEY.json`` records the digest of the library, re-checked on every cache hit
(:func:`verified_entry`).
"""
from __future__ import annotations

import atexit
import contextlib
import functools
import hashlib
import json
import logging
import os
import pathlib
import platform
import re
import shutil
import sys
import tempfile
import threading
import time
from typing import Iterator, Mapping

from hexa_sym.compiled import toolchain
from hexa_sym.errors import CompilerUnavailableError

log = logging.getLogger(__name__)

__all__ = ["CACHE_DIR_ENV", "CACHE_FORMAT", "CacheUnavailableError", "build_key", "build_lock", "cache_dir",
           "check_file_name", "forget_cache_choice", "is_trusted", "remove_stale_temp_dirs", "sha256_file",
           "usable_cache_dir",
           "verified_entry"]

#: Environment variable overriding the cache directory.
CACHE_DIR_ENV = "HEXA_SYM_CACHE_DIR"

#: Version of the cache layout and key format; bump to invalidate every cached library.
CACHE_FORMAT = 1

_NATIVE_FLAG = re.compile(r"^-m(arch|cpu|tune)=native$")
_SAFE_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+-]*$")

#: Use the advisory build lock (tests switch it off to exercise truly concurrent builds).
USE_BUILD_LOCK = True

_choice_lock = threading.Lock()
_choices: dict[str, pathlib.Path] = {}      # configured cache dir -> the folder actually used
_private: list[pathlib.Path] = []           # this process's temporary cache (at most one)


class CacheUnavailableError(CompilerUnavailableError):
    """Neither the cache directory nor a temporary folder can hold compiled libraries."""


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


def check_file_name(fname: str, what: str) -> None:
    if not isinstance(fname, str) or not _SAFE_NAME.match(fname) or fname in (".", ".."):
        raise ValueError(f"{what} {fname!r}: must be a plain file name (letters, digits, _ . + -)")


def build_key(sources: Mapping[str, str], extra_files: Mapping[str, str], name: str,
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
        "compiler_version": toolchain.compiler_version(cmd),
        "cflags": list(flags),
        "ldlibs": list(ldlibs),
        "file_cflags": {k: list(v) for k, v in sorted(file_cflags.items())},
        "casadi": _casadi_version(),
        "platform": [sys.platform, platform.machine(), *platform.libc_ver(), platform.system()],
        "cpu": _cpu_model() if native else None,
    }
    blob = json.dumps(desc, sort_keys=True, separators=(",", ":")).encode("utf-8")
    return hashlib.sha256(blob).hexdigest(), desc


def sha256_file(path: pathlib.Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def verified_entry(sidecar: pathlib.Path, key: str, quiet: bool = False) -> pathlib.Path | None:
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
        digest = sha256_file(lib)
        if digest != meta["sha256"]:
            raise ValueError(f"sha256 {digest[:16]}..., recorded {meta['sha256'][:16]}...")
        for f in (sidecar, lib):
            why = is_trusted(f)
            if why is not None:
                raise ValueError(f"{f.name}: {why}, so it may not be loaded")
    except FileNotFoundError:
        warn("cached library named by %s is missing; rebuilding", sidecar)
        return None
    except (ValueError, KeyError, TypeError, OSError) as exc:
        warn("cached library for %s is corrupt or stale (%s); rebuilding", sidecar.name, exc)
        return None
    return lib


@contextlib.contextmanager
def build_lock(path: pathlib.Path, timeout: float) -> Iterator[None]:
    """Advisory exclusive lock on ``path`` (best effort: no-op where fcntl is unavailable)."""
    try:
        import fcntl  # noqa: PLC0415 - POSIX only
    except ImportError:  # pragma: no cover - Windows
        fcntl = None
    if fcntl is None or not USE_BUILD_LOCK:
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


def remove_stale_temp_dirs(root: pathlib.Path, max_age: float = 24 * 3600.0) -> None:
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


def is_trusted(path: pathlib.Path) -> str | None:
    """None if ``path`` is owned by this user and not writable by group or others, else the reason."""
    try:
        st = os.stat(path)
    except OSError as exc:
        return f"cannot stat it ({exc.strerror or exc})"
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return f"it is owned by uid {st.st_uid}, not by you (uid {os.getuid()})"
    if st.st_mode & 0o022:
        return f"it is writable by group or others (mode {st.st_mode & 0o777:03o})"
    return None


def _private_cache() -> pathlib.Path:
    """This process's temporary cache (created 0700 on first use, removed at exit)."""
    if not _private:
        try:
            d = pathlib.Path(tempfile.mkdtemp(prefix="hexa_sym_cache_"))
        except OSError as exc:
            raise CacheUnavailableError(
                f"no folder can hold compiled libraries: the cache directory is unusable and the temporary "
                f"folder {tempfile.gettempdir()} is not writable ({exc.strerror or exc}); set "
                f"{CACHE_DIR_ENV} to a folder you own and can write to") from None
        atexit.register(shutil.rmtree, d, True)
        _private.append(d)
    return _private[0]


def _check_root(root: pathlib.Path) -> str | None:
    """None if ``root`` can be created, written and trusted, else why not."""
    try:
        root.mkdir(parents=True, exist_ok=True, mode=0o700)
    except OSError as exc:
        return f"it cannot be created ({exc.strerror or exc})"
    if not root.is_dir():
        return "it is not a folder"
    why = is_trusted(root)
    if why is not None:
        return f"{why}, so libraries loaded from it could have been planted by someone else"
    if not os.access(root, os.W_OK | os.X_OK):
        return "it is not writable"
    return None


def usable_cache_dir() -> pathlib.Path:
    """The folder compiled libraries are built into and loaded from (see the module docstring).

    Returns
    -------
    pathlib.Path
        :func:`cache_dir` if it can be created, written and trusted; else this process's private
        temporary cache, after one warning naming the folder, the reason and the fix.

    Raises
    ------
    CacheUnavailableError
        Not even a temporary folder can be created (the evaluator then falls back to CasADi's VM).
    """
    root = cache_dir()
    key = str(root)
    with _choice_lock:
        if key in _choices:
            return _choices[key]
        why = _check_root(root)
        if why is None:
            chosen = root
        else:
            chosen = _private_cache()
            log.warning("hexa_sym: not using the cache directory %s: %s; compiling into the temporary cache %s "
                        "for this process instead (set %s to a folder you own that others cannot write to, "
                        "to compile only once)", root, why, chosen, CACHE_DIR_ENV)
        _choices[key] = chosen
        return chosen


def forget_cache_choice() -> None:
    """Re-examine the cache directory on the next build (after the environment or permissions changed)."""
    with _choice_lock:
        _choices.clear()
