"""Tests of the hand-written C kernel codegen/hexa_kernels.c (hexa_inv_cond, hexa_singular_values).

The kernel is compiled with the system C compiler into a temporary shared library and called through
ctypes.  References: numpy.linalg.svd where numpy is accurate enough (it is a backward-stable
double-precision SVD, so its sigma_min is only good to ~eps*kappa: ~1e-12 at kappa = 1e4, but
~1e-9..1e-8 at kappa = 1e8), and for kappa = 1e8 an exact construction (dyadic orthogonal factors,
singular values exactly representable) or a 50-digit decimal one-sided Jacobi of the double matrix.
"""
from __future__ import annotations

import ctypes
import os
import pathlib
import shlex
import shutil
import subprocess
import sys
import threading
from decimal import Decimal, localcontext

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
C_TEST = REPO / "codegen" / "tests" / "test_kernels.c"
TOL = 1e-10
KERNEL_SOURCES = ("hexa_kernels.c", "hexa_refine.c")      # the kernel's translation units
EPS = np.finfo(float).eps

FLAG_SETS = {
    # the defaults of hexa_sym.compiled.compile
    "default": ["-O2", "-fPIC", "-shared", "-fno-math-errno", "-ffp-contract=off"],
    # FMA hardware and contraction: exercises the fma() branch of the error-free product
    "native-fma": ["-O3", "-fPIC", "-shared", "-march=native", "-ffp-contract=fast"],
}


def _compiler() -> list[str] | None:
    cands = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc", "clang"]
    for cand in cands:
        parts = shlex.split(cand)
        if parts and shutil.which(parts[0]):
            return [shutil.which(parts[0]), *parts[1:]]
    return None


def _kernel_dir() -> pathlib.Path:
    from hexa_sym.compiled.codegen import csrc_dir
    return csrc_dir()


class Kernel:
    def __init__(self, path: pathlib.Path):
        self.lib = ctypes.CDLL(str(path))
        self.lib.hexa_inv_cond.restype = ctypes.c_double
        self.lib.hexa_inv_cond.argtypes = [ctypes.c_void_p, ctypes.c_int]
        self.lib.hexa_singular_values.restype = None
        self.lib.hexa_singular_values.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p]

    def inv_cond(self, A: np.ndarray, n: int | None = None) -> float:
        F = np.asfortranarray(A, dtype=float)  # the kernel reads column-major
        return self.lib.hexa_inv_cond(F.ctypes.data, F.shape[0] if n is None else n)

    def singular_values(self, A: np.ndarray) -> np.ndarray:
        F = np.asfortranarray(A, dtype=float)
        out = np.empty(F.shape[0])
        self.lib.hexa_singular_values(F.ctypes.data, F.shape[0], out.ctypes.data)
        return out


