/*
 * bench_gram.c - ns per call of the fast 6x6 inverse condition number (cond_gram.c) against the
 * previous implementation (a verbatim copy of gram_inv_cond6 / hexa_inv_cond_fast6 of hexa_batch.c
 * before cond_gram.c, kept here for comparison in the same run).
 *
 *   make -C codegen -f Makefile.tests bench-gram [GRAM_DATA=file.bin]
 *   bench_gram [FILE.bin [REPS [MODE]]]
 *
 * FILE.bin: raw little-endian doubles, a sequence of 6x6 column-major matrices (e.g. the J_d and
 * M*J of real poses, written by numpy: np.stack([Jd.transpose(0,2,1), MJ.transpose(0,2,1)],
 * 1).tofile(...)); "-" or no argument: synthetic J_d-like matrices (Gaussian, columns scaled by
 * 1..50) and M*J-like ones (columns scaled by 1e-3..1).  Pairs of consecutive matrices are fed to
 * the paired routine.  Each timing is the fastest of REPS (default 30) passes over all matrices.
 * Build with CFLAGS+=-DCOND_GRAM_NO_SIMD (pass the whole CFLAGS) to time the scalar path.
 * MODE (for valgrind --tool=callgrind): "old", "new" or "pair" runs only that variant, once per
 * matrix, so instructions per call = Ir(variant function) / number of matrices.
 */
#define _POSIX_C_SOURCE 199309L
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cond_gram.h"
#include "hexa_kernels.h"

#define NMAX 8192
#if defined(__GNUC__)
#define NOINLINE __attribute__((noinline))
#else
#define NOINLINE
#endif

static inline double old_mn(double a, double b) { return b < a ? b : a; }
static inline double old_mx(double a, double b) { return b > a ? b : a; }

/* ---- previous implementation (copy of hexa_batch.c) ---- */
#define OLD_FAST_MIN 1e-2

static double old_gram_inv_cond6(const double *A) {
    double a[6][6], d[6], e[6];
    int i, j, k, l, m;
    /* no scaling: the Jacobians and mass maps of a robot in SI units are far from over- or underflow;
       NaN or Inf input makes QL fail to converge, and the caller then asks the Jacobi kernel */
    for (i = 0; i < 6; ++i)          /* lower triangle of G = A^T A (column i . column j) */
        for (j = 0; j <= i; ++j) {
            double g = 0.0;
            for (k = 0; k < 6; ++k) g += A[6 * i + k] * A[6 * j + k];
            a[i][j] = g;
        }
    if (!isfinite(a[0][0] + a[1][1] + a[2][2] + a[3][3] + a[4][4] + a[5][5])) return NAN;
    /* tred2 without eigenvectors: tridiagonal (d, e) similar to G */
    for (i = 5; i > 0; --i) {
        double h = 0.0, sc = 0.0;
        l = i - 1;
        if (l > 0) {
            for (k = 0; k <= l; ++k) sc += fabs(a[i][k]);
            if (sc == 0.0) {
                e[i] = a[i][l];
            } else {
                for (k = 0; k <= l; ++k) { a[i][k] /= sc; h += a[i][k] * a[i][k]; }
                double f = a[i][l];
                double g = f >= 0.0 ? -sqrt(h) : sqrt(h);
                e[i] = sc * g;
                h -= f * g;
                a[i][l] = f - g;
                f = 0.0;
                for (j = 0; j <= l; ++j) {
                    g = 0.0;
                    for (k = 0; k <= j; ++k) g += a[j][k] * a[i][k];
                    for (k = j + 1; k <= l; ++k) g += a[k][j] * a[i][k];
                    e[j] = g / h;
                    f += e[j] * a[i][j];
                }
                double hh = f / (h + h);
                for (j = 0; j <= l; ++j) {
                    f = a[i][j];
                    e[j] = g = e[j] - hh * f;
                    for (k = 0; k <= j; ++k) a[j][k] -= (f * e[k] + g * a[i][k]);
                }
            }
        } else {
            e[i] = a[i][l];
        }
    }
    for (i = 0; i < 6; ++i) d[i] = a[i][i];
    /* tql1: eigenvalues of the tridiagonal matrix */
    for (i = 1; i < 6; ++i) e[i - 1] = e[i];
    e[5] = 0.0;
    for (l = 0; l < 6; ++l) {
        int iter = 0;
        do {
            for (m = l; m < 5; ++m) {
                double dd = fabs(d[m]) + fabs(d[m + 1]);
                if (fabs(e[m]) <= DBL_EPSILON * dd) break;
            }
            if (m != l) {
                if (iter++ == 40) return -1.0;   /* not converged: let the caller fall back */
                double g = (d[l + 1] - d[l]) / (2.0 * e[l]);
                double r = sqrt(g * g + 1.0);
                g = d[m] - d[l] + e[l] / (g + (g >= 0.0 ? r : -r));
                double s = 1.0, cc = 1.0, p = 0.0;
                for (i = m - 1; i >= l; --i) {
                    double f = s * e[i], b = cc * e[i];
                    r = sqrt(f * f + g * g);
                    e[i + 1] = r;
                    if (r == 0.0) { d[i + 1] -= p; e[m] = 0.0; break; }
                    s = f / r; cc = g / r;
                    g = d[i + 1] - p;
                    r = (d[i] - g) * s + 2.0 * cc * b;
                    p = s * r;
                    d[i + 1] = g + p;
                    g = cc * r - b;
                }
                if (r == 0.0 && i >= l) continue;
                d[l] -= p; e[l] = g; e[m] = 0.0;
            }
        } while (m != l);
    }
    double lmin = d[0], lmax = d[0];
    for (i = 1; i < 6; ++i) { lmin = old_mn(lmin, d[i]); lmax = old_mx(lmax, d[i]); }
    if (!(lmax > 0.0) || !(lmin > 0.0)) return -1.0;
    return sqrt(lmin / lmax);
}

