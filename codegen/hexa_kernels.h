/*
 * hexa_kernels.h - hand-written numerical kernels of hexa_sym.
 *
 * Pure C99, depends only on libm, no allocation, no global state: every
 * function is reentrant and thread-safe.
 *
 * Matrices are dense, n x n, stored column-major (A[i + j*n] = A(i, j)), which
 * is how CasADi lays out dense outputs.  n must satisfy 1 <= n <= HEXA_KERNELS_MAXN.
 */
#ifndef HEXA_KERNELS_H
#define HEXA_KERNELS_H

#ifdef __cplusplus
extern "C" {
#endif

/** Largest matrix order the kernels accept. */
#define HEXA_KERNELS_MAXN 6

/** Maximum number of Jacobi sweeps before giving up on convergence. */
#define HEXA_KERNELS_MAX_SWEEPS 30

/**
 * 2-norm inverse condition number sigma_min / sigma_max of the n x n matrix A.
 *
 * One-sided (Hestenes) Jacobi SVD of a local copy of A (after two QR
 * preconditioning steps), with sigma_min refined in double-double arithmetic when
 * it is small, so the result keeps a relative accuracy of ~1e-15 even for
 * kappa = 1e8 (the eigenvalues of A^T A would square the condition number, and a
 * plain double-precision SVD, numpy's included, is only good to ~eps*kappa).
 *
 * Returns a value in [0, 1]:
 *  - 0.0 exactly when A has a zero row or column, or the computed sigma_min is 0;
 *    for other singular matrices the result is at rounding level (<~ n*eps), as
 *    with any floating-point SVD;
 *  - NaN when an entry of A is NaN or +-Inf, when A is all zero, or when n is
 *    outside [1, HEXA_KERNELS_MAXN].
 */
double hexa_inv_cond(const double *A, int n);

/**
 * Singular values of the n x n column-major matrix A, sorted descending, into
 * s[0..n-1] (meant for testing; same algorithm as hexa_inv_cond).  Non-finite
 * input fills s with NaN; an all-zero matrix yields all-zero singular values.
 * Nothing is written when n is outside [1, HEXA_KERNELS_MAXN].
 */
void hexa_singular_values(const double *A, int n, double *s);

#ifdef __cplusplus
}
#endif

#endif /* HEXA_KERNELS_H */
