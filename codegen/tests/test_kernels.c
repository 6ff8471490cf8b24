/*
 * test_kernels.c - self-checking test of hexa_kernels.c (exit status 0 = pass).
 *
 *   make -C codegen -f Makefile.tests test
 *
 * Matrices A = U diag(s) V^T with known singular values, compared to 1e-10
 * relative (singular values and sigma_min/sigma_max):
 *  - U, V random orthogonal, products of Householder reflections or of Givens
 *    rotations.  Rounding A to double moves its singular values by ~eps*s_max,
 *    so s is the reference only for kappa <= 1e4 (< 1e-11 relative); for
 *    kappa = 1e8 the reference is a long double one-sided Jacobi of the rounded
 *    A (~1e-11 relative), where long double has a >= 64-bit mantissa.
 *  - U, V "dyadic" orthogonal (n >= 4): signed permutations and reflections
 *    I - v v^T/2 with v a 0/1 vector with four ones (entries multiples of 1/4).
 *    With s = powers of two (or 3 * powers of two) every entry of A is computed
 *    exactly, so s are the EXACT singular values of the double matrix A; this
 *    holds the kernel to 1e-10 at kappa = 2^27 ~ 1.3e8 independently of any
 *    other SVD (a plain double-precision SVD only gets ~eps*kappa ~ 1e-8 there).
 * Plus repeated and clustered singular values, rank deficiency, zero rows and
 * columns, NaN/Inf, invalid n, extreme scaling, n = 1..6.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hexa_kernels.h"

#define N HEXA_KERNELS_MAXN
#define TOL 1e-10

static int failures = 0, checks = 0;
static double group_max_err = 0.0; /* largest relative error of the current group */
static int group_checks = 0;        /* checks in the current group */

static void check(int ok, const char *what, double got, double want)
{
    checks++;
    group_checks++;
    if (!ok) {
        failures++;
        printf("FAIL %s: got %.17g, want %.17g (rel err %.3g)\n", what, got, want,
               want != 0.0 ? fabs(got - want) / fabs(want) : fabs(got - want));
    }
}

static int rel_ok(double got, double want, double tol)
{
    const double err = fabs(got - want) / fabs(want);
    if (err > group_max_err || err != err)
        group_max_err = err;
    return fabs(got - want) <= tol * fabs(want);
}

static void group_report(const char *name)
{
    if (group_checks == 0)
        printf("  %-44s skipped\n", name);
    else
        printf("  %-44s max rel err %.2e\n", name, group_max_err);
    group_max_err = 0.0;
    group_checks = 0;
}

