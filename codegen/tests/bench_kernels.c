/*
 * bench_kernels.c - time hexa_inv_cond on 6x6 matrices.
 *
 *   make -C codegen -f Makefile.tests bench [CFLAGS="-O3 -march=native"]
 *   bench_kernels [REPETITIONS]
 *
 * Prints the mean over 1024 matrices of the fastest of REPETITIONS timed calls
 * on each matrix (each call timed on its own and corrected for the timer's
 * overhead), in ns, for random Gaussian matrices and for U diag(s) V^T with
 * log-spaced s (kappa = 1e2, 1e4, 1e8).  Timing every call separately and
 * keeping the fastest filters out preemption by other processes, which a
 * loop over all matrices cannot do on a busy machine.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "hexa_kernels.h"

#define NMAT 1024
#define REPS_DEFAULT 25

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static unsigned long long rs = 88172645463325252ULL;
static double urand(void)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (double)(rs >> 11) * (1.0 / 9007199254740992.0);
}
static double nrand(void)
{
    double u = urand(), v = urand();
    if (u < 1e-300)
        u = 1e-300;
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/* random orthogonal by Gram-Schmidt (twice) of a Gaussian matrix */
static void orth(double *Q, int n)
{
    int i, j, k, p;
    for (k = 0; k < n * n; k++)
        Q[k] = nrand();
    for (j = 0; j < n; j++) {
        double s = 0.0;
        for (p = 0; p < 2; p++)
            for (k = 0; k < j; k++) {
                double d = 0.0;
                for (i = 0; i < n; i++)
                    d += Q[i + k * n] * Q[i + j * n];
                for (i = 0; i < n; i++)
                    Q[i + j * n] -= d * Q[i + k * n];
            }
        for (i = 0; i < n; i++)
            s += Q[i + j * n] * Q[i + j * n];
        s = sqrt(s);
        for (i = 0; i < n; i++)
            Q[i + j * n] /= s;
    }
}

int main(int argc, char **argv)
{
    static double M[NMAT][36];
    static const char *names[] = {"gaussian", "kappa=1e2", "kappa=1e4", "kappa=1e8"};
    static const double log_kappa[] = {0.0, 2.0, 4.0, 8.0};
    const int n = 6;
    double sink = 0.0;
    const int reps = argc > 1 ? atoi(argv[1]) : REPS_DEFAULT;
    int kind, m, i, j, k, rep, it;
    double overhead = 1e30;
    for (it = 0; it < 100000; it++) { /* cost of the timer itself */
        const double t0 = now();
        const double t = now() - t0;
        overhead = t < overhead ? t : overhead;
    }
    for (kind = 0; kind < 4; kind++) {
        double best = 1e30;
        for (m = 0; m < NMAT; m++) {
            if (kind == 0) {
                for (k = 0; k < 36; k++)
                    M[m][k] = nrand();
            } else {
                double U[36], V[36], s[6];
                orth(U, n);
                orth(V, n);
                for (k = 0; k < n; k++)
                    s[k] = pow(10.0, -log_kappa[kind] * k / (n - 1.0));
                for (i = 0; i < n; i++)
                    for (j = 0; j < n; j++) {
                        double a = 0.0;
                        for (k = 0; k < n; k++)
                            a += U[i + k * n] * s[k] * V[j + k * n];
                        M[m][i + j * n] = a;
                    }
            }
        }
        {
            static double fastest[NMAT];
            double total = 0.0;
            for (m = 0; m < NMAT; m++)
                fastest[m] = 1e30;
            /* repetitions outside, matrices inside: the branch predictor never sees
             * the same matrix twice in a row (as in real use) */
            for (rep = 0; rep < reps; rep++)
                for (m = 0; m < NMAT; m++) {
                    const double t0 = now();
                    const double r = hexa_inv_cond(M[m], n);
                    const double t = now() - t0 - overhead;
                    sink += r;
                    fastest[m] = t < fastest[m] ? t : fastest[m];
                }
            for (m = 0; m < NMAT; m++)
                total += fastest[m];
            best = total / NMAT;
        }
        printf("hexa_inv_cond 6x6 %-10s %7.1f ns/call\n", names[kind], best * 1e9);
    }
    if (sink == 12345.678)
        printf("%g\n", sink); /* keep the calls alive */
    return 0;
}
