"""Tests of hexa_sym.compiled.compile: cached, concurrency-safe compilation of C sources."""
from __future__ import annotations

import ctypes
import json
import logging
import os
import pathlib
import subprocess
import sys
import textwrap
import time

import pytest

from hexa_sym.compiled import cache as hcache
from hexa_sym.compiled import compile as hc
from hexa_sym.compiled import toolchain
from hexa_sym.errors import CompilerUnavailableError, HexaError

SOURCE = textwrap.dedent("""\
    #include <math.h>
    #include "offset.h"
    double hexa_test_fn(double x) { return sqrt(x) + OFFSET; }
    """)
HEADER = "#define OFFSET 3.0\n"


def _have_compiler() -> bool:
    try:
        hc.find_compiler()
    except CompilerUnavailableError:
        return False
    return True


needs_cc = pytest.mark.skipif(not _have_compiler(), reason="no working C compiler (cc/gcc/clang or $CC)")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv(hc.CACHE_DIR_ENV, str(d))
    return d


def _fn(path):
    lib = hc.load_library(path)
    fn = lib.hexa_test_fn
    fn.restype = ctypes.c_double
    fn.argtypes = [ctypes.c_double]
    return fn


def _build(**kw):
    kw.setdefault("name", "hexa_test")
    kw.setdefault("extra_files", {"offset.h": HEADER})
    return hc.build_shared_library({"fn.c": kw.pop("source", SOURCE)}, **kw)


@pytest.fixture
def compile_counter(monkeypatch):
    """Count compiler invocations that produce an output (not --version probes)."""
    calls = []
    real = toolchain.run_command

    def counting(cmd, *a, **kw):
        if "-o" in cmd:
            calls.append(list(cmd))
        return real(cmd, *a, **kw)

    monkeypatch.setattr(toolchain, "run_command", counting)
    return calls


# ---------------------------------------------------------------------------------------------