/* ---- deterministic random numbers (xorshift64*) ---- */
static unsigned long long rng_state = 0x9E3779B97F4A7C15ULL;
static double urand(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}
static double nrand(void)
{
    double u = urand(), v = urand();
    if (u < 1e-300)
        u = 1e-300;
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/* ---- n x n column-major helpers ---- */
static void eye(double *Q, int n)
{
    int i;
    memset(Q, 0, sizeof(double) * (size_t)(n * n));
    for (i = 0; i < n; i++)
        Q[i + i * n] = 1.0;
}

/* Q <- H Q with H = I - 2 v v^T / (v^T v) */
static void apply_householder(double *Q, int n, const double *v)
{
    double vv = 0.0;
    int i, j;
    for (i = 0; i < n; i++)
        vv += v[i] * v[i];
    for (j = 0; j < n; j++) {
        double d = 0.0;
        for (i = 0; i < n; i++)
            d += v[i] * Q[i + j * n];
        d *= 2.0 / vv;
        for (i = 0; i < n; i++)
            Q[i + j * n] -= d * v[i];
    }
}

static void random_householder_orthogonal(double *Q, int n)
{
    double v[N];
    int k, i;
    eye(Q, n);
    for (k = 0; k < n; k++) {
        for (i = 0; i < n; i++)
            v[i] = nrand();
        apply_householder(Q, n, v);
    }
}

static void random_givens_orthogonal(double *Q, int n)
{
    int k, i;
    eye(Q, n);
    for (k = 0; k < 4 * n * n; k++) {
        const int p = (int)(urand() * n), q = (int)(urand() * n);
        const double th = 6.283185307179586 * urand();
        const double c = cos(th), s = sin(th);
        if (p == q)
            continue;
        for (i = 0; i < n; i++) { /* rows p, q of Q */
            const double a = Q[p + i * n], b = Q[q + i * n];
            Q[p + i * n] = c * a - s * b;
            Q[q + i * n] = s * a + c * b;
        }
    }
}

static void signed_permute_rows(double *Q, int n)
{
    int i, j;
    for (i = n - 1; i > 0; i--) {
        const int p = (int)(urand() * (i + 1));
        for (j = 0; j < n; j++) {
            const double t = Q[i + j * n];
            Q[i + j * n] = Q[p + j * n];
            Q[p + j * n] = t;
        }
    }
    for (i = 0; i < n; i++)
        if (urand() < 0.5)
            for (j = 0; j < n; j++)
                Q[i + j * n] = -Q[i + j * n];
}

/* Exactly orthogonal (n >= 4): signed permutations and two reflections
 * I - v v^T / 2, v with four ones; entries are multiples of 1/4, all exact. */
static void dyadic_orthogonal(double *Q, int n)
{
    double v[N];
    int rep, i;
    eye(Q, n);
    signed_permute_rows(Q, n);
    for (rep = 0; rep < 2; rep++) {
        int chosen = 0;
        for (i = 0; i < n; i++)
            v[i] = 0.0;
        while (chosen < 4) {
            const int p = (int)(urand() * n);
            if (v[p] == 0.0) {
                v[p] = 1.0;
                chosen++;
            }
        }
        apply_householder(Q, n, v);
        signed_permute_rows(Q, n);
    }
}

#if LDBL_MANT_DIG >= 64
#define HAVE_LD_REFERENCE 1
/* Reference singular values (descending) of the double matrix A: cyclic
 * one-sided Jacobi in long double (>= 64-bit mantissa), relative error of
 * sigma_min ~ 1e-19 * kappa. */
static void ld_singular_values(const double *A, int n, double *s)
{
    long double X[N * N];
    int i, j, k, sweep;
    for (k = 0; k < n * n; k++)
        X[k] = A[k];
    for (sweep = 0; sweep < 60; sweep++) {
        int rotated = 0;
        for (i = 0; i < n - 1; i++)
            for (j = i + 1; j < n; j++) {
                long double a = 0, b = 0, g = 0, z, t, c, sn;
                for (k = 0; k < n; k++) {
                    a += X[k + i * n] * X[k + i * n];
                    b += X[k + j * n] * X[k + j * n];
                    g += X[k + i * n] * X[k + j * n];
                }
                if (g == 0 || fabsl(g) <= LDBL_EPSILON * sqrtl(a * b))
                    continue;
                rotated = 1;
                z = (b - a) / (2 * g);
                t = (z >= 0 ? 1 : -1) / (fabsl(z) + sqrtl(1 + z * z));
                c = 1 / sqrtl(1 + t * t);
                sn = c * t;
                for (k = 0; k < n; k++) {
                    const long double x = X[k + i * n], y = X[k + j * n];
                    X[k + i * n] = c * x - sn * y;
                    X[k + j * n] = sn * x + c * y;
                }
            }
        if (!rotated)
            break;
    }
    for (j = 0; j < n; j++) {
        long double a = 0;
        for (k = 0; k < n; k++)
            a += X[k + j * n] * X[k + j * n];
        s[j] = (double)sqrtl(a);
    }
}

/* Does long double really carry >= 60 bits at run time?  (Not under valgrind,
 * which computes x87 arithmetic in double precision.) */
static int ld_reference_works(void)
{
    volatile long double one = 1.0L, tiny = 0x1p-60L;
    volatile long double sum = one + tiny;
    return sum != one;
}
#else
#define HAVE_LD_REFERENCE 0
#endif

/* A = U diag(s) V^T */
static void compose(double *A, int n, const double *U, const double *s, const double *V)
{
    int i, j, k;
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            double a = 0.0;
            for (k = 0; k < n; k++)
                a += U[i + k * n] * s[k] * V[j + k * n];
            A[i + j * n] = a;
        }
}