static double old_inv_cond_fast6(const double *A) {
    double r = old_gram_inv_cond6(A);
    if (isnan(r)) return hexa_inv_cond(A, 6);   /* non-finite or zero input: same answer as the kernel */
    if (r >= OLD_FAST_MIN) return r;
    return hexa_inv_cond(A, 6);
}

/* ---- end of the copy ---- */

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static unsigned long long rs = 88172645463325252ULL;
static double urand(void) {
    rs ^= rs << 13; rs ^= rs >> 7; rs ^= rs << 17;
    return (double)(rs >> 11) * (1.0 / 9007199254740992.0);
}
static double nrand(void) {
    double u = urand(), v = urand();
    if (u < 1e-300) u = 1e-300;
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

static double M[NMAX][36];
static double R_old[NMAX], R_new[NMAX], R_pair[NMAX];

NOINLINE static void run_old(int n) { int k; for (k = 0; k < n; ++k) R_old[k] = old_inv_cond_fast6(M[k]); }
NOINLINE static void run_new(int n) { int k; for (k = 0; k < n; ++k) R_new[k] = hexa_inv_cond_fast6(M[k]); }
NOINLINE static void run_pair(int n) {
    int k;
    for (k = 0; k + 1 < n; k += 2) hexa_inv_cond_fast6x2(M[k], M[k + 1], R_pair + k);
    if (k < n) R_pair[k] = hexa_inv_cond_fast6(M[k]);
}

int main(int argc, char **argv) {
    int n = 0, k, i, rep;
    int reps = argc > 2 ? atoi(argv[2]) : 30;
    const char *mode = argc > 3 ? argv[3] : "all";
    if (argc > 1 && strcmp(argv[1], "-") != 0) {
        FILE *fp = fopen(argv[1], "rb");
        if (!fp) { perror(argv[1]); return 1; }
        while (n < NMAX && fread(M[n], sizeof(double), 36, fp) == 36) ++n;
        fclose(fp);
    } else {
        for (n = 0; n < 4096; ++n) {
            for (i = 0; i < 36; ++i) {
                double sc = (n & 1) ? pow(10.0, -3.0 * urand()) : 1.0 + 49.0 * urand() * (i >= 18);
                M[n][i] = nrand() * sc;
            }
        }
    }
    if (n == 0) { fprintf(stderr, "no matrices\n"); return 1; }
    if (strcmp(mode, "old") == 0) { run_old(n); return 0; }
    if (strcmp(mode, "new") == 0) { run_new(n); return 0; }
    if (strcmp(mode, "pair") == 0) { run_pair(n); return 0; }
    double best[3] = {1e300, 1e300, 1e300};
    for (rep = 0; rep < reps; ++rep) {
        double t0 = now(); run_old(n);
        double t1 = now(); run_new(n);
        double t2 = now(); run_pair(n);
        double t3 = now();
        if (t1 - t0 < best[0]) best[0] = t1 - t0;
        if (t2 - t1 < best[1]) best[1] = t2 - t1;
        if (t3 - t2 < best[2]) best[2] = t3 - t2;
    }
    double maxrel = 0.0;
    int nbitdiff = 0;
    for (k = 0; k < n; ++k) {
        double rel = fabs(R_new[k] - R_old[k]) / fabs(R_old[k]);
        if (rel > maxrel || rel != rel) maxrel = rel;
        if (memcmp(&R_new[k], &R_pair[k], sizeof(double)) != 0) ++nbitdiff;
    }
    printf("%d matrices, best of %d passes\n", n, reps);
    printf("old  (gram_inv_cond6 of hexa_batch.c): %7.1f ns/call\n", 1e9 * best[0] / n);
    printf("new  hexa_inv_cond_fast6             : %7.1f ns/call\n", 1e9 * best[1] / n);
    printf("new  hexa_inv_cond_fast6x2 (paired)  : %7.1f ns/call (per matrix; %.1f ns per pair)\n",
           1e9 * best[2] / n, 2e9 * best[2] / n);
    printf("cond_gram.c path: %s\n", cond_gram_uses_simd() ? "2-lane SIMD" : "scalar");
    printf("max |new-old|/old = %.3g, paired != single bitwise: %d\n", maxrel, nbitdiff);
    return 0;
}
