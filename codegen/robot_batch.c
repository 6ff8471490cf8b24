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

/* the loops of batch_loop.h, with the parameter row as the design vector and the minima of the
 * quantities over the reached poses */
#define BL_NPARAM ROBOT_NPARAM
#define BL_NDESIGN 1
#define BL_POSE_NOUT POSE_NOUT
#define BL_GLOBAL_NOUT GLOBAL_NOUT
#define BL_POSE(wk, pose, X) CALL_GENERATED(robot_pose, wk, pose, X)

static const double *bl_design(const double *p, double *buf, work_t *wk) { (void)buf; (void)wk; return p; }

static void bl_block(int nb, const double *X, const double *p, double *o, work_t *wk, int nout, int w) {
    (void)nout;
    eval_block(nb, X, p, o, wk, w);
}

typedef struct { double qmin[ROBOT_NQUANT > 0 ? ROBOT_NQUANT : 1]; } bl_quant;

static inline void bl_quant_start(bl_quant *s) { int m; for (m = 0; m < ROBOT_NQUANT; ++m) s->qmin[m] = INFINITY; }

static inline void bl_quant_add(bl_quant *s, const double *o) {
    int m;
    for (m = 0; m < ROBOT_NQUANT; ++m) s->qmin[m] = fmin(s->qmin[m], o[4 + m]);
}

static inline void bl_quant_store(const bl_quant *s, double *g) {
    int m;
    for (m = 0; m < ROBOT_NQUANT; ++m) g[6 + m] = s->qmin[m];
}

#include "batch_loop.h"

int robot_eval_poses(long n_designs, const double *params, long n_poses, const double *poses, double *out) {
    return batch_eval_poses(n_designs, params, n_poses, poses, out, POSE_NOUT);
}

int robot_eval_global(long n_designs, const double *params, long n_poses, const double *poses,
                      const double *weights, const double *counts, double *out) {
    return batch_eval_global(n_designs, params, n_poses, poses, weights, counts, out);
}