static void sort_desc(double *s, int n)
{
    int i, j;
    for (i = 1; i < n; i++) {
        const double v = s[i];
        j = i - 1;
        while (j >= 0 && s[j] < v) {
            s[j + 1] = s[j];
            j--;
        }
        s[j + 1] = v;
    }
}

/* Compare the kernel with the known singular values s (any order) of A. */
static void check_matrix(const char *name, const double *A, int n, const double *s_in, double tol)
{
    double s[N], got[N], ic, want;
    char what[160];
    int k;
    memcpy(s, s_in, sizeof(double) * (size_t)n);
    sort_desc(s, n);
    hexa_singular_values(A, n, got);
    for (k = 0; k < n; k++) {
        snprintf(what, sizeof what, "%s: sigma_%d", name, k);
        check(rel_ok(got[k], s[k], tol), what, got[k], s[k]);
    }
    ic = hexa_inv_cond(A, n);
    want = s[n - 1] / s[0];
    snprintf(what, sizeof what, "%s: inv_cond", name);
    check(rel_ok(ic, want, tol), what, ic, want);
}

static void test_random(int n, int trials, double log10_kappa, int givens)
{
    double U[N * N], V[N * N], A[N * N], s[N];
    char name[96];
    int t, k;
    for (t = 0; t < trials; t++) {
        if (givens) {
            random_givens_orthogonal(U, n);
            random_givens_orthogonal(V, n);
        } else {
            random_householder_orthogonal(U, n);
            random_householder_orthogonal(V, n);
        }
        for (k = 0; k < n; k++)
            s[k] = pow(10.0, -log10_kappa * k / (n - 1.0)) * (1.0 + 0.1 * urand());
        s[0] = 1.0;
        s[n - 1] = pow(10.0, -log10_kappa);
        compose(A, n, U, s, V);
        snprintf(name, sizeof name, "%s n=%d kappa=1e%g #%d", givens ? "givens" : "householder", n,
                 log10_kappa, t);
        if (log10_kappa <= 4.0) {
            /* rounding A moves its singular values by ~eps*s_max: < 1e-11 relative */
            check_matrix(name, A, n, s, TOL);
        } else {
#if HAVE_LD_REFERENCE
            double ref[N];
            if (!ld_reference_works()) {
                if (t == 0)
                    printf("skip %s: long double arithmetic is not extended here\n", name);
                continue;
            }
            ld_singular_values(A, n, ref);
            check_matrix(name, A, n, ref, TOL);
#else
            if (t == 0)
                printf("skip %s: long double is not extended precision here\n", name);
#endif
        }
    }
    snprintf(name, sizeof name, "%s n=%d kappa=1e%g%s", givens ? "givens" : "householder", n,
             log10_kappa, log10_kappa > 4.0 ? " (vs long double)" : "");
    group_report(name);
}

static void test_dyadic(int n, int trials, const double *s, const char *label)
{
    double U[N * N], V[N * N], A[N * N], A2[N * N];
    char name[96];
    int t, i, j, k;
    for (t = 0; t < trials; t++) {
        dyadic_orthogonal(U, n);
        dyadic_orthogonal(V, n);
        compose(A, n, U, s, V);
        /* exactness witness: summing in the opposite order gives the same bits */
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                double a = 0.0;
                for (k = n - 1; k >= 0; k--)
                    a += U[i + k * n] * s[k] * V[j + k * n];
                A2[i + j * n] = a;
            }
        checks++;
        if (memcmp(A, A2, sizeof(double) * (size_t)(n * n)) != 0) {
            failures++;
            printf("FAIL %s: dyadic construction is not exact\n", label);
        }
        snprintf(name, sizeof name, "dyadic %s n=%d #%d", label, n, t);
        check_matrix(name, A, n, s, TOL);
    }
    snprintf(name, sizeof name, "dyadic %s n=%d", label, n);
    group_report(name);
}

