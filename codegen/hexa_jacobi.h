/*
 * hexa_jacobi.h - building blocks shared by hexa_kernels.c (the SVD stages and the API) and
 * hexa_refine.c (the double-double refinement): build checks, inner products, the one-sided Jacobi
 * sweep and the work space of one decomposition.  Internal to the kernels, not an API: every function
 * is static inline, so each file gets copies unrolled for its sizes.
 */
#ifndef HEXA_JACOBI_H
#define HEXA_JACOBI_H

#include <float.h>
#include <math.h>

#include "hexa_kernels.h"

#if defined(__FAST_MATH__)
#error "hexa_sym's kernels rely on IEEE semantics (NaN tests, error-free transformations): do not compile them with -ffast-math"
#endif
/* FLT_EVAL_METHOD 2 (x87) would evaluate double in long double; 0, 1 and the
 * ISO/IEC TS 18661-3 values 16, 32, 64 (e.g. 16 with AVX512-FP16) keep double. */
#if defined(FLT_EVAL_METHOD) && (FLT_EVAL_METHOD == 2 || FLT_EVAL_METHOD > 64)
#error "hexa_sym's kernels need double arithmetic without excess precision (x87): use SSE2 (-msse2 -mfpmath=sse)"
#endif

#if defined(__GNUC__) || defined(__clang__)
#define HEXA_INLINE static inline __attribute__((always_inline))
#else
#define HEXA_INLINE static inline
#endif

#define MAXN HEXA_KERNELS_MAXN

/* Full unrolling of the round loops of a sweep, so that the pair indices are
 * compile-time constants: ~20% faster at -O2 (GCC >= 8 and Clang know this
 * pragma; other compilers ignore it). */
#if (defined(__GNUC__) && __GNUC__ >= 8) || defined(__clang__)
#define HEXA_UNROLL _Pragma("GCC unroll 8")
#else
#define HEXA_UNROLL
#endif

/* ------------------------------------------------------------------------ */
/* Building blocks                                                          */
/* ------------------------------------------------------------------------ */

/* Inner product with two interleaved accumulators (short dependency chain). */
HEXA_INLINE double dot_n(const double *x, const double *y, const int n)
{
    double s0 = x[0] * y[0], s1 = 0.0;
    int i;
    if (n > 1)
        s1 = x[1] * y[1];
    for (i = 2; i + 1 < n; i += 2) {
        s0 += x[i] * y[i];
        s1 += x[i + 1] * y[i + 1];
    }
    if ((n & 1) && n > 1)
        s0 += x[n - 1] * y[n - 1];
    return s0 + s1;
}

/* One Jacobi rotation of the column pair (x, y) if they are not orthogonal to
 * tolerance (g^2 <= tol2 |x|^2 |y|^2).  Returns 1 if a rotation was applied. */
HEXA_INLINE int rotate_pair(double *x, double *y, const int n, const double tol2)
{
    const double a1 = dot_n(x, x, n);
    const double a2 = dot_n(y, y, n);
    const double g = dot_n(x, y, n);
    double c, s;
    int i;
    if (!(g * g > tol2 * a1 * a2))
        return 0;
    {
        const double dlt = a2 - a1;
        const double g2 = 2.0 * g;
        const double dd = dlt * dlt, gg = g2 * g2;
        if (gg <= 1e-5 * dd) {
            /* Small angle (|t| < 1.6e-3): t = g/dlt is the optimal tangent to a
             * relative O(t^2), leaving an O(t^2 g) residual for the next sweep;
             * c = (1+t^2)^(-1/2) by its series (truncation < 5e-18) and s = t c, so
             * the rotation is orthogonal to rounding. */
            const double t = g / dlt;
            const double t2 = t * t;
            const double w = t2 * (0.5 - 0.375 * t2); /* 1 - c */
            c = 1.0 - w;
            s = t - t * w;
        } else {
            /* Rutishauser's smaller angle t = 2g sgn(dlt) / (|dlt| + D), with
             * D = sqrt(dlt^2 + 4g^2).  With P = |dlt| + D (no cancellation),
             * 1 + t^2 = 2D/P, so c = P / sqrt(2DP), s = 2g sgn(dlt) / sqrt(2DP),
             * and 2DP = 2D|dlt| + 2D^2 keeps the square roots in parallel. */
            const double D = sqrt(dd + gg);
            const double P = D + fabs(dlt);
            const double q = sqrt(2.0 * D * fabs(dlt) + 2.0 * (dd + gg));
            c = P / q;
            s = copysign(g2, dlt * g) / q;
        }
    }
    for (i = 0; i < n; i++) {
        const double xi = x[i], yi = y[i];
        x[i] = c * xi - s * yi;
        y[i] = s * xi + c * yi;
    }
    return 1;
}

/* One-sided Jacobi on the ncols columns (length n, leading dimension n) of X in
 * round-robin order: in round r the pairs are (circle position q, position
 * m-1-q), position 0 fixed and the others rotating.  Returns the sweeps done. */
HEXA_INLINE int jacobi_columns(double *X, const int n, const int ncols, const double tol2)
{
    const int m = ncols + (ncols & 1);
    int sweep;
    if (ncols < 2)
        return 0;
    for (sweep = 0; sweep < HEXA_KERNELS_MAX_SWEEPS; sweep++) {
        int rotated = 0, r, q;
        HEXA_UNROLL
        for (r = 0; r < m - 1; r++) {
            HEXA_UNROLL
            for (q = 0; q < m / 2; q++) {
                const int p1 = q == 0 ? 0 : ((q + r) % (m - 1)) + 1;
                const int p2 = ((m - 1 - q + r) % (m - 1)) + 1;
                if (p1 < ncols && p2 < ncols)
                    rotated |= rotate_pair(X + p1 * n, X + p2 * n, n, tol2);
            }
        }
        if (!rotated)
            return sweep + 1;
    }
    return sweep;
}

/* Work space of one decomposition. */
typedef struct {
    double W[MAXN * MAXN]; /* A P = Q1 R1: Householder vectors below the diagonal */
    double v0[MAXN], rb[MAXN];
    double X[MAXN * MAXN]; /* converged columns sigma_k y_k (y_k left singular vectors of R1) */
    double sv[MAXN];       /* |x_k| */
    int perm[MAXN];
} svd_work;

/* Refine sv[idx[0..m-1]] of a decomposition of S (hexa_refine.c). */
void hexa_refine(const double *S, int n, svd_work *wk, const int *idx, int m);

#endif /* HEXA_JACOBI_H */
