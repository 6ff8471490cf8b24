/*
 * hexa_kernels.c - 2-norm inverse condition number and singular values of small
 * dense matrices by one-sided Jacobi SVD (see hexa_kernels.h for the API).  Steps
 * 1-3 and the API are here; the building blocks (inner product, Jacobi sweep)
 * are in hexa_jacobi.h, step 4 in hexa_refine.c.
 *
 * Algorithm, for an n x n matrix A (n <= 6, column-major):
 *
 *  1. Reject non-finite input (NaN result).  A zero row or column means A is
 *     exactly singular: hexa_inv_cond returns 0.0 at once.  If max|a_ij| is
 *     outside [2^-200, 2^200], A is scaled by an exact power of two (the ratio
 *     sigma_min / sigma_max is unchanged) so that squares cannot over/underflow.
 *  2. Preconditioning (Drmac & Veselic): Householder QR with column pivoting,
 *     A P = Q1 R1, then an unpivoted QR R1^T = Q2 R2, and one-sided Jacobi on
 *     X = R2^T instead of A.  This saves one to two of the ~5-6 sweeps Jacobi
 *     needs on A itself (the more, the worse conditioned A is).  Since
 *     R1 = R2^T Q2^T, the converged columns of X are sigma_k y_k with y_k the
 *     left singular vectors of R1, and Q1 y_k are those of A.
 *  3. One-sided (Hestenes) Jacobi on the columns of X until every pair satisfies
 *     |x_i . x_j| <= n*eps*|x_i||x_j| (at most HEXA_KERNELS_MAX_SWEEPS sweeps; in
 *     practice 2-6, incl. the final check sweep).  Pairs are visited in round-robin (tournament)
 *     order, so the n/2 rotations of a round are independent and overlap in the
 *     CPU pipeline.  Norms and inner products are recomputed for every pair (no
 *     drifting running norms); nearly-converged pairs (|tan| < 1.6e-3) use a
 *     division-only rotation, orthogonal to rounding like the exact one.
 *  4. Refinement of the small singular values.  In double precision every
 *     backward-stable SVD (this Jacobi, LAPACK's bidiagonal SVD used by numpy)
 *     gets sigma_min only to a relative error of about eps*kappa: ~1e-9..1e-8 at
 *     kappa = 1e8, measured.  So when sigma_min < 1e-3 sigma_max, for sigma_min
 *     and the singular values within a factor 2 of it, b_k = A^T (Q1 y_k) is
 *     recomputed from the original A in double-double arithmetic (error-free
 *     products and sums, the Dot2 algorithm of Ogita, Rump & Oishi), and
 *     one-sided Jacobi is re-run on those few columns b_k.  The Q1 y_k are
 *     orthonormal to O(n eps), so the singular values of A^T [Q1 y_k] are those
 *     of A to that relative accuracy, and the O(eps*sigma_max) errors of y_min
 *     only perturb |b_min| to second order: the relative error of sigma_min
 *     drops to O(n eps) + O((eps*kappa)^2), i.e. ~1e-15 at kappa = 1e8 (and
 *     ~1e-7 at kappa = 1e12, where numpy is at ~1e-4).
 *
 * Cost: latency-bound (each round of rotations waits for the two square roots
 * and the division of the previous one).  On the development VM (Intel Xeon with
 * AVX-512, GCC 12 -O2): ~1.0 us per 6x6 call for Gaussian matrices, ~0.85-0.95 us
 * for kappa = 1e2..1e8 (codegen/tests/bench_kernels.c); about a third of it is
 * the two QR factorisations.
 *
 * Requirements: IEEE binary64 arithmetic without excess precision
 * (FLT_EVAL_METHOD 0: x86-64, aarch64, or i386 with -mfpmath=sse) and no
 * -ffast-math: the NaN tests and the error-free transformations rely on IEEE
 * semantics.  Contraction to FMA (GCC's default -ffp-contract=fast) is harmless:
 * the error-free product keeps its rounded products behind volatiles, so no
 * contraction can fuse them into the compensated sums.  Pure C99 + libm, no
 * allocation, no static data: reentrant and thread-safe.
 */
#include "hexa_jacobi.h"

/* sigma_min below this fraction of sigma_max is refined in double-double; above
 * it the plain Jacobi value is already accurate to ~ eps / HEXA_REFINE_BELOW. */
#define HEXA_REFINE_BELOW 1e-3

/* ------------------------------------------------------------------------ */
/* Stages                                                                   */
/* ------------------------------------------------------------------------ */

/*
 * Check and (if needed) scale A into S = A * 2^-expo.  Returns -1 for a
 * non-finite entry, 0 for an all-zero matrix, 2 if A has a zero row or column
 * (exactly singular), 1 otherwise.
 */