static void test_special(void)
{
    double A[N * N], B[N * N], U[N * N], V[N * N], s[N];
    double r, r1, r2;
    int i, k;

    /* identity and scaled identity */
    eye(A, 6);
    check(hexa_inv_cond(A, 6) == 1.0, "identity inv_cond", hexa_inv_cond(A, 6), 1.0);
    for (k = 0; k < 36; k++)
        A[k] *= -1e-250;
    check(rel_ok(hexa_inv_cond(A, 6), 1.0, 1e-15), "tiny identity", hexa_inv_cond(A, 6), 1.0);

    /* exactly singular: zero column / zero row -> exactly 0 */
    random_householder_orthogonal(A, 6);
    for (i = 0; i < 6; i++)
        A[i + 2 * 6] = 0.0;
    r = hexa_inv_cond(A, 6);
    check(r == 0.0, "zero column -> 0", r, 0.0);
    random_householder_orthogonal(A, 6);
    for (k = 0; k < 6; k++)
        A[4 + k * 6] = 0.0;
    r = hexa_inv_cond(A, 6);
    check(r == 0.0, "zero row -> 0", r, 0.0);

    /* rank deficient (exact dyadic, s_min = 0): rounding level */
    dyadic_orthogonal(U, 6);
    dyadic_orthogonal(V, 6);
    s[0] = 1.0; s[1] = 0.5; s[2] = 0.25; s[3] = 0.125; s[4] = 0.0625; s[5] = 0.0;
    compose(A, 6, U, s, V);
    r = hexa_inv_cond(A, 6);
    check(r >= 0.0 && r < 1e-14, "rank 5 -> ~0", r, 0.0);
    random_householder_orthogonal(U, 3);
    random_householder_orthogonal(V, 3);
    s[0] = 2.0; s[1] = 0.0; s[2] = 0.0;
    compose(A, 3, U, s, V);
    r = hexa_inv_cond(A, 3);
    check(r >= 0.0 && r < 1e-14, "rank 1 (n=3) -> ~0", r, 0.0);

    /* non-finite and degenerate input -> NaN */
    random_householder_orthogonal(A, 6);
    A[7] = NAN;
    r = hexa_inv_cond(A, 6);
    check(isnan(r), "NaN entry -> NaN", r, NAN);
    A[7] = INFINITY;
    r = hexa_inv_cond(A, 6);
    check(isnan(r), "Inf entry -> NaN", r, NAN);
    A[7] = -INFINITY;
    r = hexa_inv_cond(A, 6);
    check(isnan(r), "-Inf entry -> NaN", r, NAN);
    hexa_singular_values(A, 6, s);
    check(isnan(s[0]) && isnan(s[5]), "singular values of Inf matrix -> NaN", s[0], NAN);
    memset(A, 0, sizeof A);
    r = hexa_inv_cond(A, 6);
    check(isnan(r), "zero matrix -> NaN", r, NAN);
    check(isnan(hexa_inv_cond(A, 0)), "n = 0 -> NaN", hexa_inv_cond(A, 0), NAN);
    check(isnan(hexa_inv_cond(A, 7)), "n = 7 -> NaN", hexa_inv_cond(A, 7), NAN);

    /* scale invariance, including far outside the unscaled range */
    random_householder_orthogonal(U, 6);
    random_householder_orthogonal(V, 6);
    for (k = 0; k < 6; k++)
        s[k] = pow(10.0, -0.8 * k);
    compose(A, 6, U, s, V);
    r = hexa_inv_cond(A, 6);
    for (k = 0; k < 36; k++)
        B[k] = ldexp(A[k], 900);
    r1 = hexa_inv_cond(B, 6);
    for (k = 0; k < 36; k++)
        B[k] = ldexp(A[k], -1000); /* partly subnormal */
    r2 = hexa_inv_cond(B, 6);
    check(rel_ok(r1, r, 1e-14), "scaled by 2^900", r1, r);
    check(rel_ok(r2, r, 1e-9), "scaled by 2^-1000", r2, r);

    /* n = 1, 2 */
    A[0] = -3.0;
    check(hexa_inv_cond(A, 1) == 1.0, "n = 1", hexa_inv_cond(A, 1), 1.0);
    A[0] = 1.0; A[1] = 0.0; A[2] = 1e-3; A[3] = 1.0; /* [[1, 1e-3], [0, 1]] */
    {
        /* exact sigma_min/sigma_max of [[1, e], [0, 1]]: (sqrt(1+e^2/4) - e/2)^2 */
        const double e = 1e-3, x = sqrt(1.0 + e * e / 4.0) - e / 2.0;
        check(rel_ok(hexa_inv_cond(A, 2), x * x, 1e-14), "2x2 shear", hexa_inv_cond(A, 2), x * x);
    }
}

