"""Run-directory I/O that cannot corrupt a run: atomic writes, a lock, a validated manifest, signed checkpoints.

Files of a run directory (see :mod:`hexa_sym.optim.runs.runner`): ``manifest.json``, ``checkpoint.pkl``,
``history.csv``, ``front.csv``, ``front_constraints.csv``, ``summary.json`` and ``lock``.

Atomic writes
    :func:`hexa_sym.serialize.atomic_write_bytes` (the one atomic writer of the package) writes a
    temporary file in the same folder, flushes it to disk and renames it over the target (``os.replace``),
    so a reader (or a process killed with ``kill -9`` halfway) only ever sees the old or the new file.
Lock
    :func:`run_lock` holds an exclusive ``fcntl.flock`` on ``DIR/lock`` (which records the holder's pid)
    for as long as a process works in the directory. The kernel drops the lock when its holder dies, so a
    stale lock file left by a killed process is simply taken over; a second live process is refused with
    :class:`~hexa_sym.errors.RunDirBusyError`. Without ``fcntl`` (or on a file system without locks) the
    pid in the file decides: a live pid refuses, a dead one is taken over.
Checkpoints
    A checkpoint is a pickle, and unpickling a file runs whatever code its author put in it. Run
    directories get shared (a colleague's, a paper's supplement, a cluster scratch disk), so every
    checkpoint is signed: the file is ``MAGIC`` (8 bytes), the format version (4 bytes, big-endian),
    the SHA-256 of the pickle (32 bytes), an HMAC-SHA256 of those 44 bytes (32 bytes) and the pickle.
    The HMAC key is a per-user secret of 32 random bytes kept outside every run directory
    (:func:`key_path`: ``$HEXA_SYM_KEY_FILE``, else ``$XDG_CONFIG_HOME/hexa_sym/checkpoint.key``, else
    ``~/.config/hexa_sym/checkpoint.key``), created with mode 0600 on first use and refused if another
    user owns it or group or others can read or write it. :func:`load_checkpoint` checks magic, version,
    checksum and signature *before* unpickling and raises :class:`~hexa_sym.errors.CheckpointError`
    saying which check failed; ``trust=True`` skips the signature (and accepts the unsigned checkpoints
    of hexa_sym before this format), never the checksum.
Binding to the manifest
    The signed payload also holds the SHA-256 of the run directory's manifest (:func:`manifest_digest`:
    its canonical JSON without the ``resumed`` list, which every resume extends), so a checkpoint copied
    into another run directory (another seed, another algorithm, another start) is refused with
    :class:`~hexa_sym.errors.CheckpointMismatchError` instead of resuming the other run under this
    manifest. Checkpoints of hexa_sym 0.2 carry no digest: they still load, with a logged warning.
Earlier versions
    A pickle names its classes by the modules that defined them when it was written; modules an earlier
    release had elsewhere are found through :mod:`hexa_sym.optim.runs.compat`, the table of module moves
    between versions (the unpickler is its :class:`~hexa_sym.optim.runs.compat.CompatUnpickler`).
"""
from __future__ import annotations

import contextlib
import hashlib
import hmac
import json
import logging
import io
import os
import pickle
import secrets
import struct
import tempfile
from pathlib import Path
from typing import Iterator

from hexa_sym.errors import (CheckpointError, CheckpointKeyError, CheckpointMismatchError, RunDirBusyError,
                             RunDirError)
from hexa_sym.serialize import atomic_write_bytes, atomic_write_text, jsonable
from hexa_sym.optim.runs.compat import CompatUnpickler

log = logging.getLogger(__name__)

__all__ = ["MANIFEST", "CHECKPOINT", "HISTORY", "FRONT", "FRONT_G", "SUMMARY", "LOCK", "CHECKPOINT_FORMAT",
           "KEY_FILE_ENV", "atomic_write_bytes", "atomic_write_text", "write_json", "key_path",
           "checkpoint_key", "save_checkpoint", "load_checkpoint", "read_manifest", "validate_manifest",
           "manifest_digest",
           "run_lock", "remove_temp_files", "RunDirError", "RunDirBusyError", "CheckpointError"]