HEXA_INLINE int prepare(const double *A, const int n, double *S, int *expo)
{
    const int nn = n * n;
    double amax, colmin = DBL_MAX, rowmin = DBL_MAX;
    double rows[MAXN];
    double m0 = 0.0, m1 = 0.0, z0 = 0.0, z1 = 0.0;
    int i, j, k;

    for (i = 0; i < n; i++)
        rows[i] = 0.0;
    for (j = 0; j < n; j++) {
        double col = 0.0;
        for (i = 0; i < n; i++) {
            const double b = fabs(A[i + j * n]);
            col += b;
            rows[i] += b;
            /* two accumulators: max is a dependency chain; b*0 is NaN iff b is NaN/Inf */
            if (i & 1) {
                m1 = b > m1 ? b : m1;
                z1 += b * 0.0;
            } else {
                m0 = b > m0 ? b : m0;
                z0 += b * 0.0;
            }
        }
        colmin = col < colmin ? col : colmin;
    }
    for (i = 0; i < n; i++)
        rowmin = rows[i] < rowmin ? rows[i] : rowmin;
    if (!(z0 + z1 == 0.0))
        return -1;
    amax = m1 > m0 ? m1 : m0;
    if (amax == 0.0)
        return 0;
    if (amax >= 0x1p-200 && amax <= 0x1p200) {
        *expo = 0;
        for (k = 0; k < nn; k++)
            S[k] = A[k];
    } else {
        int e;
        (void)frexp(amax, &e); /* amax = f 2^e, f in [0.5, 1) */
        *expo = e;
        if (e > -1000 && e < 1000) {
            const double sc = ldexp(1.0, -e);
            for (k = 0; k < nn; k++)
                S[k] = A[k] * sc;
        } else {
            for (k = 0; k < nn; k++)
                S[k] = ldexp(A[k], -e);
        }
    }
    return (colmin == 0.0 || rowmin == 0.0) ? 2 : 1;
}

/*
 * In-place Householder QR of the n x n matrix W, with column pivoting if
 * `pivot` (then perm records it).  On return R is in the upper triangle of W;
 * if v0 and rb are given, reflector k is H_k = I - rb[k] v v^T with
 * v = (0.., v0[k], W[k+1.., k]) (rb[k] = 0: no reflection).
 */
HEXA_INLINE void householder_qr(double *W, const int n, const int pivot, int *perm, double *v0,
                                double *rb)
{
    int i, j, k;
    if (pivot)
        for (j = 0; j < n; j++)
            perm[j] = j;
    for (k = 0; k < n; k++) {
        double bn;
        if (pivot) {
            /* trailing column of largest norm (branch-free choice and swap:
             * mispredicted branches would serialise this latency-bound code) */
            int best = k;
            bn = -1.0;
            for (j = k; j < n; j++) {
                double s2 = 0.0;
                for (i = k; i < n; i++)
                    s2 += W[i + j * n] * W[i + j * n];
                best = s2 > bn ? j : best;
                bn = s2 > bn ? s2 : bn;
            }
            {
                const int t = perm[k];
                perm[k] = perm[best];
                perm[best] = t;
                for (i = 0; i < n; i++) {
                    const double t2 = W[i + k * n];
                    W[i + k * n] = W[i + best * n];
                    W[i + best * n] = t2;
                }
            }
        } else {
            bn = 0.0;
            for (i = k; i < n; i++)
                bn += W[i + k * n] * W[i + k * n];
        }
        if (rb)
            rb[k] = 0.0;
        if (k < n - 1 && bn > 0.0) {
            /* H = I - v v^T / (v^T v / 2), v = x - alpha e_k, alpha = -sgn(x_k) |x| */
            double *x = W + k * n;
            const double alpha = -copysign(sqrt(bn), x[k]);
            const double v = x[k] - alpha;
            const double rbeta = 1.0 / (-alpha * v); /* 2 / (v^T v) */
            x[k] = v;
            for (j = k + 1; j < n; j++) {
                double *y = W + j * n;
                double d = 0.0;
                for (i = k; i < n; i++)
                    d += x[i] * y[i];
                d *= rbeta;
                for (i = k; i < n; i++)
                    y[i] -= d * x[i];
            }
            x[k] = alpha;
            if (rb) {
                v0[k] = v;
                rb[k] = rbeta;
            }
        }
    }
}

/*
 * Two-step preconditioning (Drmac & Veselic): A P = Q1 R1 (pivoted), then
 * R1^T = Q2 R2 (unpivoted), and one-sided Jacobi on X = R2^T.  Since
 * R1 = R2^T Q2^T, the converged columns of X are sigma_k y_k with y_k the left
 * singular vectors of R1; Q1 y_k are those of A.
 */
