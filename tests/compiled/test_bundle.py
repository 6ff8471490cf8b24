"""The standalone C bundle and the cached library under concurrent first builds."""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import hexa_sym
from hexa_sym.robots.hexa import paper

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("CC", "cc")) is None or shutil.which("make") is None,
                                reason="needs a C compiler and make")


@pytest.mark.slow
def test_bundle_builds_and_matches_python(tmp_path):
    out = tmp_path / "bundle"
    r = subprocess.run([sys.executable, "-m", "hexa_sym.cli", "codegen", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for name in ("hexa_gen.c", "hexa_gen.h", "hexa_batch.h", "hexa_kernels.c", "hexa_refine.c", "hexa_jacobi.h",
                 "batch_common.h", "Makefile", "example.c"):
        assert (out / name).is_file(), name
    subprocess.run(["make", "-s", "-C", str(out)], check=True, capture_output=True)
    printed = subprocess.run([str(out / "example")], check=True, capture_output=True, text=True).stdout
    vals = dict(line.split() for line in printed.strip().splitlines())
    d = paper.table2_point(60)
    loc = hexa_sym.local_indices(d, [0, 0, 0.30, 0, 0, 0], backend="casadi")
    glo = hexa_sym.global_indices(d, backend="casadi")
    # printed with 15 significant digits; agreement to ≥ 10 is the contract
    assert float(vals["inv_kJ"]) == pytest.approx(loc.inv_kJ[0], rel=1e-10)
    assert float(vals["inv_kM"]) == pytest.approx(loc.inv_kM[0], rel=1e-10)
    assert float(vals["eta_J"]) == pytest.approx(glo.eta_J[0], rel=1e-10)
    assert float(vals["eta_M"]) == pytest.approx(glo.eta_M[0], rel=1e-10)
    assert float(vals["theta_1"]) == pytest.approx(loc.theta[0, 0], rel=1e-10)
    assert float(vals["M_00"]) == pytest.approx(loc.M[0, 0, 0], rel=1e-10)
    assert vals["singular"] == "0"
    assert len(vals["inv_kJ"].replace(".", "").lstrip("0")) >= 10


_CHILD = """
import json, sys
from hexa_sym import global_indices
from hexa_sym.robots.hexa import paper
from hexa_sym.compiled.evaluator import get_evaluator
g = global_indices(paper.table2_designs())
print(json.dumps({"backend": get_evaluator().backend, "eta_J": g.eta_J.tolist(), "eta_M": g.eta_M.tolist()}))
"""


@pytest.mark.slow
def test_four_processes_build_the_same_library_at_once(tmp_path):
    env = dict(os.environ, HEXA_SYM_CACHE_DIR=str(tmp_path / "cache"))
    procs = [subprocess.Popen([sys.executable, "-c", _CHILD], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(4)]
    results = []
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        results.append(json.loads(out.strip().splitlines()[-1]))
    ref = hexa_sym.global_indices(paper.table2_designs(), backend="casadi")
    for r in results:
        assert r["backend"] == "compiled"
        np.testing.assert_allclose(r["eta_J"], ref.eta_J, rtol=1e-10)
        np.testing.assert_allclose(r["eta_M"], ref.eta_M, rtol=1e-10)
    libs = [p for p in (tmp_path / "cache").rglob("*") if p.suffix in (".so", ".dylib", ".dll")]
    assert len(libs) == 1, libs


def test_no_compiler_falls_back_to_the_vm_with_a_warning(tmp_path):
    code = ("import warnings, json\n"
            "with warnings.catch_warnings(record=True) as w:\n"
            "    warnings.simplefilter('always')\n"
            "    from hexa_sym import global_indices\n"
            "    from hexa_sym.robots.hexa import paper\n"
            "    from hexa_sym.compiled.evaluator import get_evaluator\n"
            "    g = global_indices(paper.table2_point(60))\n"
            "print(json.dumps({'backend': get_evaluator().backend, 'eta_J': float(g.eta_J[0]),\n"
            "                  'warnings': [str(x.message) for x in w]}))\n")
    env = dict(os.environ, CC=str(tmp_path / "no-such-cc"), HEXA_SYM_CACHE_DIR=str(tmp_path / "cache"))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["backend"] == "casadi"
    assert any("falling back" in m for m in out["warnings"])
    assert out["eta_J"] == pytest.approx(0.44926, abs=1e-4)