MANIFEST, CHECKPOINT, HISTORY, FRONT, FRONT_G, SUMMARY, LOCK = (
    "manifest.json", "checkpoint.pkl", "history.csv", "front.csv", "front_constraints.csv", "summary.json",
    "lock")

#: Version of the signed checkpoint file format (the unsigned pickles written before it are "format 1").
CHECKPOINT_FORMAT = 2
#: First bytes of a signed checkpoint.
MAGIC = b"HEXACKPT"
_HEADER = struct.Struct(">8sI32s32s")     # magic, format version, sha256(payload), hmac(magic|version|sha256)

#: Environment variable naming the checkpoint key file (default under ``$XDG_CONFIG_HOME/hexa_sym``).
KEY_FILE_ENV = "HEXA_SYM_KEY_FILE"
_KEY_BYTES = 32

#: What to do about a checkpoint that cannot be used (appended to every CheckpointError).
_OFFER = ("run `hexa optimize --resume {d} --restart` (Python: restart=True) to recompute the run from its "
          "manifest's settings, discarding the checkpoint, or add --trust instead (trust=True) to load it anyway "
          "if you trust whoever wrote it")


#: What to do about a damaged checkpoint (trusting it would not help).
_RESTART = ("run `hexa optimize --resume {d} --restart` (Python: restart=True) to recompute the run from its "
             "manifest's settings, discarding the checkpoint")


# ------------------------------------------------------------------------------------------ atomic writes
def write_json(path, obj) -> None:
    """``obj`` (numpy values allowed, NaN as null) as indented JSON, written atomically."""
    atomic_write_text(path, json.dumps(jsonable(obj), indent=2) + "\n")


def remove_temp_files(run_dir) -> None:
    """Delete the temporary files a killed atomic write left behind in ``run_dir``."""
    for tmp in Path(run_dir).glob(".*.tmp"):
        with contextlib.suppress(OSError):
            tmp.unlink()


# ------------------------------------------------------------------------------------------ key
def key_path() -> Path:
    """The checkpoint key file: ``$HEXA_SYM_KEY_FILE``, else ``$XDG_CONFIG_HOME/hexa_sym/checkpoint.key``,
    else ``~/.config/hexa_sym/checkpoint.key``."""
    env = os.environ.get(KEY_FILE_ENV)
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CONFIG_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".config"
    return base / "hexa_sym" / "checkpoint.key"


def _create_key(p: Path) -> None:
    try:
        p.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=".checkpoint-key-")   # 0600
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(secrets.token_bytes(_KEY_BYTES))
                fh.flush()
                os.fsync(fh.fileno())
            try:
                os.link(tmp, p)          # atomic and never overwrites: a concurrent creator's key wins
            except FileExistsError:
                pass
        finally:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    except OSError as exc:
        raise CheckpointKeyError(
            f"cannot create the checkpoint signing key {p} ({exc.strerror or exc}); set {KEY_FILE_ENV} to a "
            "file in a private folder you can write to") from None
    log.info("created the checkpoint signing key %s (mode 0600)", p)


def checkpoint_key() -> bytes:
    """The per-user secret that signs checkpoints (created on first use, see the module docstring).

    Raises
    ------
    CheckpointKeyError
        The key cannot be created or read, another user owns it, group or others may read or write it,
        or it is too short.
    """
    p = key_path()
    if p.is_dir():
        raise CheckpointKeyError(f"the checkpoint signing key {p} is a folder; set {KEY_FILE_ENV} to a file path "
                                 "(it is created if missing)")
    if not p.exists():
        _create_key(p)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError as exc:
        raise CheckpointKeyError(f"cannot read the checkpoint signing key {p} ({exc.strerror or exc}); "
                                 f"fix its permissions or set {KEY_FILE_ENV} to another file") from None
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if hasattr(os, "getuid") and st.st_uid != os.getuid():
            raise CheckpointKeyError(f"the checkpoint signing key {p} belongs to another user (uid {st.st_uid}); "
                                     f"set {KEY_FILE_ENV} to a key file of your own")
        if st.st_mode & 0o077:
            raise CheckpointKeyError(f"the checkpoint signing key {p} is accessible by group or others (mode "
                                     f"{st.st_mode & 0o777:03o}); run chmod 600 {p}")
        key = fh.read()
    if len(key) < _KEY_BYTES:
        raise CheckpointKeyError(f"the checkpoint signing key {p} is damaged ({len(key)} bytes, needs "
                                 f"{_KEY_BYTES}); delete it to get a new one (checkpoints signed with the old "
                                 "key then need --trust)")
    return key


