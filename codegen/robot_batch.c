/* robot_batch.c -- loops over designs and poses around the generated robot_core (see robot_batch.h). */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include "robot_batch.h"
#include "robot_gen.h"
#include "robot_sizes.h"
#include "robot_simd.h"
#include "batch_common.h"

/* 1/cond_2 of J_d and M J (ROBOT_NDOF x ROBOT_NDOF, column-major) into k2[0], k2[1] */
#if ROBOT_NDOF == 6
#include "cond_gram.h"
#define INV_COND_PAIR(A, B, k2) hexa_inv_cond_fast6x2((A), (B), (k2))
#elif ROBOT_NDOF == 3
#include "cond_small.h"
#define INV_COND_PAIR(A, B, k2) ((k2)[0] = inv_cond3(A), (k2)[1] = inv_cond3(B))
#else
#error "robot_batch.c has condition kernels for ROBOT_NDOF 6 and 3 only"
#endif

#define POSE_NOUT (4 + ROBOT_NQUANT)
#define GLOBAL_NOUT (6 + ROBOT_NQUANT)

typedef struct {
    const casadi_real *arg[ROBOT_SZ_ARG > 2 ? ROBOT_SZ_ARG : 2];
    casadi_real *res[ROBOT_SZ_RES > 4 ? ROBOT_SZ_RES : 4];
    casadi_int iw[ROBOT_SZ_IW > 0 ? ROBOT_SZ_IW : 1];
    casadi_real w[ROBOT_SZ_W > 0 ? ROBOT_SZ_W : 1];
} work_t;

int robot_nparam(void) { return ROBOT_NPARAM; }
int robot_nquant(void) { return ROBOT_NQUANT; }

static const unsigned char EXIST_STRICT[ROBOT_NEXIST] = ROBOT_EXIST_STRICT;

/* the existence rule, generated from the same CasADi expressions as the numpy check and IPOPT */
static int design_ok(const double *p, work_t *wk) {
    double g[ROBOT_NEXIST];
    CALL_GENERATED(robot_exists, wk, p, g);
    return design_exists(p, ROBOT_NPARAM, g, EXIST_STRICT, ROBOT_NEXIST);
}

/* o[0..3] of a pose from its indices and reach margin */
static void pose_store(double kj, double km, double rmin, double *o) {
    int ok = rmin >= 0.0 && isfinite(kj) && isfinite(km) && kj > 0.0 && km > 0.0;
    o[0] = ok ? kj : NAN; o[1] = ok ? km : NAN; o[2] = ok ? 1.0 : 0.0; o[3] = rmin;
}

/* X: pose vector [x; vec(R)], p: parameters; o: POSE_NOUT outputs */
static void eval_pose(const double *X, const double *p, double *o, work_t *wk) {
    double reach[ROBOT_NLEG], Jd[ROBOT_NDOF * ROBOT_NDOF], MJ[ROBOT_NDOF * ROBOT_NDOF];
    int i;
    wk->arg[0] = X; wk->arg[1] = p;
    wk->res[0] = reach; wk->res[1] = Jd; wk->res[2] = MJ; wk->res[3] = o + 4;
    robot_core(wk->arg, wk->res, wk->iw, wk->w, 0);
    double rmin = reach[0];
    for (i = 1; i < ROBOT_NLEG; ++i) rmin = reach[i] < rmin ? reach[i] : rmin;
    double kj = NAN, km = NAN;
    if (rmin >= 0.0) { double k2[2]; INV_COND_PAIR(Jd, MJ, k2); kj = k2[0]; km = k2[1]; }
    pose_store(kj, km, rmin, o);
}

/* nb poses X + 12 q into o + POSE_NOUT q: one SIMD block (robot_simd.h) when w > 1, else pose by pose
 * (the same results either way) */
static void eval_block(int nb, const double *X, const double *p, double *o, work_t *wk, int w) {
    robot_block_out b;
    int q, m;
    if (w > 1 && robot_block(nb, X, p, &b) == 0) {
        for (q = 0; q < nb; ++q) {
            pose_store(b.kj[q], b.km[q], b.rmin[q], o + POSE_NOUT * q);
            for (m = 0; m < ROBOT_NQUANT; ++m) o[POSE_NOUT * q + 4 + m] = b.quant[ROBOT_NQUANT * q + m];
        }
        return;
    }
    for (q = 0; q < nb; ++q) eval_pose(X + 12 * q, p, o + POSE_NOUT * q, wk);
}

int robot_design_ok(long n_designs, const double *params, double *out) {
    work_t wk;
    long d;
    if (n_designs < 0 || !params || !out) return -1;
    for (d = 0; d < n_designs; ++d) out[d] = design_ok(params + ROBOT_NPARAM * d, &wk) ? 1.0 : 0.0;
    return 0;
}

int robot_eval_poses(long n_designs, const double *params, long n_poses, const double *poses, double *out) {
    work_t wk;
    double X[12 * HEXA_SIMD_MAXW];
    long d, k;
    int q, w = hexa_simd_width();
    if (n_designs < 0 || n_poses < 0 || !params || !poses || !out) return -1;
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + ROBOT_NPARAM * d;
        double *od = out + (size_t)POSE_NOUT * n_poses * d;
        if (!design_ok(p, &wk)) {
            for (k = 0; k < n_poses * POSE_NOUT; ++k) od[k] = NAN;
            for (k = 0; k < n_poses; ++k) od[POSE_NOUT * k + 2] = 0.0;
            continue;
        }
        for (k = 0; k < n_poses; k += w) {
            int nb = n_poses - k < w ? (int)(n_poses - k) : w;
            for (q = 0; q < nb; ++q) CALL_GENERATED(robot_pose, &wk, poses + 6 * (k + q), X + 12 * q);
            eval_block(nb, X, p, od + POSE_NOUT * k, &wk, w);
        }
    }
    return 0;
}