HEXA_INLINE void qr_jacobi(const double *S, const int n, svd_work *wk)
{
    double Y[MAXN * MAXN];
    const double tol = (double)n * DBL_EPSILON;
    int i, j, k;

    for (k = 0; k < n * n; k++)
        wk->W[k] = S[k];
    householder_qr(wk->W, n, 1, wk->perm, wk->v0, wk->rb);
    for (j = 0; j < n; j++) /* Y = R1^T */
        for (i = 0; i < n; i++)
            Y[i + j * n] = i >= j ? wk->W[j + i * n] : 0.0;
    householder_qr(Y, n, 0, (int *)0, (double *)0, (double *)0);
    for (j = 0; j < n; j++) /* X = R2^T */
        for (i = 0; i < n; i++)
            wk->X[i + j * n] = i >= j ? Y[j + i * n] : 0.0;

    (void)jacobi_columns(wk->X, n, n, tol * tol);

    for (k = 0; k < n; k++)
        wk->sv[k] = sqrt(dot_n(wk->X + k * n, wk->X + k * n, n));
}

/* ------------------------------------------------------------------------ */
/* API                                                                      */
/* ------------------------------------------------------------------------ */

HEXA_INLINE double inv_cond_n(const double *A, const int n)
{
    double S[MAXN * MAXN];
    svd_work wk;
    int idx[MAXN] = {0}; /* filled before use; initialised for -Wmaybe-uninitialized */
    double smin, smax;
    int e, k, m, st;

    st = prepare(A, n, S, &e);
    if (st <= 0)
        return NAN;
    if (st == 2)
        return 0.0;
    qr_jacobi(S, n, &wk);
    smin = smax = wk.sv[0];
    for (k = 1; k < n; k++) {
        smin = wk.sv[k] < smin ? wk.sv[k] : smin;
        smax = wk.sv[k] > smax ? wk.sv[k] : smax;
    }
    if (smin == 0.0)
        return 0.0;
    if (smin < HEXA_REFINE_BELOW * smax) {
        /* sigma_min together with the singular values within a factor 2 of it (a
         * near-degenerate cluster mixes its vectors; the farther ones perturb the
         * refined sigma_min by O((eps*kappa)^2) only). */
        m = 0;
        for (k = 0; k < n; k++)
            if (wk.sv[k] <= 2.0 * smin)
                idx[m++] = k;
        hexa_refine(S, n, &wk, idx, m);
        smin = smax;
        for (k = 0; k < m; k++)
            smin = wk.sv[idx[k]] < smin ? wk.sv[idx[k]] : smin;
    }
    return smin / smax;
}

double hexa_inv_cond(const double *A, int n)
{
    /* one copy per n, so that the loops are unrolled for a compile-time size */
    switch (n) {
    case 6: return inv_cond_n(A, 6);
    case 5: return inv_cond_n(A, 5);
    case 4: return inv_cond_n(A, 4);
    case 3: return inv_cond_n(A, 3);
    case 2: return inv_cond_n(A, 2);
    case 1: return inv_cond_n(A, 1);
    default: return NAN;
    }
}

void hexa_singular_values(const double *A, int n, double *s)
{
    double S[MAXN * MAXN];
    svd_work wk;
    int idx[MAXN] = {0}; /* filled before use; initialised for -Wmaybe-uninitialized */
    int e, k, st, m;
    double smax;
    if (n < 1 || n > MAXN)
        return;
    st = prepare(A, n, S, &e);
    if (st <= 0) {
        for (k = 0; k < n; k++)
            s[k] = st < 0 ? (double)NAN : 0.0;
        return;
    }
    qr_jacobi(S, n, &wk);
    smax = wk.sv[0];
    for (k = 1; k < n; k++)
        smax = wk.sv[k] > smax ? wk.sv[k] : smax;
    /* refine every nonzero singular value below the threshold */
    m = 0;
    for (k = 0; k < n; k++)
        if (wk.sv[k] < HEXA_REFINE_BELOW * smax && wk.sv[k] > 0.0)
            idx[m++] = k;
    if (m > 0)
        hexa_refine(S, n, &wk, idx, m);
    /* insertion sort, descending */
    for (k = 1; k < n; k++) {
        const double v = wk.sv[k];
        int j = k - 1;
        while (j >= 0 && wk.sv[j] < v) {
            wk.sv[j + 1] = wk.sv[j];
            j--;
        }
        wk.sv[j + 1] = v;
    }
    for (k = 0; k < n; k++)
        s[k] = ldexp(wk.sv[k], e);
}
