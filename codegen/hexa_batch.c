/* hexa_batch.c -- loops over designs and poses around the generated hexa_core (see hexa_batch.h). */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <float.h>
#include "hexa_batch.h"
#include "hexa_kernels.h"
#include "hexa_gen.h"
#include "hexa_sizes.h"

#define PI_ 3.14159265358979323846

/* min/max for finite operands, inlined (libm's fmin/fmax are calls because of their NaN rules) */
static inline double mn(double a, double b) { return b < a ? b : a; }
static inline double mx(double a, double b) { return b > a ? b : a; }
static inline double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/* Minimum distance between segments [p1,q1] and [p2,q2] (Ericson, Real-Time Collision Detection, 5.1.9). */
static double seg_dist(const double *p1, const double *q1, const double *p2, const double *q2) {
    double d1[3], d2[3], r[3], a = 0, e = 0, f = 0, c = 0, b = 0, s, t;
    int k;
    for (k = 0; k < 3; ++k) {
        d1[k] = q1[k] - p1[k]; d2[k] = q2[k] - p2[k]; r[k] = p1[k] - p2[k];
        a += d1[k] * d1[k]; e += d2[k] * d2[k]; f += d2[k] * r[k];
        c += d1[k] * r[k]; b += d1[k] * d2[k];
    }
    const double eps = 1e-300;
    if (a <= eps && e <= eps) { s = t = 0.0; }
    else if (a <= eps) { s = 0.0; t = clamp01(f / e); }
    else if (e <= eps) { t = 0.0; s = clamp01(-c / a); }
    else {
        double denom = a * e - b * b;
        s = denom > 0.0 ? clamp01((b * f - c * e) / denom) : 0.0;
        t = (b * s + f) / e;
        if (t < 0.0) { t = 0.0; s = clamp01(-c / a); }
        else if (t > 1.0) { t = 1.0; s = clamp01((b - c) / a); }
    }
    double dd = 0.0;
    for (k = 0; k < 3; ++k) {
        double diff = (p1[k] + d1[k] * s) - (p2[k] + d2[k] * t);
        dd += diff * diff;
    }
    return sqrt(dd);
}

/* Fast 2-norm inverse condition number of a 6x6 column-major matrix A for the batch loops.
 *
 * sigma_min/sigma_max = sqrt(lambda_min/lambda_max) of the Gram matrix G = A^T A, whose eigenvalues are
 * found by Householder tridiagonalisation and the implicit QL algorithm without eigenvectors (tred2/tql1
 * of EISPACK) -- about ten times fewer operations than a Jacobi SVD. Forming G squares the condition
 * number, so lambda_min carries an absolute error ~ n eps lambda_max: the result is accurate to ~1e-11
 * relative only while 1/k >= HEXA_FAST_MIN; below that (and whenever QL does not converge) the accurate
 * one-sided Jacobi kernel hexa_inv_cond of hexa_kernels.c is used instead.
 */
#define HEXA_FAST_MIN 1e-2

static double gram_inv_cond6(const double *A) {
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
    for (i = 1; i < 6; ++i) { lmin = mn(lmin, d[i]); lmax = mx(lmax, d[i]); }
    if (!(lmax > 0.0) || !(lmin > 0.0)) return -1.0;
    return sqrt(lmin / lmax);
}

double hexa_inv_cond_fast6(const double *A) {
    double r = gram_inv_cond6(A);
    if (isnan(r)) return hexa_inv_cond(A, 6);   /* non-finite or zero input: same answer as the kernel */
    if (r >= HEXA_FAST_MIN) return r;
    return hexa_inv_cond(A, 6);
}

static int design_ok(const double *p) {
    int k;
    for (k = 0; k < HEXA_NPARAM; ++k) if (!isfinite(p[k])) return 0;
    if (!(p[0] > 0 && p[1] > 0 && p[3] > 0 && p[4] > 0 && p[2] > 0 && p[2] < PI_)) return 0;
    return p[1] * sin(p[2] / 2.0) <= p[0];
}

/* rod pairs whose platform joints coincide at theta_P = 120 deg: 0-based (1,2), (3,4), (0,5) */
static const unsigned char COINCIDENT[6][6] = {
    {0, 0, 0, 0, 0, 1}, {0, 0, 1, 0, 0, 0}, {0, 1, 0, 0, 0, 0},
    {0, 0, 0, 0, 1, 0}, {0, 0, 0, 1, 0, 0}, {1, 0, 0, 0, 0, 0}};

typedef struct {
    const casadi_real *arg[HEXA_SZ_ARG > 2 ? HEXA_SZ_ARG : 2];
    casadi_real *res[HEXA_SZ_RES > 7 ? HEXA_SZ_RES : 7];
    casadi_int iw[HEXA_SZ_IW > 0 ? HEXA_SZ_IW : 1];
    casadi_real w[HEXA_SZ_W > 0 ? HEXA_SZ_W : 1];
} work_t;

static void pose_vector(const double *q, double *X, work_t *wk) {
    wk->arg[0] = q; wk->res[0] = X;
    hexa_pose(wk->arg, wk->res, wk->iw, wk->w, 0);
}