def test_cache_dir_env_override(tmp_path, monkeypatch):
    monkeypatch.setenv(hc.CACHE_DIR_ENV, str(tmp_path / "mine"))
    assert hc.cache_dir() == tmp_path / "mine"
    monkeypatch.delenv(hc.CACHE_DIR_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert hc.cache_dir() == tmp_path / "xdg" / "hexa_sym"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert hc.cache_dir() == tmp_path / "home" / ".cache" / "hexa_sym"


@needs_cc
def test_build_into_overridden_cache_dir(cache):
    path = _build()
    assert path.parent == cache
    assert _fn(path)(16.0) == 7.0
    records = list(cache.glob("*.json"))
    assert len(records) == 1
    meta = json.loads(records[0].read_text())
    assert meta["library"] == path.name
    assert meta["size"] == path.stat().st_size
    assert meta["source_bytes"] == {"fn.c": len(SOURCE)}
    assert not list(cache.glob(".build-*")), "temporary build folder left behind"


@needs_cc
def test_cache_hit_does_not_recompile(cache, compile_counter):
    p1 = _build()
    mtime = p1.stat().st_mtime_ns
    assert len(compile_counter) == 1
    time.sleep(0.01)
    p2 = _build()
    assert p2 == p1
    assert len(compile_counter) == 1, "second call recompiled"
    assert p2.stat().st_mtime_ns == mtime
    assert _fn(p2)(4.0) == 5.0


@needs_cc
def test_key_covers_sources_headers_and_flags(cache, compile_counter):
    base = _build()
    other_src = _build(source=SOURCE.replace("sqrt(x)", "x"))
    other_hdr = _build(extra_files={"offset.h": "#define OFFSET 4.0\n"})
    other_flags = _build(cflags=[*hc.default_cflags(), "-DUNUSED_MACRO=1"])
    paths = {base, other_src, other_hdr, other_flags}
    assert len(paths) == 4
    assert len(compile_counter) == 4
    assert _fn(other_hdr)(16.0) == 8.0
    assert _fn(other_src)(16.0) == 19.0


@needs_cc
@pytest.mark.parametrize("damage", ["truncate", "overwrite", "delete", "bad_record"])
def test_corrupt_cache_entry_is_detected_and_rebuilt(cache, compile_counter, caplog, damage):
    path = _build()
    good = path.read_bytes()
    record = next(cache.glob("*.json"))
    if damage == "truncate":
        with open(path, "r+b") as fh:
            fh.truncate(len(good) // 2)
    elif damage == "overwrite":  # same size, different bytes
        path.write_bytes(bytes(b ^ 0x5A for b in good))
    elif damage == "delete":
        path.unlink()
    else:
        record.write_text("{not json")
    with caplog.at_level(logging.WARNING, logger="hexa_sym.compiled.compile"):
        again = _build()
    assert len(compile_counter) == 2, "damaged entry was not rebuilt"
    assert any("rebuilding" in r.getMessage() for r in caplog.records), caplog.text
    assert again.read_bytes() == good or json.loads(record.read_text())["library"] == again.name
    meta = json.loads(record.read_text())
    assert meta["sha256"] == hcache.sha256_file(again)
    # run it in a fresh process: this one may have the original mapped already
    out = subprocess.run(
        [sys.executable, "-c",
         "import ctypes,sys; f=ctypes.CDLL(sys.argv[1]).hexa_test_fn; "
         "f.restype=ctypes.c_double; f.argtypes=[ctypes.c_double]; print(f(9.0))", str(again)],
        capture_output=True, text=True, check=True)
    assert float(out.stdout) == 6.0


@needs_cc
def test_load_library_refuses_a_damaged_cache_file(cache, tmp_path):
    path = _build()
    damaged = tmp_path / path.name  # a copy, so that this process never maps the bad bytes at `path`
    damaged.write_bytes(path.read_bytes()[:-64] + bytes(64))
    with pytest.raises(hc.CompilationError, match="corrupt"):
        hc.load_library(damaged)
    assert _fn(path)(1.0) == 4.0


@needs_cc
def test_compile_error_carries_compiler_stderr(cache):
    with pytest.raises(hc.CompilationError) as info:
        _build(source="double hexa_test_fn(double x) { return x + ; }\n")
    msg = str(info.value)
    assert "fn.c" in msg and "error" in msg.lower()
    assert isinstance(info.value, HexaError)
    assert not list(cache.glob("*.json"))
    assert not list(cache.glob(".build-*"))


@needs_cc
def test_headers_in_sources_are_not_compiled(cache, compile_counter):
    path = hc.build_shared_library({"fn.c": SOURCE, "offset.h": HEADER}, name="hexa_test_hdr")
    assert _fn(path)(16.0) == 7.0
    (argv,) = compile_counter
    assert "fn.c" in argv and "offset.h" not in argv


@needs_cc
def test_several_sources_and_per_file_flags(cache, compile_counter):
    a = '#include "offset.h"\n#ifdef ONLY_B\n#error ONLY_B leaked into a.c\n#endif\n' \
        "double hexa_b(double);\ndouble hexa_test_fn(double x) { return hexa_b(x) + OFFSET; }\n"
    b = "#ifndef ONLY_B\n#error ONLY_B missing\n#endif\ndouble hexa_b(double x) { return ONLY_B * x; }\n"
    path = hc.build_shared_library({"a.c": a, "b.c": b}, name="hexa_multi", extra_files={"offset.h": HEADER},
                                   file_cflags={"b.c": ["-DONLY_B=2", "-O1"]})
    assert _fn(path)(5.0) == 13.0
    objects = sorted(argv[argv.index("-o") + 1] for argv in compile_counter if "-c" in argv)
    assert objects == ["a.c.o", "b.c.o"]
    assert len(compile_counter) == 3  # two objects and the link
    other = hc.build_shared_library({"a.c": a, "b.c": b}, name="hexa_multi", extra_files={"offset.h": HEADER},
                                    file_cflags={"b.c": ["-DONLY_B=3"]})
    assert other != path and _fn(other)(5.0) == 18.0
    with pytest.raises(hc.CompilationError, match="b.c"):
        hc.build_shared_library({"a.c": a, "b.c": b}, name="hexa_multi", extra_files={"offset.h": HEADER})
    with pytest.raises(ValueError, match="not compiled"):
        hc.build_shared_library({"a.c": a}, name="x", file_cflags={"offset.h": ["-O1"]})
    with pytest.raises(TypeError):
        hc.build_shared_library({"a.c": a}, name="x", file_cflags={"a.c": "-O1"})


def test_invalid_names_rejected(cache):
    with pytest.raises(ValueError):
        hc.build_shared_library({"../evil.c": SOURCE}, name="x")
    with pytest.raises(ValueError):
        hc.build_shared_library({"a.c": SOURCE}, name="a/b")
    with pytest.raises(ValueError):
        hc.build_shared_library({}, name="x")
    with pytest.raises(ValueError):
        hc.build_shared_library({"only.h": HEADER}, name="x")


def test_missing_compiler_raises(monkeypatch, tmp_path):
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    with pytest.raises(CompilerUnavailableError, match="no working C compiler"):
        hc.find_compiler(refresh=True)
    monkeypatch.delenv("CC")
    monkeypatch.setenv("PATH", str(tmp_path))  # nothing on PATH
    with pytest.raises(CompilerUnavailableError):
        hc.find_compiler(refresh=True)


def test_broken_compiler_raises(monkeypatch, tmp_path):
    fake = tmp_path / "fakecc"
    fake.write_text("#!/bin/sh\necho 'fakecc: cannot compile' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("CC", str(fake))
    with pytest.raises(CompilerUnavailableError, match="cannot compile"):
        hc.find_compiler(refresh=True)


_WORKER = textwrap.dedent("""\
    import ctypes, json, sys, time
    from hexa_sym.compiled import compile as hc
    start, source, header, use_lock = float(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
    from hexa_sym.compiled import cache as hcache
    hcache.USE_BUILD_LOCK = use_lock == "lock"
    while time.time() < start:
        time.sleep(0.001)
    path = hc.build_shared_library({"fn.c": source}, name="hexa_race", extra_files={"offset.h": header})
    f = hc.load_library(path).hexa_test_fn
    f.restype = ctypes.c_double
    f.argtypes = [ctypes.c_double]
    print(json.dumps({"path": str(path), "value": f(25.0)}))
    """)


@pytest.mark.slow
@needs_cc
@pytest.mark.parametrize("use_lock", ["lock", "nolock"])
def test_four_processes_build_the_same_library_concurrently(cache, use_lock):
    """Four processes build the same library into an empty cache at the same moment; all load it.

    With "nolock" the advisory lock is off, so the four compilations really run at once and only the
    atomic renames keep every reader from seeing a partial file.
    """
    env = dict(os.environ)
    env[hc.CACHE_DIR_ENV] = str(cache)
    # a larger source, so that the compilations really overlap
    source = SOURCE + "".join(
        f"double hexa_pad_{i}(double x) {{ return sin(x * {i}.5) * cos(x + {i}.0) + x / {i + 1}.0; }}\n"
        for i in range(400))
    start = time.time() + 3.0  # after every interpreter has started and imported hexa_sym
    procs = [subprocess.Popen([sys.executable, "-c", _WORKER, repr(start), source, HEADER, use_lock],
                              env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(4)]
    results = []
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        results.append(json.loads(out.strip().splitlines()[-1]))
    assert {r["value"] for r in results} == {8.0}
    paths = {r["path"] for r in results}
    assert len(paths) == 1
    assert len(list(cache.glob("*.json"))) == 1
    assert not list(cache.glob(".build-*")), "temporary build folder left behind"
    lib = pathlib.Path(paths.pop())
    meta = json.loads(next(cache.glob("*.json")).read_text())
    assert meta["library"] == lib.name and meta["sha256"] == hcache.sha256_file(lib)
