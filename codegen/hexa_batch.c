/* hexa_batch.c -- loops over designs and poses around the generated hexa_core (see hexa_batch.h). */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <float.h>
#include "hexa_batch.h"
#include "cond_gram.h"
#include "hexa_simd.h"
#include "hexa_links.h"
#include "hexa_gen.h"
#include "hexa_sizes.h"
#include "batch_common.h"

#define PI_ 3.14159265358979323846

/* min/max for finite operands, inlined (libm's fmin/fmax are calls because of their NaN rules) */
static inline double mn(double a, double b) { return b < a ? b : a; }
static inline double mx(double a, double b) { return b > a ? b : a; }
static inline double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/* Minimum distance between segments p1 + s d1 and p2 + t d2, s, t in [0, 1] (Ericson, Real-Time Collision
 * Detection, 5.1.9), with the squared lengths a = |d1|^2, e = |d2|^2 and their reciprocals precomputed once
 * per rod (every rod pair of a pose shares them), so that a pair costs one division. Rods of a reachable
 * pose have length l2 > 0, so a, e > 0. */
static double seg_dist(const double *p1, const double *d1, double a, double inv_a,
                       const double *p2, const double *d2, double e, double inv_e) {
    double r[3], f = 0, c = 0, b = 0, s, t;
    int k;
    for (k = 0; k < 3; ++k) {
        r[k] = p1[k] - p2[k];
        f += d2[k] * r[k]; c += d1[k] * r[k]; b += d1[k] * d2[k];
    }
    double denom = a * e - b * b;
    s = denom > 0.0 ? clamp01((b * f - c * e) / denom) : 0.0;
    t = (b * s + f) * inv_e;
    if (t < 0.0) { t = 0.0; s = clamp01(-c * inv_a); }
    else if (t > 1.0) { t = 1.0; s = clamp01((b - c) * inv_a); }
    double dd = 0.0;
    for (k = 0; k < 3; ++k) {
        double diff = r[k] + d1[k] * s - d2[k] * t;
        dd += diff * diff;
    }
    return sqrt(dd);
}

/* a reachable pose is singular unless both local indices are finite and >= HEXA_SINGULAR_INV_K */
static inline int nonsingular(double kj, double km) {
    return isfinite(kj) && isfinite(km) && kj >= HEXA_SINGULAR_INV_K && km >= HEXA_SINGULAR_INV_K;
}

/* rod pairs whose platform joints coincide at theta_P = 120 deg (hexa_links.h) */
static const unsigned char COINCIDENT[6][6] = HEXA_COINCIDENT_INIT;

typedef struct {
    const casadi_real *arg[HEXA_SZ_ARG > 2 ? HEXA_SZ_ARG : 2];
    casadi_real *res[HEXA_SZ_RES > 10 ? HEXA_SZ_RES : 10];
    casadi_int iw[HEXA_SZ_IW > 0 ? HEXA_SZ_IW : 1];
    casadi_real w[HEXA_SZ_W > 0 ? HEXA_SZ_W : 1];
} work_t;

static const unsigned char EXIST_STRICT[HEXA_NEXIST] = HEXA_EXIST_STRICT;

/* the Hexa's existence rule, generated from its robot contract (hexa_sym.robots.hexa.contract) */
static int design_ok(const double *p, work_t *wk) {
    double g[HEXA_NEXIST];
    CALL_GENERATED(hexa_exists, wk, p, g);
    return design_exists(p, HEXA_NPARAM, g, EXIST_STRICT, HEXA_NEXIST);
}

/* o: HEXA_POSE_NOUT outputs of a pose from its indices, reach margin, extreme joint cosines and (with
 * with_distances) its link distances: dist3 = {rods, all rods, arms} when the SIMD block computed them,
 * else (NULL) from its joints U, P (3 x 6 column-major) of the design vector D */
