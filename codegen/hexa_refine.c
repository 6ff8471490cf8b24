/*
 * hexa_refine.c - step 4 of hexa_kernels.c: refinement of the small singular values in
 * double-double arithmetic.
 *
 * In double precision every backward-stable SVD (the Jacobi of hexa_kernels.c, LAPACK's bidiagonal
 * SVD used by numpy) gets sigma_min only to a relative error of about eps*kappa.  For sigma_min and
 * the singular values within a factor 2 of it, b_k = A^T (Q1 y_k) is recomputed from the original A
 * with error-free products and sums (the Dot2 algorithm of Ogita, Rump & Oishi), and one-sided Jacobi
 * is re-run on those few columns b_k; the relative error of sigma_min drops to
 * O(n eps) + O((eps*kappa)^2) (see hexa_kernels.c for the argument).
 *
 * Called only when sigma_min < HEXA_REFINE_BELOW sigma_max, so it lives in its own file at no cost to
 * the common path.  Contraction to FMA is harmless here: the error-free product keeps its rounded
 * products behind volatiles.
 */
#include "hexa_jacobi.h"

#if defined(FP_FAST_FMA) || defined(__FP_FAST_FMA)
#define HEXA_HAVE_FAST_FMA 1
#else
#define HEXA_HAVE_FAST_FMA 0
#endif

/* Error-free product: a*b == *p + *e exactly (barring underflow).
 *
 * The rounded product *p goes through a volatile: otherwise a compiler that
 * contracts across statements (GCC's default -ffp-contract=fast on an FMA
 * target, seen at -O3) may fuse the caller's "hi + p" into fma(a, b, hi), after
 * which the two-sum error term no longer matches p.  Same for the Veltkamp
 * split, where "c - a" with c = 2^27+1 times a must be rounded separately. */
HEXA_INLINE void two_prod(const double a, const double b, double *p, double *e)
{
#if HEXA_HAVE_FAST_FMA
    volatile double pv = a * b;
    const double pp = pv;
    *p = pp;
    *e = fma(a, b, -pp);
#else
    /* Dekker's product with Veltkamp's splitting; |a|, |b| < 2^996 here. */
    const double split = 134217729.0; /* 2^27 + 1 */
    volatile double cav = split * a, cbv = split * b, pv = a * b;
    const double ca = cav, cb = cbv, pp = pv;
    double ah, al, bh, bl, t;
    ah = ca - a;
    ah = ca - ah;
    al = a - ah;
    bh = cb - b;
    bh = cb - bh;
    bl = b - bh;
    t = ah * bh - pp; /* every step is exact, with or without contraction */
    t = t + ah * bl;
    t = t + al * bh;
    t = t + al * bl;
    *p = pp;
    *e = t;
#endif
}

/*
 * Refine sv[idx[0..m-1]] (all > 0): u = Q1 x_k / |x_k| (a left singular vector
 * of A), b_l = A^T u in double-double, Jacobi on the m columns b_l, then
 * sv[idx[l]] = |b_l|.
 */
void hexa_refine(const double *S, int n, svd_work *wk, const int *idx, int m)
{
    double B[MAXN * MAXN];
    const double tol = (double)n * DBL_EPSILON;
    int l, i, j, k;
    for (l = 0; l < m; l++) {
        const int c = idx[l];
        const double inv = 1.0 / wk->sv[c];
        double u[MAXN], hi[MAXN], lo[MAXN];
        for (i = 0; i < n; i++)
            u[i] = wk->X[i + c * n] * inv;
        for (k = n - 2; k >= 0; k--) { /* u = H_0 H_1 ... H_{n-2} u */
            const double *v = wk->W + k * n;
            double d = wk->v0[k] * u[k];
            for (i = k + 1; i < n; i++)
                d += v[i] * u[i];
            d *= wk->rb[k];
            u[k] -= d * wk->v0[k];
            for (i = k + 1; i < n; i++)
                u[i] -= d * v[i];
        }
        for (j = 0; j < n; j++)
            hi[j] = lo[j] = 0.0;
        for (i = 0; i < n; i++) { /* b_j = sum_i S(i, j) u_i */
            const double ui = u[i];
            for (j = 0; j < n; j++) {
                double p, ep, s, bb, q;
                two_prod(S[i + j * n], ui, &p, &ep);
                s = hi[j] + p; /* two_sum(hi, p) = s + q exactly */
                bb = s - hi[j];
                q = (hi[j] - (s - bb)) + (p - bb);
                hi[j] = s;
                lo[j] += q + ep;
            }
        }
        for (j = 0; j < n; j++)
            B[j + l * n] = hi[j] + lo[j];
    }
    (void)jacobi_columns(B, n, m, tol * tol);
    for (l = 0; l < m; l++)
        wk->sv[idx[l]] = sqrt(dot_n(B + l * n, B + l * n, n));
}
