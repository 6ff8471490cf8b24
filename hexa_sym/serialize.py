"""Shared helpers for writing results: JSON-safe values, CSV text, package versions, atomic writes and
output folders."""
from __future__ import annotations

import contextlib
import csv
import io
import math
import os
import tempfile
from pathlib import Path
from importlib import metadata

import numpy as np

PACKAGES = ("hexa_sym", "casadi", "numpy", "pymoo", "moocore", "tqdm", "matplotlib")


def jsonable(obj, *, strict: bool = False):
    """``obj`` with numpy arrays and scalars turned into lists and Python numbers, NaN/±Inf into None.

    With ``strict`` a value of any other type raises ``TypeError`` instead of passing through.
    """
    if isinstance(obj, dict):
        return {str(k): jsonable(v, strict=strict) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v, strict=strict) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist(), strict=strict)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if strict and not (obj is None or isinstance(obj, (int, str))):
        raise TypeError(f"value {obj!r} of type {type(obj).__name__} is not JSON data")
    return obj


def csv_cell(v) -> str:
    if isinstance(v, (float, np.floating)):
        return repr(float(v))       # shortest repr that round-trips: the CSV holds the exact doubles
    return str(v)


def csv_text(header, rows) -> str:
    """CSV with a header row; floats written exactly (round-trip repr)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([csv_cell(v) for v in r])
    return buf.getvalue()


def package_versions(packages=PACKAGES) -> dict[str, str | None]:
    """Versions of ``packages`` (None where not installed); hexa_sym's is the imported package's own
    ``__version__`` (also right when it runs from a source checkout that is not installed)."""
    from hexa_sym import __version__
    out = {}
    for pkg in packages:
        if pkg == "hexa_sym":
            out[pkg] = __version__
            continue
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def ensure_output_dir(path, option: str = "--out"):
    """Create the output folder ``path`` (and its parents) or explain in one line why it cannot be used.

    Parameters
    ----------
    path : str or path-like
        Folder to create; an existing folder is fine.
    option : str
        Name of the option (or argument) that gave the path, for the message.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    OutputPathError
        ``path`` is an existing file, lies below a file, or cannot be created or written (read-only or
        permission denied); the message names the path and what to change.
    """
    from hexa_sym.errors import OutputPathError
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputPathError(f"{option} {p} is an existing file, not a folder; "
                                            "give a folder path (it is created if missing)")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        above = next((a for a in p.parents if a.exists()), None)
        if isinstance(exc, (NotADirectoryError, FileExistsError)) or (above is not None and not above.is_dir()):
            why = f"{above} is a file, so no folder can be created below it" if above is not None else exc.strerror
        else:
            why = f"cannot create it ({exc.strerror or exc})"
        raise OutputPathError(f"{option} {p}: {why}; choose a folder you can write to") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {p} is not writable; choose a folder you can write to")
    return p


def atomic_write_bytes(path, data: bytes, fsync: bool = True, mode: int = 0o644) -> None:
    """Write ``data`` to ``path`` atomically: temporary file in the same folder, fsync, ``os.replace``.

    Parameters
    ----------
    path : path-like
    data : bytes
    fsync : bool, default True
        Flush the file to disk before the rename; ``False`` keeps the atomic rename but skips the flush
        (for files regenerated from the checkpoint anyway, such as ``history.csv``).
    mode : int, default 0o644
        Permissions of the new file (``mkstemp`` would leave 0600).
    """
    from hexa_sym.interrupt import check
    check()                          # no file is written after a Ctrl-C, even one a library swallowed
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, mode)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_savefig(fig, path, **kwargs) -> None:
    """``fig.savefig(path, **kwargs)`` rendered in memory and written atomically (:func:`atomic_write_bytes`):
    a figure interrupted halfway (Ctrl-C, a full disk) leaves the old file or none, never a truncated one.
    The format is the suffix of ``path`` unless ``format=`` is given."""
    import io
    path = Path(path)
    buf = io.BytesIO()
    kwargs.setdefault("format", path.suffix.lstrip(".") or None)
    fig.savefig(buf, **kwargs)
    atomic_write_bytes(path, buf.getvalue())


def atomic_write_text(path, text: str, fsync: bool = True) -> None:
    """:func:`atomic_write_bytes` of UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"), fsync)