int main(void)
{
    static const double s6_k8[6] = {1.0, 0x1p-5, 0x1p-11, 0x1p-16, 0x1p-21, 0x1p-27};
    static const double s6_k4[6] = {1.0, 0x1p-2, 0x1p-4, 0x1p-7, 0x1p-10, 0x1p-13};
    static const double s6_rep[6] = {3.0, 3.0, 3.0, 1.0, 1.0, 1.0};
    static const double s6_one[6] = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
    static const double s6_cluster[6] = {1.0, 0.5, 0x1p-12, 0x3p-28, 0x1p-27, 0x1p-27};
    static const double s6_top[6] = {0x3p-1, 0x3p-1, 0x3p-1, 0x3p-1, 0x3p-1, 0x1p-27};
    static const double s4_k8[4] = {1.0, 0x1p-13, 0x1p-20, 0x1p-27};
    static const double s5_rep[5] = {0x3p-3, 0x3p-3, 0x3p-3, 0x1p-26, 0x1p-26};

    test_random(6, 200, 0.0, 0);
    test_random(6, 200, 2.0, 0);
    test_random(6, 200, 4.0, 0);
    test_random(6, 200, 4.0, 1);
    test_random(3, 200, 0.0, 0);
    test_random(3, 200, 4.0, 1);
    test_random(4, 100, 3.0, 0);
    test_random(5, 100, 3.0, 1);
    test_random(2, 100, 4.0, 0);
    test_random(6, 200, 8.0, 0); /* against the long double reference */
    test_random(6, 100, 8.0, 1);
    test_random(3, 200, 8.0, 0);
    test_random(3, 200, 8.0, 1);

    test_dyadic(6, 200, s6_k8, "kappa=2^27");
    test_dyadic(6, 200, s6_k4, "kappa=2^13");
    test_dyadic(6, 100, s6_rep, "s=[3,3,3,1,1,1]");
    test_dyadic(6, 100, s6_one, "s=1 (orthogonal)");
    test_dyadic(6, 200, s6_cluster, "clustered small");
    test_dyadic(6, 100, s6_top, "repeated top");
    test_dyadic(4, 100, s4_k8, "kappa=2^27");
    test_dyadic(5, 100, s5_rep, "repeated, kappa=2^25");

    test_special();

    if (failures) {
        printf("test_kernels: %d of %d checks FAILED\n", failures, checks);
        return 1;
    }
    printf("test_kernels: all %d checks passed\n", checks);
    return 0;
}
