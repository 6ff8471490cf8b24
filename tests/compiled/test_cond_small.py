"""codegen/cond_small.h (1/cond_2 of 3x3 matrices, one-sided Jacobi) against numpy's SVD."""
import ctypes

import numpy as np
import pytest

from hexa_sym.compiled.codegen import csrc_dir
from hexa_sym.compiled.compile import build_shared_library, load_library
from hexa_sym.errors import CompilerUnavailableError

WRAPPER = """
#include "cond_small.h"
void inv_cond3_batch(long n, const double *A, double *out) {
    long k;
    for (k = 0; k < n; ++k) out[k] = inv_cond3(A + 9 * k);
}
"""


@pytest.fixture(scope="module")
def kernel():
    try:
        path = build_shared_library({"cond_small_test.c": WRAPPER,
                                     "cond_small.h": (csrc_dir() / "cond_small.h").read_text()},
                                    name="cond_small_test")
    except CompilerUnavailableError as exc:
        pytest.skip(f"no C compiler: {exc}")
    lib = load_library(path)
    dp = ctypes.POINTER(ctypes.c_double)
    lib.inv_cond3_batch.argtypes = [ctypes.c_long, dp, dp]

    def run(A):
        A = np.asarray(A, float)
        cm = np.ascontiguousarray(A.transpose(0, 2, 1))           # column-major, as CasADi stores
        out = np.empty(len(A))
        lib.inv_cond3_batch(len(A), cm.ctypes.data_as(dp), out.ctypes.data_as(dp))
        return out
    return run


def svd_inv_cond(A):
    s = np.linalg.svd(A, compute_uv=False)
    return s[:, -1] / s[:, 0]


def test_random_matrices(kernel, rng):
    A = rng.normal(size=(5000, 3, 3)) * 10.0 ** rng.uniform(-8, 8, (5000, 1, 1))
    # both have a backward error of a few eps·‖A‖: σ_min/σ_max agrees to a few eps absolutely
    np.testing.assert_allclose(kernel(A), svd_inv_cond(A), rtol=1e-13, atol=1e-15)


def test_near_singular_and_structured(kernel, rng):
    """σ_min down to 1e-14 σ_max: the Jacobi kernel keeps σ_min's relative accuracy (the Gram route would not)."""
    U, _, Vt = np.linalg.svd(rng.normal(size=(600, 3, 3)))
    s = np.column_stack([np.ones(600), 10.0 ** rng.uniform(-14, 0, 600), 10.0 ** rng.uniform(-14, 0, 600)])
    s = -np.sort(-s, axis=1)
    A = np.einsum("nij,nj,njk->nik", U, s, Vt)
    got, ref = kernel(A), svd_inv_cond(A)
    # reference of the constructed matrix: s_min / s_max up to the rounding of forming A (~eps ‖A‖)
    np.testing.assert_allclose(got, ref, rtol=1e-8, atol=4e-16)
    np.testing.assert_allclose(got[ref > 1e-6], ref[ref > 1e-6], rtol=1e-9)
    # exact structure: diagonal, permutation, repeated singular values, rank-deficient with a zero column
    D = np.array([np.diag([3.0, 2.0, 1e-9]), np.eye(3)[[2, 0, 1]] * 5.0, np.eye(3) * 7.0,
                  [[1.0, 2.0, 0.0], [3.0, 4.0, 0.0], [5.0, 6.0, 0.0]]])
    np.testing.assert_allclose(kernel(D), [1e-9 / 3.0, 1.0, 1.0, 0.0], rtol=1e-14, atol=0)


def test_non_finite_and_zero(kernel):
    A = np.zeros((3, 3, 3))
    A[1] = np.eye(3); A[1, 0, 1] = np.nan
    A[2] = np.eye(3); A[2, 2, 2] = np.inf
    assert np.isnan(kernel(A)).all()