static void pose_outputs(double kj, double km, double rmin, double c1min, double c2max, const double *U,
                         const double *P, const double *dist3, const double *D, double *o, int with_distances) {
    int i, j;
    int ok = rmin >= 0.0 && nonsingular(kj, km);
    double dp = NAN, da = NAN, dr = NAN;
    if (ok && with_distances && dist3) { dp = dist3[0]; da = dist3[1]; dr = dist3[2]; }
    else if (ok && with_distances) {   /* rod and arm distances only where the links exist (|P - U| = l2) */
        double d[18], len2[6], inv[6];
        for (i = 0; i < 6; ++i) {
            d[3 * i] = P[3 * i] - U[3 * i]; d[3 * i + 1] = P[3 * i + 1] - U[3 * i + 1];
            d[3 * i + 2] = P[3 * i + 2] - U[3 * i + 2];
            len2[i] = d[3 * i] * d[3 * i] + d[3 * i + 1] * d[3 * i + 1] + d[3 * i + 2] * d[3 * i + 2];
            inv[i] = 1.0 / len2[i];
        }
        dp = da = INFINITY;
        for (i = 0; i < 6; ++i)
            for (j = i + 1; j < 6; ++j) {
                double dist = seg_dist(U + 3 * i, d + 3 * i, len2[i], inv[i], U + 3 * j, d + 3 * j, len2[j], inv[j]);
                da = mn(da, dist);
                if (!COINCIDENT[i][j]) dp = mn(dp, dist);
            }
        /* arms: segments B_i -> U_i (B_i are the first 18 entries of D), |U_i - B_i| = l1 */
        double l1 = D[HEXA_D_L1], l1sq = l1 * l1, inv_l1sq = 1.0 / l1sq;
        for (i = 0; i < 18; ++i) d[i] = U[i] - D[i];
        dr = INFINITY;
        for (i = 0; i < 6; ++i)
            for (j = i + 1; j < 6; ++j)
                dr = mn(dr, seg_dist(D + 3 * i, d + 3 * i, l1sq, inv_l1sq, D + 3 * j, d + 3 * j, l1sq, inv_l1sq));
    }
    o[0] = ok ? kj : NAN; o[1] = ok ? km : NAN; o[2] = ok ? 1.0 : 0.0; o[3] = rmin;
    o[4] = c1min; o[5] = c2max; o[6] = dp; o[7] = da; o[8] = dr;
}

/* X: pose vector [x; vec(R)], D: design vector; o: HEXA_POSE_NOUT outputs */
/* with_distances = 0 skips the rod distances (outputs 6, 7 NaN): local indices do not need them */
static void eval_pose(const double *X, const double *D, double *o, work_t *wk, int with_distances) {
    double Jd[36], MJ[36], reach[6], c1[6], c2[6], U[18], P[18];
    int i;
    wk->arg[0] = X; wk->arg[1] = D;
    wk->res[0] = Jd; wk->res[1] = MJ; wk->res[2] = reach; wk->res[3] = c1; wk->res[4] = c2;
    wk->res[5] = U; wk->res[6] = P;
    hexa_core(wk->arg, wk->res, wk->iw, wk->w, 0);
    double rmin = reach[0], c1min = c1[0], c2max = c2[0];
    for (i = 1; i < 6; ++i) {
        rmin = mn(rmin, reach[i]); c1min = mn(c1min, c1[i]); c2max = mx(c2max, c2[i]);
    }
    double kj = NAN, km = NAN;
    if (rmin >= 0.0) { double k2[2]; hexa_inv_cond_fast6x2(Jd, MJ, k2); kj = k2[0]; km = k2[1]; }
    pose_outputs(kj, km, rmin, c1min, c2max, U, P, NULL, D, o, with_distances);
}

/* nb poses X + 12 q of design D into o + HEXA_POSE_NOUT q: one SIMD block (hexa_simd.h) when w > 1 (the
 * block width, nb <= w), else pose by pose on the scalar path; the same results either way */
static void eval_block(int nb, const double *X, const double *D, double *o, work_t *wk, int with_distances,
                       int w) {
    hexa_block_out b;
    int q;
    if (w > 1 && hexa_block(nb, X, D, with_distances, &b) == 0) {
        for (q = 0; q < nb; ++q)
            pose_outputs(b.kj[q], b.km[q], b.rmin[q], b.c1min[q], b.c2max[q], NULL, NULL, b.dist + 3 * q, D,
                         o + HEXA_POSE_NOUT * q, with_distances);
        return;
    }
    for (q = 0; q < nb; ++q) eval_pose(X + 12 * q, D, o + HEXA_POSE_NOUT * q, wk, with_distances);
}

