"""What the speed benchmarks of issue 19 share: the machine record (with CPU flags and the load average) and
the summary of interleaved rounds (median and range of each figure and of its ratio to today's path).

Imported by ``bench_calls.py`` and ``bench_moba.py`` (run from the repository root as
``python benchmarks/<script>.py``; the script's folder is then first on ``sys.path``).
"""
from __future__ import annotations

import os
import platform

import numpy as np

#: CPU features that decide which kernels the compiled code can use.
FLAGS = ("sse2", "avx", "avx2", "fma", "avx512f", "avx512dq", "avx512vl")


def machine() -> dict:
    """CPU model and flags, cores, load average, platform and the versions that matter for speed."""
    import casadi
    import moocore
    import pymoo

    import hexa_sym
    cpu, flags = "unknown", set()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name") and cpu == "unknown":
                cpu = line.split(":", 1)[1].strip()
            elif line.startswith("flags"):
                flags = set(line.split(":", 1)[1].split())
                break
    except OSError:
        pass
    from hexa_sym.compiled.toolchain import compiler_version, default_cflags
    try:
        cc, cflags = compiler_version().splitlines()[0], " ".join(default_cflags())
    except Exception:  # noqa: BLE001 - no compiler: the benchmark says so instead of failing
        cc, cflags = "none", ""
    return {"cpu": cpu, "cpu_flags": [f for f in FLAGS if f in flags], "cores": os.cpu_count(),
            "load_average": list(os.getloadavg()), "platform": platform.platform(),
            "python": platform.python_version(), "hexa_sym": hexa_sym.__version__, "numpy": np.__version__,
            "casadi": casadi.__version__, "pymoo": pymoo.__version__, "moocore": moocore.__version__,
            "cc": cc, "cflags": cflags}


def summary(values) -> dict:
    """Median, min and max of the per-round values."""
    v = np.asarray(values, float)
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()), "rounds": len(v)}


def fmt(s: dict, unit: str = "", digits: int = 3) -> str:
    """``median [min, max] unit`` of a :func:`summary`."""
    return f"{s['median']:.{digits}g} [{s['min']:.{digits}g}, {s['max']:.{digits}g}]{unit}"
