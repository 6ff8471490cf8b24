/*
 * cond_small.h - 2-norm inverse condition number sigma_min / sigma_max of a 3x3 matrix, for the batch
 * loop of 3-DOF robots (robot_batch.c with ROBOT_NDOF == 3).  Header-only (static inline), pure C99 +
 * libm, no allocation, no global state: reentrant.
 *
 * Algorithm: one-sided Jacobi (Hestenes; Demmel and Veselic 1992) on the columns of A, column-major
 * (as CasADi lays matrices out).  Each rotation of a column pair (p, q) makes the two columns
 * orthogonal; after convergence (every pair orthogonal to |a_p . a_q| <= 1e-15 |a_p| |a_q|, at most 30 sweeps) the column
 * norms are the singular values.  It works on A itself, not on its Gram matrix, so sigma_min keeps
 * its relative accuracy (a few eps) down to near-singular matrices, where the Gram route would lose
 * half the digits.  The matrix is scaled by its largest entry first (no overflow or underflow).
 *
 * Contract (that of hexa_inv_cond of hexa_kernels.h): NaN for a matrix with a NaN or infinite entry
 * and for the zero matrix; 0.0 for an exactly singular matrix with a zero column; otherwise
 * sigma_min / sigma_max in [0, 1].
 */
#ifndef COND_SMALL_H
#define COND_SMALL_H

#include <math.h>

/** sigma_min / sigma_max of the 3x3 column-major matrix A (see above). */
static inline double inv_cond3(const double *A) {
    double a[9], amax = 0.0, nrm[3], smin, smax;
    int k, sweep, p, q, rotated;
    for (k = 0; k < 9; ++k) {
        if (!isfinite(A[k])) return NAN;
        amax = fabs(A[k]) > amax ? fabs(A[k]) : amax;
    }
    if (amax == 0.0) return NAN;
    for (k = 0; k < 9; ++k) a[k] = A[k] / amax;
    for (sweep = 0; sweep < 30; ++sweep) {
        rotated = 0;
        for (p = 0; p < 2; ++p) {
            for (q = p + 1; q < 3; ++q) {
                double *x = a + 3 * p, *y = a + 3 * q;
                double alpha = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
                double beta = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
                double gamma = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
                if (fabs(gamma) <= 1e-15 * sqrt(alpha * beta)) continue;
                double zeta = (beta - alpha) / (2.0 * gamma);
                double t = (zeta >= 0.0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
                for (k = 0; k < 3; ++k) {
                    double xk = x[k];
                    x[k] = c * xk - s * y[k];
                    y[k] = s * xk + c * y[k];
                }
                rotated = 1;
            }
        }
        if (!rotated) break;
    }
    for (k = 0; k < 3; ++k) nrm[k] = sqrt(a[3 * k] * a[3 * k] + a[3 * k + 1] * a[3 * k + 1] + a[3 * k + 2] * a[3 * k + 2]);
    smin = smax = nrm[0];
    for (k = 1; k < 3; ++k) {
        smin = nrm[k] < smin ? nrm[k] : smin;
        smax = nrm[k] > smax ? nrm[k] : smax;
    }
    return smin / smax;
}

#endif