int hexa_design_ok(long n_designs, const double *params, double *out) {
    work_t wk;
    long d;
    if (n_designs < 0 || !params || !out) return -1;
    for (d = 0; d < n_designs; ++d) out[d] = design_ok(params + HEXA_NPARAM * d, &wk) ? 1.0 : 0.0;
    return 0;
}

/* shared loop of hexa_eval_poses (all HEXA_POSE_NOUT outputs) and hexa_eval_indices (the first two) */
static int eval_poses_impl(long n_designs, const double *params, long n_poses, const double *poses,
                           double *out, int nout) {
    work_t wk;
    double D[HEXA_NDESIGN], o[HEXA_POSE_NOUT * HEXA_SIMD_MAXW];
    long d, k;
    int m, q, w = hexa_simd_width();
    if (n_designs < 0 || n_poses < 0 || !params || !poses || !out) return -1;
    double *X = (double *)malloc(sizeof(double) * 12 * (size_t)(n_poses > 0 ? n_poses : 1));
    if (!X) return -2;
    for (k = 0; k < n_poses; ++k) CALL_GENERATED(hexa_pose, &wk, poses + 6 * k, X + 12 * k);
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + HEXA_NPARAM * d;
        double *od = out + (size_t)nout * n_poses * d;
        if (!design_ok(p, &wk)) {
            for (k = 0; k < n_poses * nout; ++k) od[k] = NAN;
            if (nout > 2) for (k = 0; k < n_poses; ++k) od[nout * k + 2] = 0.0;
            continue;
        }
        CALL_GENERATED(hexa_design, &wk, p, D);
        for (k = 0; k < n_poses; k += w) {
            int nb = n_poses - k < w ? (int)(n_poses - k) : w;
            eval_block(nb, X + 12 * k, D, o, &wk, nout > 6, w);
            for (q = 0; q < nb; ++q)
                for (m = 0; m < nout; ++m) od[nout * (k + q) + m] = o[HEXA_POSE_NOUT * q + m];
        }
    }
    free(X);
    return 0;
}

int hexa_eval_poses(long n_designs, const double *params, long n_poses, const double *poses, double *out) {
    return eval_poses_impl(n_designs, params, n_poses, poses, out, HEXA_POSE_NOUT);
}

int hexa_eval_indices(long n_designs, const double *params, long n_poses, const double *poses, double *out) {
    return eval_poses_impl(n_designs, params, n_poses, poses, out, 2);
}

int hexa_eval_global(long n_designs, const double *params, long n_poses, const double *poses,
                     const double *weights, const double *counts, double *out) {
    work_t wk;
    double D[HEXA_NDESIGN], ob[HEXA_POSE_NOUT * HEXA_SIMD_MAXW];
    long d, k;
    int q, w = hexa_simd_width();
    if (n_designs < 0 || n_poses <= 0 || !params || !poses || !weights || !out) return -1;
    double *X = (double *)malloc(sizeof(double) * 12 * (size_t)n_poses);
    double n_total = grid_total(counts, n_poses);
    if (!X) return -2;
    for (k = 0; k < n_poses; ++k) CALL_GENERATED(hexa_pose, &wk, poses + 6 * k, X + 12 * k);
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + HEXA_NPARAM * d;
        double *g = out + HEXA_GLOBAL_NOUT * d;
        for (k = 0; k < HEXA_GLOBAL_NOUT; ++k) g[k] = NAN;
        if (!design_ok(p, &wk)) { g[4] = 0.0; continue; }
        CALL_GENERATED(hexa_design, &wk, p, D);
        index_sums s;
        double c1min = INFINITY, c2max = -INFINITY, dp = INFINITY, da = INFINITY, dr = INFINITY;
        index_sums_start(&s);
        for (k = 0; k < n_poses; k += w) {
            int nb = n_poses - k < w ? (int)(n_poses - k) : w;
            eval_block(nb, X + 12 * k, D, ob, &wk, 1, w);
            for (q = 0; q < nb; ++q) {
                const double *o = ob + HEXA_POSE_NOUT * q;
                if (!index_sums_add(&s, o, weights[k + q], counts ? counts[k + q] : 1.0)) continue;
                c1min = fmin(c1min, o[4]); c2max = fmax(c2max, o[5]);
                dp = fmin(dp, o[6]); da = fmin(da, o[7]); dr = fmin(dr, o[8]);
            }
        }
        index_sums_store(&s, n_total, g);
        if (s.n_ok > 0) {
            g[6] = acos(fmax(-1.0, fmin(1.0, c1min))) * 180.0 / PI_;
            g[7] = acos(fmax(-1.0, fmin(1.0, c2max))) * 180.0 / PI_;
            g[8] = dp; g[9] = da; g[10] = dr;
        }
    }
    free(X);
    return 0;
}

