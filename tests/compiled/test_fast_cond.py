"""The inverse condition number the batch loops use (hexa_batch.c: Gram eigenvalues by tridiagonal QL,
Jacobi fallback below 1/k = 1e-2) against numpy's SVD."""
import ctypes

import numpy as np
import pytest

from hexa_sym.errors import CompilerUnavailableError


@pytest.fixture(scope="module")
def fast6():
    from hexa_sym.compiled.codegen import compiled_library
    try:
        lib = compiled_library()._lib
    except CompilerUnavailableError as exc:
        pytest.skip(str(exc))
    f = lib.hexa_inv_cond_fast6
    f.argtypes, f.restype = [ctypes.POINTER(ctypes.c_double)], ctypes.c_double

    def call(A):
        a = np.asfortranarray(A, dtype=float)   # column-major as CasADi lays out dense matrices
        return f(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
    return call


def _with_singular_values(rng, s):
    U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    V, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    return U @ np.diag(s) @ V.T


def _ref(A):
    s = np.linalg.svd(A, compute_uv=False)
    return s[-1] / s[0]


def test_random_well_conditioned(fast6, rng):
    for _ in range(300):
        A = rng.normal(size=(6, 6)) * rng.uniform(0.01, 100)
        ref = _ref(A)
        assert fast6(A) == pytest.approx(ref, rel=1e-10)


@pytest.mark.parametrize("inv_k", [0.5, 0.05, 1.2e-2, 0.9e-2, 1e-4, 1e-7])
def test_conditioning_range_including_fallback(fast6, rng, inv_k):
    for _ in range(20):
        s = np.sort(np.r_[1.0, inv_k, rng.uniform(inv_k, 1.0, 4)])[::-1]
        A = _with_singular_values(rng, s)
        assert fast6(A) == pytest.approx(_ref(A), rel=1e-10)


@pytest.mark.parametrize("s", [[3, 3, 3, 1, 1, 1], [1] * 6, [2, 2, 1, 1, 0.5, 0.5], [5, 1, 1, 1, 1, 1]])
def test_repeated_singular_values(fast6, rng, s):
    A = _with_singular_values(rng, np.array(s, float))
    assert fast6(A) == pytest.approx(min(s) / max(s), rel=1e-10)
    assert fast6(np.diag(np.array(s, float))) == pytest.approx(min(s) / max(s), rel=1e-12)


def test_singular_and_non_finite(fast6):
    A = np.eye(6)
    A[5, 5] = 0.0
    assert fast6(A) == 0.0
    A[0, 0] = np.nan
    assert np.isnan(fast6(A))
    assert np.isnan(fast6(np.zeros((6, 6))))
    A = np.eye(6)
    A[2, 3] = np.inf
    assert np.isnan(fast6(A))