int robot_eval_global(long n_designs, const double *params, long n_poses, const double *poses,
                      const double *weights, const double *counts, double *out) {
    work_t wk;
    double ob[POSE_NOUT * HEXA_SIMD_MAXW], qmin[ROBOT_NQUANT > 0 ? ROBOT_NQUANT : 1];
    long d, k;
    int m, q, w = hexa_simd_width();
    if (n_designs < 0 || n_poses <= 0 || !params || !poses || !weights || !out) return -1;
    double *X = (double *)malloc(sizeof(double) * 12 * (size_t)n_poses);
    double n_total = grid_total(counts, n_poses);
    if (!X) return -2;
    for (k = 0; k < n_poses; ++k) CALL_GENERATED(robot_pose, &wk, poses + 6 * k, X + 12 * k);
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + ROBOT_NPARAM * d;
        double *g = out + GLOBAL_NOUT * d;
        index_sums s;
        for (k = 0; k < GLOBAL_NOUT; ++k) g[k] = NAN;
        if (!design_ok(p, &wk)) { g[4] = 0.0; continue; }
        index_sums_start(&s);
        for (m = 0; m < ROBOT_NQUANT; ++m) qmin[m] = INFINITY;
        for (k = 0; k < n_poses; k += w) {
            int nb = n_poses - k < w ? (int)(n_poses - k) : w;
            eval_block(nb, X + 12 * k, p, ob, &wk, w);
            for (q = 0; q < nb; ++q) {
                const double *o = ob + POSE_NOUT * q;
                if (!index_sums_add(&s, o, weights[k + q], counts ? counts[k + q] : 1.0)) continue;
                for (m = 0; m < ROBOT_NQUANT; ++m) qmin[m] = fmin(qmin[m], o[4 + m]);
            }
        }
        index_sums_store(&s, n_total, g);
        if (s.n_ok > 0) for (m = 0; m < ROBOT_NQUANT; ++m) g[6 + m] = qmin[m];
    }
    free(X);
    return 0;
}

/* ---------------------------------------------------------------- the optimisers' problem in one call */

/* numpy's maximum: NaN if either operand is NaN */
static inline double np_max(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a >= b ? a : b); }

#define C_PENALTY 0
#define C_KJ 1
#define C_KM 2
#define C_LO 3
#define C_HI (C_LO + ROBOT_NVAR)
#define C_SPAN (C_HI + ROBOT_NVAR)
#define C_MARGIN (C_SPAN + ROBOT_NVAR)
#define PROBLEM_NCONST (C_MARGIN + ROBOT_NEXIST)
#define PROBLEM_NG (5 + ROBOT_NQUANT)

int robot_problem_nconst(void) { return PROBLEM_NCONST; }

int robot_eval_problem(long n_designs, const double *X, const double *params, const double *floors,
                       long n_poses, const double *poses, const double *weights, const double *counts,
                       const double *c, double *glob, double *ok, double *F, double *G) {
    const double pen = c[C_PENALTY], kJ = c[C_KJ], kM = c[C_KM];
    work_t wk;
    double g[ROBOT_NEXIST];
    long d;
    int j;
    if (n_designs < 0 || !X || !params || (ROBOT_NQUANT > 0 && !floors) || !c || !glob || !ok || !F || !G)
        return -1;
    int rc = robot_eval_global(n_designs, params, n_poses, poses, weights, counts, glob);
    if (rc) return rc;
    for (d = 0; d < n_designs; ++d) {   /* hexa_sym.indices.robot_constraints.robot_constraint_matrix */
        const double *x = X + ROBOT_NVAR * d, *p = params + ROBOT_NPARAM * d, *o = glob + GLOBAL_NOUT * d;
        const double *fl = floors + ROBOT_NQUANT * d;
        double *gd = G + PROBLEM_NG * d;
        int fin = 1;
        for (j = 0; j < ROBOT_NPARAM; ++j) fin &= isfinite(p[j]) != 0;
        CALL_GENERATED(robot_exists, &wk, p, g);
        ok[d] = design_exists(p, ROBOT_NPARAM, g, EXIST_STRICT, ROBOT_NEXIST) ? 1.0 : 0.0;
        double e = g[0] + c[C_MARGIN];          /* the rule closed as IPOPT sees it, its largest value */
        for (j = 1; j < ROBOT_NEXIST; ++j) e = np_max(e, g[j] + c[C_MARGIN + j]);
        gd[0] = fin ? e : pen;
        double b = -INFINITY;                    /* the largest excursion from the box, relative to its span */
        for (j = 0; j < ROBOT_NVAR; ++j)
            b = np_max(b, np_max(c[C_LO + j] - x[j], x[j] - c[C_HI + j]) / c[C_SPAN + j]);
        gd[1] = b;
        gd[2] = np_max(-o[5], 1.0 - o[4]);
        for (j = 0; j < ROBOT_NQUANT; ++j) {     /* (floor - q) / |floor|, absolute for a zero floor */
            double s = fl[j] != 0.0 ? fabs(fl[j]) : 1.0;
            gd[3 + j] = (fl[j] - o[6 + j]) / s;
        }
        gd[3 + ROBOT_NQUANT] = (kJ - o[2]) / kJ;
        gd[4 + ROBOT_NQUANT] = (kM - o[3]) / kM;
        for (j = 0; j < PROBLEM_NG; ++j) if (!isfinite(gd[j])) gd[j] = pen;
        F[2 * d] = -o[0]; F[2 * d + 1] = -o[1];
        for (j = 0; j < 2; ++j) if (!isfinite(F[2 * d + j])) F[2 * d + j] = 0.0;
    }
    return 0;
}