@pytest.fixture(scope="module", params=["default", pytest.param("native-fma", marks=pytest.mark.slow)])
def kernel(request, tmp_path_factory):
    cc = _compiler()
    if cc is None:
        pytest.skip("no C compiler (cc/gcc/clang or $CC) to build hexa_kernels.c")
    src = [str(_kernel_dir() / f) for f in KERNEL_SOURCES]
    out = tmp_path_factory.mktemp(f"kernel-{request.param}") / "libhexa_kernels.so"
    proc = subprocess.run([*cc, *FLAG_SETS[request.param], "-o", str(out), *src, "-lm"],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        if request.param != "default":
            pytest.skip(f"flags {FLAG_SETS[request.param]} not supported here: {proc.stderr[:300]}")
        pytest.fail(f"hexa_kernels.c does not compile:\n{proc.stderr}")
    return Kernel(out)


# --------------------------------------------------------------------------------------------
# helpers

def _orth(rng, n):
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def _with_singular_values(rng, s):
    n = len(s)
    return _orth(rng, n) @ np.diag(s) @ _orth(rng, n).T


def _rel(a, b):
    return abs(a - b) / abs(b)


def hp_singular_values(A: np.ndarray, prec: int = 50) -> list[Decimal]:
    """Singular values (descending) of the exact double matrix A, one-sided Jacobi in `prec` digits."""
    n = A.shape[0]
    with localcontext() as ctx:
        ctx.prec = prec
        cols = [[Decimal(float(A[i, j])) for i in range(n)] for j in range(n)]
        tol = Decimal(10) ** (-(prec - 8))
        for _ in range(80):
            rotated = False
            for i in range(n - 1):
                for j in range(i + 1, n):
                    x, y = cols[i], cols[j]
                    a = sum(v * v for v in x)
                    b = sum(v * v for v in y)
                    g = sum(u * v for u, v in zip(x, y))
                    if g == 0 or g * g <= tol * tol * a * b:
                        continue
                    rotated = True
                    z = (b - a) / (2 * g)
                    t = (1 if z >= 0 else -1) / (abs(z) + (1 + z * z).sqrt())
                    c = 1 / (1 + t * t).sqrt()
                    s = c * t
                    cols[i] = [c * u - s * v for u, v in zip(x, y)]
                    cols[j] = [s * u + c * v for u, v in zip(x, y)]
            if not rotated:
                break
        return sorted((sum(v * v for v in col).sqrt() for col in cols), reverse=True)


def _dyadic_orthogonal(rng, n):
    """Exactly orthogonal n x n (n >= 4) with entries multiples of 1/4 (so products are exact)."""
    def signed_perm(m):
        m = m[rng.permutation(n)]
        return m * rng.choice([-1.0, 1.0], size=(n, 1))
    q = signed_perm(np.eye(n))
    for _ in range(2):
        v = np.zeros(n)
        v[rng.choice(n, size=4, replace=False)] = 1.0
        q = q - np.outer(v, v @ q) / 2.0  # (I - v v^T / 2) q, exact
        q = signed_perm(q)
    assert np.array_equal(q.T @ q, np.eye(n))
    return q


# --------------------------------------------------------------------------------------------
# accuracy against numpy where numpy is accurate

@pytest.mark.parametrize("n", [3, 6])
def test_random_well_conditioned_matches_numpy(kernel, n):
    rng = np.random.default_rng(10 + n)
    for _ in range(300):
        A = rng.standard_normal((n, n)) + 2.0 * np.eye(n)
        s = np.linalg.svd(A, compute_uv=False)
        if s[0] / s[-1] > 1e3:  # keep numpy's own error (~eps*kappa) far below the tolerance
            continue
        assert _rel(kernel.inv_cond(A), s[-1] / s[0]) < TOL
        np.testing.assert_allclose(kernel.singular_values(A), s, rtol=TOL, atol=0)


@pytest.mark.parametrize("n", [3, 6])
def test_kappa_1e4_matches_numpy(kernel, n):
    rng = np.random.default_rng(20 + n)
    for _ in range(200):
        A = _with_singular_values(rng, np.logspace(0, -4, n))
        s = np.linalg.svd(A, compute_uv=False)
        assert _rel(kernel.inv_cond(A), s[-1] / s[0]) < TOL
        np.testing.assert_allclose(kernel.singular_values(A), s, rtol=TOL, atol=0)


@pytest.mark.parametrize("s", [[3, 3, 3, 1, 1, 1], [1, 1, 1, 1, 1, 1], [2, 2, 1, 1, 0.5, 0.5], [5, 5, 5]])
def test_repeated_singular_values(kernel, s):
    rng = np.random.default_rng(30)
    s = np.array(s, dtype=float)
    for _ in range(100):
        A = _with_singular_values(rng, s)
        ref = np.linalg.svd(A, compute_uv=False)
        assert _rel(kernel.inv_cond(A), ref[-1] / ref[0]) < TOL
        np.testing.assert_allclose(kernel.singular_values(A), ref, rtol=TOL, atol=0)
        np.testing.assert_allclose(kernel.singular_values(A), s, rtol=1e-13, atol=0)


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_identity_and_scaled_identity(kernel, n):
    assert kernel.inv_cond(np.eye(n)) == 1.0
    np.testing.assert_array_equal(kernel.singular_values(np.eye(n)), np.ones(n))
    assert _rel(kernel.inv_cond(-1e-200 * np.eye(n)), 1.0) < 1e-15


# --------------------------------------------------------------------------------------------
# badly conditioned: beyond numpy's accuracy

@pytest.mark.parametrize("n", [3, 6])
def test_kappa_1e8_against_high_precision(kernel, n):
    rng = np.random.default_rng(40 + n)
    worst_kernel = worst_numpy = 0.0
    for _ in range(12):
        A = _with_singular_values(rng, np.logspace(0, -8, n))
        ref = hp_singular_values(A)
        want = float(ref[-1] / ref[0])
        got = kernel.inv_cond(A)
        assert _rel(got, want) < TOL
        np.testing.assert_allclose(kernel.singular_values(A), [float(v) for v in ref], rtol=TOL, atol=0)
        s_np = np.linalg.svd(A, compute_uv=False)
        worst_kernel = max(worst_kernel, _rel(got, want))
        worst_numpy = max(worst_numpy, _rel(s_np[-1] / s_np[0], want))
        # numpy is a backward-stable double SVD: agreement to ~eps*kappa is all one can ask of it
        assert _rel(got, s_np[-1] / s_np[0]) < 1e3 * EPS * 1e8
    assert worst_kernel < 1e-13, worst_kernel  # typically ~1e-15, vs ~1e-9 for numpy


def test_kappa_2e27_exact_dyadic_construction(kernel):
    """A = U diag(s) V^T computed exactly: s are the exact singular values of the double matrix."""
    rng = np.random.default_rng(50)
    cases = [
        [1.0, 2.0**-5, 2.0**-11, 2.0**-16, 2.0**-21, 2.0**-27],   # kappa = 1.3e8
        [1.0, 2.0**-2, 2.0**-4, 2.0**-7, 2.0**-10, 2.0**-13],     # kappa = 8.2e3
        [1.0, 0.5, 2.0**-12, 3 * 2.0**-28, 2.0**-27, 2.0**-27],  # cluster at the bottom
        [1.5, 1.5, 1.5, 1.5, 1.5, 2.0**-27],                      # repeated top
    ]
    for s in cases:
        s = np.array(s)
        want = s.min() / s.max()
        for _ in range(40):
            U, V = _dyadic_orthogonal(rng, 6), _dyadic_orthogonal(rng, 6)
            A = U @ np.diag(s) @ V.T
            A2 = (U * s) @ V.T  # another summation order: same bits iff exact
            assert np.array_equal(A, A2)
            assert _rel(kernel.inv_cond(A), want) < TOL
            np.testing.assert_allclose(kernel.singular_values(A), np.sort(s)[::-1], rtol=TOL, atol=0)


# --------------------------------------------------------------------------------------------
# singular, non-finite and invalid input

@pytest.mark.parametrize("n", [3, 6])
def test_rank_deficient_is_rounding_level(kernel, n):
    rng = np.random.default_rng(60 + n)
    for rank in range(1, n):
        s = np.r_[np.linspace(1.0, 0.5, rank), np.zeros(n - rank)]
        for _ in range(30):
            A = _with_singular_values(rng, s)
            r = kernel.inv_cond(A)
            assert 0.0 <= r < 1e-14


def test_zero_row_or_column_is_exactly_zero(kernel):
    rng = np.random.default_rng(70)
    for n in (2, 3, 6):
        for k in range(n):
            A = rng.standard_normal((n, n))
            A[:, k] = 0.0
            assert kernel.inv_cond(A) == 0.0
            A = rng.standard_normal((n, n))
            A[k, :] = 0.0
            assert kernel.inv_cond(A) == 0.0


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("n", [3, 6])
def test_non_finite_input_gives_nan(kernel, bad, n):
    A = np.random.default_rng(80).standard_normal((n, n))
    A[n - 1, 1] = bad
    assert np.isnan(kernel.inv_cond(A))
    assert np.isnan(kernel.singular_values(A)).all()


def test_zero_matrix_and_invalid_n(kernel):
    assert np.isnan(kernel.inv_cond(np.zeros((6, 6))))
    np.testing.assert_array_equal(kernel.singular_values(np.zeros((6, 6))), np.zeros(6))
    A = np.eye(7)
    assert np.isnan(kernel.inv_cond(A, n=0))
    assert np.isnan(kernel.inv_cond(A, n=7))


def test_transpose_and_extreme_scaling(kernel):
    rng = np.random.default_rng(90)
    for _ in range(50):
        A = _with_singular_values(rng, np.logspace(0, -6, 6))
        r = kernel.inv_cond(A)
        assert _rel(kernel.inv_cond(A.T), r) < 1e-13
        assert _rel(kernel.inv_cond(A * 2.0**900), r) < 1e-14
        # 1e300 is not a power of two: A * 1e300 is a (rounded) different matrix, kappa = 1e6
        assert _rel(kernel.inv_cond(A * 1e300), r) < 1e3 * EPS * 1e6
        assert _rel(kernel.inv_cond(A * 2.0**-1000), r) < 1e-6  # partly subnormal entries


def test_reentrant_from_threads(kernel):
    """ctypes releases the GIL, so these calls really run concurrently."""
    rng = np.random.default_rng(100)
    mats = [_with_singular_values(rng, np.logspace(0, -rng.uniform(0, 8), 6)) for _ in range(64)]
    expected = [kernel.inv_cond(A) for A in mats]
    errors = []

    def work():
        for _ in range(50):
            for A, e in zip(mats, expected):
                if kernel.inv_cond(A) != e:
                    errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors


# --------------------------------------------------------------------------------------------
# the C test program

@pytest.mark.slow
def test_c_test_program(tmp_path):
    cc = _compiler()
    if cc is None:
        pytest.skip("no C compiler (cc/gcc/clang or $CC)")
    if not C_TEST.is_file():
        pytest.skip(f"{C_TEST} not present (installed package without the source tree)")
    codegen = C_TEST.parents[1]
    if shutil.which("make"):
        cmd = ["make", "-s", "-C", str(codegen), "-f", "Makefile.tests", "test", f"BUILD={tmp_path}",
               f"CC={shlex.join(cc)}"]
    else:
        exe = tmp_path / "test_kernels"
        subprocess.run([*cc, "-O2", "-std=c99", f"-I{codegen}", "-o", str(exe), str(C_TEST),
                        *(str(codegen / f) for f in KERNEL_SOURCES), "-lm"], check=True)
        cmd = [str(exe)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(proc.stdout[-3000:])
    assert proc.returncode == 0, proc.stdout[-5000:] + proc.stderr[-5000:]
    assert "checks passed" in proc.stdout