def _signature(key: bytes, version: int, digest: bytes) -> bytes:
    return hmac.new(key, MAGIC + struct.pack(">I", version) + digest, hashlib.sha256).digest()


# ------------------------------------------------------------------------------------------ checkpoint
#: Key of the run state under which the signed payload carries :func:`manifest_digest` of its run directory.
MANIFEST_DIGEST_KEY = "manifest_sha256"


def manifest_digest(manifest: dict) -> str:
    """SHA-256 (hex) of a manifest's canonical JSON, without ``resumed`` (the one key a resume changes)."""
    ident = {k: v for k, v in manifest.items() if k != "resumed"}
    return hashlib.sha256(json.dumps(ident, sort_keys=True, default=str).encode()).hexdigest()


def _dir_manifest_digest(run_dir: Path) -> str | None:
    """:func:`manifest_digest` of ``run_dir``'s manifest as stored (None without a readable manifest)."""
    try:
        manifest = json.loads((run_dir / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    return manifest_digest(manifest) if isinstance(manifest, dict) else None


def save_checkpoint(run_dir, state: dict, key: bytes | None = None) -> None:
    """Pickle ``state`` into ``run_dir/checkpoint.pkl``, signed (see the module docstring), atomically.

    Parameters
    ----------
    run_dir : path-like
    state : dict
        Anything picklable. The payload adds :func:`manifest_digest` of ``run_dir``'s manifest under
        :data:`MANIFEST_DIGEST_KEY` (``state`` itself is not changed).
    key : bytes, optional
        Signing key; default :func:`checkpoint_key`.
    """
    run_dir = Path(run_dir)
    state = {**state, MANIFEST_DIGEST_KEY: _dir_manifest_digest(run_dir)}
    payload = pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
    digest = hashlib.sha256(payload).digest()
    key = checkpoint_key() if key is None else key
    header = _HEADER.pack(MAGIC, CHECKPOINT_FORMAT, digest, _signature(key, CHECKPOINT_FORMAT, digest))
    atomic_write_bytes(run_dir / CHECKPOINT, header + payload, mode=0o600)


def _writer_version(run_dir: Path) -> str:
    try:
        v = json.loads((run_dir / MANIFEST).read_text())["versions"]["hexa_sym"]
        return f"hexa_sym {v}" if v else "an unknown hexa_sym version"
    except (OSError, ValueError, KeyError, TypeError):
        return "an unknown hexa_sym version"


def load_checkpoint(run_dir, trust: bool = False) -> dict | None:
    """The state in ``run_dir/checkpoint.pkl`` (None if there is none), verified before it is unpickled.

    Parameters
    ----------
    run_dir : path-like
    trust : bool, default False
        Load a checkpoint whose signature does not verify (another user's key, or an unsigned checkpoint
        of an older hexa_sym). The checksum is checked anyway.

    Raises
    ------
    CheckpointError
        Not a checkpoint, unknown format version, damaged (checksum, truncation) or not signed with this
        user's key; the message names the file and offers ``--restart`` / ``--trust``.
    CheckpointMismatchError
        The checkpoint was written under another manifest (copied from another run directory); ``trust``
        does not change that.
    """
    run_dir = Path(run_dir)
    p = run_dir / CHECKPOINT
    offer, redo = _OFFER.format(d=run_dir), _RESTART.format(d=run_dir)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise CheckpointError(f"cannot read checkpoint {p} ({exc.strerror or exc}); {offer}") from None
    if data[:1] == b"\x80" and not data.startswith(MAGIC):      # a bare pickle: hexa_sym before signing
        if not trust:
            raise CheckpointError(
                f"checkpoint {p} is an unsigned checkpoint (format 1) written by {_writer_version(run_dir)}, "
                f"before checkpoints were signed; {offer}")
        log.warning("loading the unsigned checkpoint %s because it is trusted", p)
        return _bound(p, _unpickle(p, data))
    if len(data) < _HEADER.size or not data.startswith(MAGIC):
        raise CheckpointError(f"checkpoint {p} is not a hexa_sym checkpoint or is truncated "
                              f"({len(data)} bytes); {redo}")
    magic, version, digest, sig = _HEADER.unpack_from(data)
    if version != CHECKPOINT_FORMAT:
        raise CheckpointError(f"checkpoint {p} has format version {version}, this hexa_sym reads "
                              f"{CHECKPOINT_FORMAT} (written by {_writer_version(run_dir)}); {offer}")
    payload = data[_HEADER.size:]
    if hashlib.sha256(payload).digest() != digest:
        raise CheckpointError(f"checkpoint {p} is damaged (its SHA-256 checksum does not match: truncated or "
                              f"modified); {redo}")
    if not hmac.compare_digest(sig, _signature(checkpoint_key(), version, digest)):
        if not trust:
            raise CheckpointError(f"checkpoint {p} is not signed with your key ({key_path()}): another user or "
                                  f"machine wrote it, or it was altered; {offer}")
        log.warning("loading checkpoint %s, signed with another key, because it is trusted", p)
    return _bound(p, _unpickle(p, payload))


def _bound(p: Path, state: dict) -> dict:
    """``state`` without its manifest digest, if that is the digest of the manifest beside it."""
    if MANIFEST_DIGEST_KEY not in state:
        log.warning("checkpoint %s carries no manifest digest (written by %s, before checkpoints were bound to "
                    "their manifest): it is not checked against %s", p, _writer_version(p.parent), MANIFEST)
        return state
    stored = state.pop(MANIFEST_DIGEST_KEY)
    if stored != _dir_manifest_digest(p.parent):
        raise CheckpointMismatchError(
            f"checkpoint {p} belongs to another run: it was written under another {MANIFEST} (copied from "
            f"another run directory, or the manifest was edited); {_RESTART.format(d=p.parent)}, or put back "
            "the run's own checkpoint")
    return state


def _unpickle(p: Path, payload: bytes) -> dict:
    redo = _RESTART.format(d=p.parent)
    try:
        state = CompatUnpickler(io.BytesIO(payload)).load()
    except (ImportError, AttributeError) as exc:    # a class the writing version had and this one has not
        from hexa_sym import __version__
        raise CheckpointError(f"checkpoint {p} was written by {_writer_version(p.parent)}, whose classes this "
                              f"hexa_sym ({__version__}) does not have ({type(exc).__name__}: {exc}; modules "
                              f"were reorganised in 0.2.0 and after it: hexa_sym.optim.runs.compat); {redo}") from None
    except Exception as exc:  # noqa: BLE001 - any unpickling failure means a damaged or foreign file
        raise CheckpointError(f"checkpoint {p} cannot be unpickled ({type(exc).__name__}: {exc}); "
                              f"{redo}") from None
    if not isinstance(state, dict):
        raise CheckpointError(f"checkpoint {p} holds a {type(state).__name__}, not a run state; {redo}")
    return state


# ------------------------------------------------------------------------------------------ manifest
#: Keys every manifest has, with the types their values must have.
#: mode is None for a problem of another robot than the Hexa (hexa_sym.problems).
MANIFEST_KEYS: dict[str, tuple[type, ...]] = {
    "format": (int,), "algo": (str,), "budget": (int,), "seed": (int, type(None)), "grid": (str, int),
    "grid_name": (str,), "mode": (str, type(None)), "backend": (str,), "options": (dict,)}


def validate_manifest(manifest, path) -> dict:
    """Check that ``manifest`` has every key of :data:`MANIFEST_KEYS` with the right type.

    Raises
    ------
    CheckpointError
        Naming the file and every missing or mistyped key.
    """
    if not isinstance(manifest, dict):
        raise CheckpointError(f"manifest {path} holds a JSON {type(manifest).__name__}, not an object; "
                              "restore it from a copy or start a new run directory with --out")
    bad = []
    for k, types in MANIFEST_KEYS.items():
        if k not in manifest:
            bad.append(f"{k} missing")
        elif isinstance(manifest[k], bool) or not isinstance(manifest[k], types):
            bad.append(f"{k} is {manifest[k]!r} (expected {' or '.join(t.__name__ for t in types)})")
    if not bad and manifest["budget"] < 1:
        bad.append(f"budget is {manifest['budget']} (expected a positive integer)")
    if "resumed" in manifest and not isinstance(manifest["resumed"], list):
        bad.append("resumed is not a list")
    if bad:
        raise CheckpointError(f"manifest {path} is invalid: {'; '.join(bad)}; restore it from a copy or start "
                              "a new run directory with --out")
    return manifest


def read_manifest(run_dir) -> dict:
    """The validated manifest of a run directory.

    Raises
    ------
    RunDirError
        There is no manifest (not a run directory).
    CheckpointError
        The manifest cannot be read, is not JSON (e.g. truncated) or lacks a key (:func:`validate_manifest`).
    """
    p = Path(run_dir) / MANIFEST
    if not Path(run_dir).is_dir():
        what = "a file, not a folder" if Path(run_dir).exists() else "no such folder"
        raise RunDirError(f"{run_dir} is not a run directory ({what}); give the folder an earlier "
                          "`hexa optimize --out` wrote")
    if not p.exists():
        raise RunDirError(f"{run_dir} is not a run directory (no {MANIFEST}); give the folder an earlier "
                          "`hexa optimize --out` wrote")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"cannot read manifest {p} ({getattr(exc, 'strerror', None) or exc}); restore "
                              "it or start a new run directory with --out") from None
    try:
        manifest = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CheckpointError(f"manifest {p} is not valid JSON ({exc.msg} at line {exc.lineno} column "
                              f"{exc.colno}; truncated or edited?); restore it from a copy or start a new "
                              "run directory with --out") from None
    return validate_manifest(manifest, p)


# ------------------------------------------------------------------------------------------ lock
def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return True


def _read_pid(fd: int) -> int:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        return int(os.read(fd, 64).decode().strip() or 0)
    except (OSError, ValueError):
        return 0


@contextlib.contextmanager
def run_lock(run_dir) -> Iterator[Path]:
    """Hold the exclusive lock of ``run_dir`` (see the module docstring) for the ``with`` block.

    Raises
    ------
    RunDirBusyError
        Another live process holds it; the message gives its pid.
    """
    run_dir = Path(run_dir)
    path = run_dir / LOCK
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        fcntl = None
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    locked = owned = False
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                locked = True
            except BlockingIOError:
                raise RunDirBusyError(
                    f"{run_dir} is in use by another hexa process (pid {_read_pid(fd) or 'unknown'}, lock file "
                    f"{path}); wait for it to finish or stop it, then resume") from None
            except OSError as exc:       # a file system without locks: the pid decides
                log.debug("cannot flock %s (%s); using the pid in it", path, exc)
        if not locked:
            pid = _read_pid(fd)
            if pid and pid != os.getpid() and _pid_alive(pid):
                raise RunDirBusyError(f"{run_dir} is in use by process {pid} (lock file {path}); wait for it "
                                      "to finish or stop it, then resume")
            if pid:
                log.info("taking over the stale lock %s of process %d", path, pid)
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, f"{os.getpid()}\n".encode())
        owned = True
        yield path
    finally:
        if owned:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)       # the file stays (unlinking a locked file races with a new locker)
        os.close(fd)
