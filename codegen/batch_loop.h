/* batch_loop.h -- the one designs x poses loop of the batch evaluators (hexa_batch.c for the Hexa's
 * hand-tuned kernels, robot_batch.c for any robot of the contract): the poses turned into pose vectors
 * once, each design checked for existence, its poses evaluated in blocks of the SIMD width, and the
 * indices reduced over the grid (batch_common.h's index_sums) with the robot's own quantities.
 *
 * Include it after defining:
 *   BL_NPARAM, BL_NDESIGN        parameters per design row; size of the per-design vector
 *   BL_POSE_NOUT, BL_GLOBAL_NOUT outputs per pose (inv_kJ, inv_kM, reachable, reach_min, ...) and per design
 *   work_t                       the generated functions' work arrays
 *   BL_POSE(wk, pose, X)         the pose vector X (12) of a pose (6)
 *   design_ok(p, wk)             1 when the design p exists
 *   bl_design(p, buf, wk)        the per-design vector (in buf, or p itself)
 *   bl_block(nb, X, D, o, wk, nout, w)   nb <= w poses X + 12 q into o + BL_POSE_NOUT q; nout: the outputs
 *                                the caller keeps (a kernel may skip the others)
 *   bl_quant (a struct), bl_quant_start(&qs), bl_quant_add(&qs, o), bl_quant_store(&qs, g)
 *                                the running reduction of the outputs after the first four over the reached
 *                                poses, stored into g[6...] when at least one pose is reached */
#ifndef BATCH_LOOP_H
#define BATCH_LOOP_H

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include "batch_common.h"

/* the first nout of the BL_POSE_NOUT per-pose outputs of n_designs x n_poses into out (design-major) */
static int batch_eval_poses(long n_designs, const double *params, long n_poses, const double *poses,
                            double *out, int nout) {
    work_t wk;
    double Dbuf[BL_NDESIGN], o[BL_POSE_NOUT * HEXA_SIMD_MAXW];
    long d, k;
    int m, q, w = hexa_simd_width();
    if (n_designs < 0 || n_poses < 0 || !params || !poses || !out) return -1;
    double *X = (double *)malloc(sizeof(double) * 12 * (size_t)(n_poses > 0 ? n_poses : 1));
    if (!X) return -2;
    for (k = 0; k < n_poses; ++k) BL_POSE(&wk, poses + 6 * k, X + 12 * k);
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + BL_NPARAM * d;
        double *od = out + (size_t)nout * n_poses * d;
        if (!design_ok(p, &wk)) {
            for (k = 0; k < n_poses * nout; ++k) od[k] = NAN;
            if (nout > 2) for (k = 0; k < n_poses; ++k) od[nout * k + 2] = 0.0;
            continue;
        }
        const double *D = bl_design(p, Dbuf, &wk);
        for (k = 0; k < n_poses; k += w) {
            int nb = n_poses - k < w ? (int)(n_poses - k) : w;
            bl_block(nb, X + 12 * k, D, o, &wk, nout, w);
            for (q = 0; q < nb; ++q)
                for (m = 0; m < nout; ++m) od[nout * (k + q) + m] = o[BL_POSE_NOUT * q + m];
        }
    }
    free(X);
    return 0;
}

/* BL_GLOBAL_NOUT per-design outputs over a grid (weights, counts: NULL or how many poses each stands for) */
static int batch_eval_global(long n_designs, const double *params, long n_poses, const double *poses,
                             const double *weights, const double *counts, double *out) {
    work_t wk;
    double Dbuf[BL_NDESIGN], ob[BL_POSE_NOUT * HEXA_SIMD_MAXW];
    long d, k;
    int q, w = hexa_simd_width();
    if (n_designs < 0 || n_poses <= 0 || !params || !poses || !weights || !out) return -1;
    double *X = (double *)malloc(sizeof(double) * 12 * (size_t)n_poses);
    double n_total = grid_total(counts, n_poses);
    if (!X) return -2;
    for (k = 0; k < n_poses; ++k) BL_POSE(&wk, poses + 6 * k, X + 12 * k);
    for (d = 0; d < n_designs; ++d) {
        const double *p = params + BL_NPARAM * d;
        double *g = out + BL_GLOBAL_NOUT * d;
        for (k = 0; k < BL_GLOBAL_NOUT; ++k) g[k] = NAN;
        if (!design_ok(p, &wk)) { g[4] = 0.0; continue; }
        const double *D = bl_design(p, Dbuf, &wk);
        index_sums s;
        bl_quant qs;
        index_sums_start(&s);
        bl_quant_start(&qs);
        for (k = 0; k < n_poses; k += w) {
            int nb = n_poses - k < w ? (int)(n_poses - k) : w;
            bl_block(nb, X + 12 * k, D, ob, &wk, BL_POSE_NOUT, w);
            for (q = 0; q < nb; ++q) {
                const double *o = ob + BL_POSE_NOUT * q;
                if (!index_sums_add(&s, o, weights[k + q], counts ? counts[k + q] : 1.0)) continue;
                bl_quant_add(&qs, o);
            }
        }
        index_sums_store(&s, n_total, g);
        if (s.n_ok > 0) bl_quant_store(&qs, g);
    }
    free(X);
    return 0;
}

#endif