/* ---------------------------------------------------------------- full-matrix local outputs */

static void fill_nan(double *a, int n) { int i; for (i = 0; i < n; ++i) a[i] = NAN; }

int hexa_eval_local(const double *params, long n_poses, const double *poses, const hexa_local_out *out) {
    work_t wk;
    double D[HEXA_NDESIGN], X[12];
    /* scratch for the outputs the caller does not want (NULL) and for those needed internally */
    double th_s[6], JX_s[36], J_s[36], Jq_s[6], Jd_s[36], M_s[36], MJ_s[36], reach[6], c1[6], c2[6];
    long k;
    int i;
    if (n_poses < 0 || !params || !poses || !out) return -1;
    int valid = design_ok(params, &wk);
    if (valid) CALL_GENERATED(hexa_design, &wk, params, D);
    for (k = 0; k < n_poses; ++k) {
        double *th = out->theta ? out->theta + 6 * k : th_s;
        double *JX = out->J_X ? out->J_X + 36 * k : JX_s;
        double *J = out->J ? out->J + 36 * k : J_s;
        double *Jq = out->J_q ? out->J_q + 6 * k : Jq_s;
        double *Jd = out->J_d ? out->J_d + 36 * k : Jd_s;
        double *M = out->M ? out->M + 36 * k : M_s;
        double *MJ = out->MJ ? out->MJ + 36 * k : MJ_s;
        double kj = NAN, km = NAN, rmin = -INFINITY;
        if (valid) {
            CALL_GENERATED(hexa_pose, &wk, poses + 6 * k, X);
            wk.arg[0] = X; wk.arg[1] = D;
            /* hexa_local writes J_X^T, J^T, J_d^T, (M J)^T column-major = J_X, J, J_d, M J row-major */
            wk.res[0] = th; wk.res[1] = reach; wk.res[2] = JX; wk.res[3] = J; wk.res[4] = Jq;
            wk.res[5] = Jd; wk.res[6] = M; wk.res[7] = MJ; wk.res[8] = c1; wk.res[9] = c2;
            hexa_local(wk.arg, wk.res, wk.iw, wk.w, 0);
            rmin = reach[0];
            for (i = 1; i < 6; ++i) rmin = mn(rmin, reach[i]);
            /* cond(A^T) = cond(A): the row-major buffers go to the column-major kernel as they are */
            if (rmin >= 0.0) { double k2[2]; hexa_inv_cond_fast6x2(Jd, MJ, k2); kj = k2[0]; km = k2[1]; }
        }
        int reached = rmin >= 0.0, ok = reached && nonsingular(kj, km);
        if (!ok) {
            fill_nan(th, 6); fill_nan(JX, 36); fill_nan(J, 36); fill_nan(Jq, 6);
            fill_nan(Jd, 36); fill_nan(M, 36); fill_nan(MJ, 36);
        }
        for (i = 0; i < 6; ++i) {   /* cosines of a reachable pose are finite: inline clamps suffice */
            if (out->alpha1_deg) out->alpha1_deg[6 * k + i] = ok ? acos(mx(-1.0, mn(1.0, c1[i]))) * (180.0 / PI_) : NAN;
            if (out->alpha2_deg) out->alpha2_deg[6 * k + i] = ok ? acos(mx(-1.0, mn(1.0, c2[i]))) * (180.0 / PI_) : NAN;
        }
        if (out->inv_kJ) out->inv_kJ[k] = ok ? kj : NAN;
        if (out->inv_kM) out->inv_kM[k] = ok ? km : NAN;
        if (out->reachable) out->reachable[k] = (unsigned char)ok;
        if (out->singular) out->singular[k] = (unsigned char)(reached && !ok);
    }
    return 0;
}