static void design_vector(const double *p, double *D, work_t *wk) {
    wk->arg[0] = p; wk->res[0] = D;
    hexa_design(wk->arg, wk->res, wk->iw, wk->w, 0);
}

/* X: pose vector [x; vec(R)], D: design vector; o: HEXA_POSE_NOUT outputs */
static void eval_pose(const double *X, const double *D, double *o, work_t *wk) {
    double Jd[36], MJ[36], reach[6], c1[6], c2[6], U[18], P[18];
    int i, j;
    wk->arg[0] = X; wk->arg[1] = D;
    wk->res[0] = Jd; wk->res[1] = MJ; wk->res[2] = reach; wk->res[3] = c1; wk->res[4] = c2;
    wk->res[5] = U; wk->res[6] = P;
    hexa_core(wk->arg, wk->res, wk->iw, wk->w, 0);
    double rmin = reach[0], c1min = c1[0], c2max = c2[0];
    for (i = 1; i < 6; ++i) {
        rmin = mn(rmin, reach[i]); c1min = mn(c1min, c1[i]); c2max = mx(c2max, c2[i]);
    }
    double kj = NAN, km = NAN;
    if (rmin >= 0.0) { kj = hexa_inv_cond_fast6(Jd); km = hexa_inv_cond_fast6(MJ); }
    int ok = rmin >= 0.0 && isfinite(kj) && isfinite(km) && kj > 0.0 && km > 0.0;
    double dp = INFINITY, da = INFINITY;
    for (i = 0; i < 6; ++i)
        for (j = i + 1; j < 6; ++j) {
            double d = seg_dist(U + 3 * i, P + 3 * i, U + 3 * j, P + 3 * j);
            da = mn(da, d);
            if (!COINCIDENT[i][j]) dp = mn(dp, d);
        }
    o[0] = ok ? kj : NAN; o[1] = ok ? km : NAN; o[2] = ok ? 1.0 : 0.0; o[3] = rmin;
    o[4] = c1min; o[5] = c2max; o[6] = dp; o[7] = da;
}

int hexa_eval_poses(long n_designs, const double *params, long n_poses, const double *poses, double *out) {
    work_t wk;
    double D[HEXA_NDESIGN], X[12];
    long d, k;
    if (n_designs < 0 || n_poses < 0 || !params || !poses || !out) return -1;
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + HEXA_NPARAM * d;
        double *od = out + (size_t)HEXA_POSE_NOUT * n_poses * d;
        if (!design_ok(p)) {
            for (k = 0; k < n_poses * HEXA_POSE_NOUT; ++k) od[k] = NAN;
            for (k = 0; k < n_poses; ++k) od[HEXA_POSE_NOUT * k + 2] = 0.0;
            continue;
        }
        design_vector(p, D, &wk);
        for (k = 0; k < n_poses; ++k) {
            pose_vector(poses + 6 * k, X, &wk);
            eval_pose(X, D, od + HEXA_POSE_NOUT * k, &wk);
        }
    }
    return 0;
}

int hexa_eval_global(long n_designs, const double *params, long n_poses, const double *poses,
                     const double *weights, double *out) {
    work_t wk;
    double D[HEXA_NDESIGN], o[HEXA_POSE_NOUT];
    long d, k;
    if (n_designs < 0 || n_poses <= 0 || !params || !poses || !weights || !out) return -1;
    double *X = (double *)malloc(sizeof(double) * 12 * (size_t)n_poses);
    if (!X) return -2;
    for (k = 0; k < n_poses; ++k) pose_vector(poses + 6 * k, X + 12 * k, &wk);
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + HEXA_NPARAM * d;
        double *g = out + HEXA_GLOBAL_NOUT * d;
        for (k = 0; k < HEXA_GLOBAL_NOUT; ++k) g[k] = NAN;
        if (!design_ok(p)) { g[4] = 0.0; continue; }
        design_vector(p, D, &wk);
        double sj = 0, sm = 0, mj = INFINITY, mm = INFINITY, rmin = INFINITY;
        double c1min = INFINITY, c2max = -INFINITY, dp = INFINITY, da = INFINITY;
        long n_ok = 0;
        for (k = 0; k < n_poses; ++k) {
            eval_pose(X + 12 * k, D, o, &wk);
            rmin = fmin(rmin, o[3]);
            if (o[2] != 1.0) continue;
            ++n_ok;
            sj += weights[k] * o[0]; sm += weights[k] * o[1];
            mj = fmin(mj, o[0]); mm = fmin(mm, o[1]);
            c1min = fmin(c1min, o[4]); c2max = fmax(c2max, o[5]);
            dp = fmin(dp, o[6]); da = fmin(da, o[7]);
        }
        g[4] = (double)n_ok / (double)n_poses;
        g[5] = rmin;
        if (n_ok == n_poses) { g[0] = sj; g[1] = sm; g[2] = mj; g[3] = mm; }
        if (n_ok > 0) {
            g[6] = acos(fmax(-1.0, fmin(1.0, c1min))) * 180.0 / PI_;
            g[7] = acos(fmax(-1.0, fmin(1.0, c2max))) * 180.0 / PI_;
            g[8] = dp; g[9] = da;
        }
    }
    free(X);
    return 0;
}
