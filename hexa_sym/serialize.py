"""Shared helpers for writing results: JSON-safe values, CSV text and package versions."""
from __future__ import annotations

import csv
import io
import math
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
    out = {}
    for pkg in packages:
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def atomic_write_bytes(path, data: bytes, fsync: bool = True) -> None:
    """Write ``data`` to ``path`` atomically: a temporary file in the same folder, then ``os.replace``.

    A reader sees the old file or the new one, never a half-written one; the folder is created if
    needed. ``fsync=False`` skips the flush to disk (for files that are cheap to regenerate).
    """
    import os
    import tempfile
    from pathlib import Path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path, text: str, fsync: bool = True) -> None:
    """:func:`atomic_write_bytes` of UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"), fsync=fsync)