/* ---------------------------------------------------------------- the optimisers' problem in one call */

/* exists column: theta_B's margin g[k] / |r_B|, or 1 (MISSING_PENALTY) where another rule fails or the value
 * is not finite (hexa_sym.indices.constraints.existence_margin) */
static double exists_margin(const double *g, const double *x, int k) {
    int r;
    for (r = 0; r < HEXA_NEXIST; ++r)
        if (r != k && (EXIST_STRICT[r] ? !(g[r] < 0.0) : !(g[r] <= 0.0))) return 1.0;
    double v = g[k] / fabs(x[0]);
    return isfinite(v) ? v : 1.0;
}

/* numpy's maximum: NaN if either operand is NaN */
static inline double np_max(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a >= b ? a : b); }

int hexa_eval_problem(long n_designs, const double *X, long n_poses, const double *poses, const double *weights,
                      const double *counts, const double *c, double *params, double *glob, double *F, double *G) {
    const double *scale = c, *tail = c + 5, *lo = c + 8, *hi = c + 13, *span = c + 18, *lim = c + 23;
    const int k_exist = (int)c[30], realistic = c[31] != 0.0, n_g = realistic ? 10 : 8;
    work_t wk;
    double g[HEXA_NEXIST];
    long d;
    int j;
    if (n_designs < 0 || !X || !params || !glob || !F || !G) return -1;
    for (d = 0; d < n_designs; ++d) {         /* model parameters; NaN rows where the design does not exist */
        const double *x = X + 5 * d;
        double *p = params + HEXA_NPARAM * d;
        for (j = 0; j < 5; ++j) p[j] = x[j] * scale[j];
        for (j = 0; j < 3; ++j) p[5 + j] = tail[j];
        CALL_GENERATED(hexa_exists, &wk, p, g);
        G[n_g * d] = exists_margin(g, x, k_exist);
        if (!design_exists(p, HEXA_NPARAM, g, EXIST_STRICT, HEXA_NEXIST))
            for (j = 0; j < HEXA_NPARAM; ++j) p[j] = NAN;
    }
    int rc = hexa_eval_global(n_designs, params, n_poses, poses, weights, counts, glob);
    if (rc) return rc;
    for (d = 0; d < n_designs; ++d) {         /* hexa_sym.indices.constraints.evaluate_constraints */
        const double *x = X + 5 * d, *o = glob + HEXA_GLOBAL_NOUT * d;
        double *gd = G + n_g * d, b = -INFINITY;
        for (j = 0; j < 5; ++j) b = np_max(b, np_max(lo[j] - x[j], x[j] - hi[j]) / span[j]);
        double m = sqrt(np_max(1.0 - o[5], 0.0)) - 1.0, frac = o[4];
        gd[1] = b;
        gd[2] = (m > 0.0 || frac >= 1.0) ? m : np_max(m, 1.0 - frac);
        gd[3] = (o[6] - lim[0]) / lim[0];
        gd[4] = (lim[1] - o[7]) / lim[1];
        gd[5] = (lim[2] - o[2]) / lim[2];
        gd[6] = (lim[3] - o[3]) / lim[3];
        gd[7] = (lim[4] - (realistic ? o[9] : o[8])) / lim[4];
        if (realistic) { gd[8] = NAN; gd[9] = (lim[6] - o[10]) / lim[6]; }  /* 8: joint spacing, set by the caller */
        for (j = 1; j < n_g; ++j) if (!isfinite(gd[j])) gd[j] = 1.0;
        F[2 * d] = -o[0]; F[2 * d + 1] = -o[1];
        for (j = 0; j < 2; ++j) if (!isfinite(F[2 * d + j])) F[2 * d + j] = 0.0;
    }
    return 0;
}
