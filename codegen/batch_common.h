/* batch_common.h -- what the batch loops of hexa_batch.c (the Hexa) and robot_batch.c (any robot of the
 * contract) share: the existence decision and the reduction of the local indices over a grid.
 * Header-only (static inline), so each loop keeps its calls inlined. */
#ifndef BATCH_COMMON_H
#define BATCH_COMMON_H

#include <math.h>

/* Call the generated CasADi function f of one input and one output with the work arrays of *wk (a struct
 * with arg, res, iw and w sized for every generated function the loop calls). */
#define CALL_GENERATED(f, wk, in, out) \
    ((wk)->arg[0] = (in), (wk)->res[0] = (out), f((wk)->arg, (wk)->res, (wk)->iw, (wk)->w, 0))

/* A design exists iff its n_param parameters are finite and every existence rule holds: g[k] < 0 where
 * strict[k], g[k] <= 0 otherwise. g comes from the generated hexa_exists / robot_exists, the expressions
 * of the robot contract (RobotModel.existence_rules), which numpy and IPOPT evaluate too. */
static inline int design_exists(const double *p, int n_param, const double *g, const unsigned char *strict,
                                int n_rule) {
    int k;
    for (k = 0; k < n_param; ++k) if (!isfinite(p[k])) return 0;
    for (k = 0; k < n_rule; ++k) if (strict[k] ? !(g[k] < 0.0) : !(g[k] <= 0.0)) return 0;
    return 1;
}

/* Sum of the counts of a grid's poses (counts NULL: each pose stands for one) */
static inline double grid_total(const double *counts, long n_poses) {
    double n = 0.0;
    long k;
    for (k = 0; k < n_poses; ++k) n += counts ? counts[k] : 1.0;
    return n;
}

/* Running reduction of the per-pose outputs o = [inv_kJ, inv_kM, reachable, reach_min, ...] over a grid
 * into the first six global outputs [eta_J, eta_M, min_inv_kJ, min_inv_kM, frac_reachable, reach_min]. */
typedef struct { double sj, sm, mj, mm, rmin, n_ok; } index_sums;

static inline void index_sums_start(index_sums *s) {
    s->sj = s->sm = 0.0; s->mj = s->mm = s->rmin = INFINITY; s->n_ok = 0.0;
}

/* adds pose o with quadrature weight and count; returns 1 when the pose is reached (not singular) */
static inline int index_sums_add(index_sums *s, const double *o, double weight, double count) {
    s->rmin = fmin(s->rmin, o[3]);
    if (o[2] != 1.0) return 0;
    s->n_ok += count;
    s->sj += weight * o[0]; s->sm += weight * o[1];
    s->mj = fmin(s->mj, o[0]); s->mm = fmin(s->mm, o[1]);
    return 1;
}

/* g[0..5]; the indices stay as they are (NaN) unless every pose of the grid is reached */
static inline void index_sums_store(const index_sums *s, double n_total, double *g) {
    g[4] = s->n_ok / n_total;
    g[5] = s->rmin;
    if (s->n_ok == n_total) { g[0] = s->sj; g[1] = s->sm; g[2] = s->mj; g[3] = s->mm; }
}

#endif
