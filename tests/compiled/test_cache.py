"""The compiled-library cache fails over to a private temporary cache and loads only what it may trust."""
import ctypes
import json
import logging
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from hexa_sym.compiled import cache as hcache
from hexa_sym.compiled import compile as hc
from hexa_sym.errors import CompilerUnavailableError

REPO = Path(__file__).resolve().parents[2]
SOURCE = "double hexa_cache_fn(double x) { return 3.0 * x + 1.0; }\n"
P60 = "r_B=0.1912,r_P=0.1498,theta_P=119.9891,l1=0.25,l2=0.4162"


def _has_cc() -> bool:
    try:
        hc.find_compiler()
        return True
    except CompilerUnavailableError:
        return False


needs_cc = pytest.mark.skipif(not _has_cc(), reason="no working C compiler")


@pytest.fixture(autouse=True)
def fresh_choice():
    """Every test decides the cache anew (the choice is remembered per process)."""
    hcache.forget_cache_choice()
    yield
    hcache.forget_cache_choice()


def _value(path) -> float:
    f = hc.load_library(path).hexa_cache_fn
    f.restype, f.argtypes = ctypes.c_double, [ctypes.c_double]
    return f(2.0)


def _warnings(caplog):
    return [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]


@needs_cc
@pytest.mark.parametrize("where", ["not_creatable", "a_file", "read_only"])
def test_unusable_cache_dir_falls_back_with_one_warning(where, tmp_path, monkeypatch, caplog):
    if where == "not_creatable":
        root = Path("/proc/hexa_sym_no_such/cache")
    elif where == "a_file":
        root = tmp_path / "cachefile"
        root.write_text("x")
    else:
        root = tmp_path / "ro"
        root.mkdir(mode=0o500)
        if os.access(root, os.W_OK):                     # root ignores permissions: simulate the answer
            real = os.access
            monkeypatch.setattr(hcache.os, "access", lambda p, m, **k: False if str(p) == str(root)
                                else real(p, m, **k))
    monkeypatch.setenv(hc.CACHE_DIR_ENV, str(root))
    with caplog.at_level(logging.WARNING, logger="hexa_sym"):
        a = hc.build_shared_library({"fn.c": SOURCE}, name="hexa_cache_t")
        b = hc.build_shared_library({"fn.c": SOURCE}, name="hexa_cache_t")
    assert _value(a) == 7.0 and a == b                          # correct, and built once
    assert not str(a).startswith(str(root))
    w = _warnings(caplog)
    assert len(w) == 1 and str(root) in w[0] and "temporary cache" in w[0] and hc.CACHE_DIR_ENV in w[0]


@needs_cc
@pytest.mark.parametrize("problem", ["group_writable", "other_owner"])
def test_untrusted_cache_dir_is_not_loaded_from(problem, tmp_path, monkeypatch, caplog):
    root = tmp_path / "cache"
    monkeypatch.setenv(hc.CACHE_DIR_ENV, str(root))
    good = hc.build_shared_library({"fn.c": SOURCE}, name="hexa_cache_t")
    assert good.parent == root
    hcache.forget_cache_choice()
    if problem == "group_writable":
        root.chmod(0o775)
        word = "writable by group or others"
    else:
        if os.getuid() != 0:
            pytest.skip("changing a folder's owner needs root")
        os.chown(root, 65534, 65534)
        word = "owned by uid 65534"
    with caplog.at_level(logging.WARNING, logger="hexa_sym"):
        lib = hc.build_shared_library({"fn.c": SOURCE}, name="hexa_cache_t")
    assert lib.parent != root and _value(lib) == 7.0            # rebuilt privately, never loaded from root
    w = _warnings(caplog)
    assert len(w) == 1 and word in w[0] and str(root) in w[0]


@needs_cc
def test_untrusted_library_file_is_rebuilt(tmp_path, monkeypatch, caplog):
    root = tmp_path / "cache"
    monkeypatch.setenv(hc.CACHE_DIR_ENV, str(root))
    lib = hc.build_shared_library({"fn.c": SOURCE}, name="hexa_cache_t")
    assert lib.stat().st_mode & 0o022 == 0                       # never group/other-writable
    lib.chmod(0o666)
    with caplog.at_level(logging.WARNING, logger="hexa_sym"):
        again = hc.build_shared_library({"fn.c": SOURCE}, name="hexa_cache_t")
    assert any("writable by group or others" in m for m in _warnings(caplog))
    assert again.stat().st_mode & 0o022 == 0 and _value(again) == 7.0


def test_no_folder_at_all_is_a_compiler_unavailable_error(monkeypatch):
    monkeypatch.setenv(hc.CACHE_DIR_ENV, "/proc/hexa_sym_no_such/cache")
    monkeypatch.setattr(hcache, "_private", [])

    def no_tmp(*a, **k):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(tempfile, "mkdtemp", no_tmp)
    with pytest.raises(CompilerUnavailableError, match=hc.CACHE_DIR_ENV):
        hcache.usable_cache_dir()


@needs_cc
def test_first_use_compile_says_what_and_how_long(tmp_path, monkeypatch, caplog):
    monkeypatch.setenv(hc.CACHE_DIR_ENV, str(tmp_path / "c"))
    with caplog.at_level(logging.INFO, logger="hexa_sym.compiled.compile"):
        hc.build_shared_library({"fn.c": SOURCE}, name="hexa_cache_t")
    msgs = [r.getMessage() for r in caplog.records]
    assert any("first use" in m and "about" in m for m in msgs)
    assert any(m.startswith("compiled hexa_cache_t") and " s " in m for m in msgs)


def test_compiler_missing_warning_does_not_repeat_itself(monkeypatch, tmp_path):
    from hexa_sym.compiled import codegen
    from hexa_sym.compiled.evaluator import Evaluator
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    codegen.compiled_library.cache_clear()
    try:
        with pytest.warns(RuntimeWarning) as rec:
            ev = Evaluator(backend="compiled")
    finally:
        codegen.compiled_library.cache_clear()
    assert ev.backend == "casadi"
    text = str(rec[0].message)
    assert text.count("no working C compiler") == 1 and "virtual machine" in text


@needs_cc
@pytest.mark.slow
def test_cli_with_unwritable_cache_gives_the_same_numbers(tmp_path):
    """`hexa evaluate` with an unusable cache: one warning, the same indices as CasADi's VM."""
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               HEXA_SYM_CACHE_DIR="/proc/hexa_sym_no_such/cache")
    cmd = [sys.executable, "-m", "hexa_sym.cli", "evaluate", "--design", P60, "--json"]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    warn = [ln for ln in p.stderr.splitlines() if "warning" in ln]
    assert len(warn) == 1 and "temporary cache" in warn[0]
    q = subprocess.run(cmd + ["--backend", "casadi"], env=env, capture_output=True, text=True, timeout=300)
    a, b = json.loads(p.stdout), json.loads(q.stdout)
    np.testing.assert_allclose([a["eta_J"], a["eta_M"]], [b["eta_J"], b["eta_M"]], rtol=1e-12)
    assert not [x for x in Path(tempfile.gettempdir()).glob("hexa_sym_cache_*") if x.stat().st_mtime > 0
                and str(x) in p.stderr and x.exists()], "the temporary cache must be removed at exit"
