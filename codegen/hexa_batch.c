/* hexa_batch.c -- loops over designs and poses around the generated hexa_core (see hexa_batch.h). */
#include <math.h>
#include <stddef.h>
#include "hexa_batch.h"
#include "hexa_kernels.h"
#include "hexa_gen.h"
#include "hexa_sizes.h"

#define PI_ 3.14159265358979323846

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
    else if (a <= eps) { s = 0.0; t = fmin(fmax(f / e, 0.0), 1.0); }
    else if (e <= eps) { t = 0.0; s = fmin(fmax(-c / a, 0.0), 1.0); }
    else {
        double denom = a * e - b * b;
        s = denom > 0.0 ? fmin(fmax((b * f - c * e) / denom, 0.0), 1.0) : 0.0;
        t = (b * s + f) / e;
        if (t < 0.0) { t = 0.0; s = fmin(fmax(-c / a, 0.0), 1.0); }
        else if (t > 1.0) { t = 1.0; s = fmin(fmax((b - c) / a, 0.0), 1.0); }
    }
    double dd = 0.0;
    for (k = 0; k < 3; ++k) {
        double diff = (p1[k] + d1[k] * s) - (p2[k] + d2[k] * t);
        dd += diff * diff;
    }
    return sqrt(dd);
}

static int design_ok(const double *p) {
    int k;
    for (k = 0; k < HEXA_NPARAM; ++k) if (!isfinite(p[k])) return 0;
    if (!(p[0] > 0 && p[1] > 0 && p[3] > 0 && p[4] > 0 && p[2] > 0 && p[2] < PI_)) return 0;
    return p[1] * sin(p[2] / 2.0) <= p[0];
}

static int coincident(int i, int j) {   /* 0-based (1,2), (3,4), (5,0) */
    int lo = i < j ? i : j, hi = i < j ? j : i;
    return (lo == 1 && hi == 2) || (lo == 3 && hi == 4) || (lo == 0 && hi == 5);
}

static void eval_pose(const double *q, const double *p, double *o,
                      const casadi_real **arg, casadi_real **res, casadi_int *iw, casadi_real *w) {
    double Jd[36], MJ[36], reach[6], c1[6], c2[6], U[18], P[18];
    int i, j;
    arg[0] = q; arg[1] = p;
    res[0] = Jd; res[1] = MJ; res[2] = reach; res[3] = c1; res[4] = c2; res[5] = U; res[6] = P;
    hexa_core(arg, res, iw, w, 0);
    double rmin = reach[0], c1min = c1[0], c2max = c2[0];
    for (i = 1; i < 6; ++i) {
        rmin = fmin(rmin, reach[i]); c1min = fmin(c1min, c1[i]); c2max = fmax(c2max, c2[i]);
    }
    double kj = hexa_inv_cond(Jd, 6), km = hexa_inv_cond(MJ, 6);
    int ok = rmin >= 0.0 && isfinite(kj) && isfinite(km) && kj > 0.0 && km > 0.0;
    double dp = INFINITY, da = INFINITY;
    for (i = 0; i < 6; ++i)
        for (j = i + 1; j < 6; ++j) {
            double d = seg_dist(U + 3 * i, P + 3 * i, U + 3 * j, P + 3 * j);
            da = fmin(da, d);
            if (!coincident(i, j)) dp = fmin(dp, d);
        }
    o[0] = ok ? kj : NAN; o[1] = ok ? km : NAN; o[2] = ok ? 1.0 : 0.0; o[3] = rmin;
    o[4] = c1min; o[5] = c2max; o[6] = dp; o[7] = da;
}

#define WORK_DECL \
    const casadi_real *arg[HEXA_CORE_SZ_ARG > 2 ? HEXA_CORE_SZ_ARG : 2]; \
    casadi_real *res[HEXA_CORE_SZ_RES > 7 ? HEXA_CORE_SZ_RES : 7]; \
    casadi_int iw[HEXA_CORE_SZ_IW > 0 ? HEXA_CORE_SZ_IW : 1]; \
    casadi_real w[HEXA_CORE_SZ_W > 0 ? HEXA_CORE_SZ_W : 1];

int hexa_eval_poses(long n_designs, const double *params, long n_poses, const double *poses, double *out) {
    WORK_DECL
    long d, k;
    int m;
    if (n_designs < 0 || n_poses < 0 || !params || !poses || !out) return -1;
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + HEXA_NPARAM * d;
        double *od = out + (size_t)HEXA_POSE_NOUT * n_poses * d;
        if (!design_ok(p)) {
            for (k = 0; k < n_poses * HEXA_POSE_NOUT; ++k) od[k] = NAN;
            for (k = 0; k < n_poses; ++k) od[HEXA_POSE_NOUT * k + 2] = 0.0;
            continue;
        }
        for (k = 0; k < n_poses; ++k) eval_pose(poses + 6 * k, p, od + HEXA_POSE_NOUT * k, arg, res, iw, w);
    }
    (void)m;
    return 0;
}

int hexa_eval_global(long n_designs, const double *params, long n_poses, const double *poses,
                     const double *weights, double *out) {
    WORK_DECL
    long d, k;
    double o[HEXA_POSE_NOUT];
    if (n_designs < 0 || n_poses <= 0 || !params || !poses || !weights || !out) return -1;
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + HEXA_NPARAM * d;
        double *g = out + HEXA_GLOBAL_NOUT * d;
        for (k = 0; k < HEXA_GLOBAL_NOUT; ++k) g[k] = NAN;
        if (!design_ok(p)) { g[4] = 0.0; continue; }
        double sj = 0, sm = 0, mj = INFINITY, mm = INFINITY, rmin = INFINITY;
        double c1min = INFINITY, c2max = -INFINITY, dp = INFINITY, da = INFINITY;
        long n_ok = 0;
        for (k = 0; k < n_poses; ++k) {
            eval_pose(poses + 6 * k, p, o, arg, res, iw, w);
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
    return 0;
}
