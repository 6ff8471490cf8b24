/* hexa_simd_block.h -- body of a SIMD translation unit (hexa_simd_avx2.c, hexa_simd_avx512.c): a block
 * of up to SIMD_W poses of one design through the generated hexa_core on lanes (hexa_core_lanes.h,
 * written by hexa_sym.compiled.lanes) and the lane form of hexa_gram.c (hexa_gram_lanes.h).  The
 * including file defines SIMD_W and SIMD_NAME(x) (the level's suffix). */
#include <math.h>
#include "simd_lanes.h"
#include "hexa_gram_lanes.h"
#include "hexa_gram.h"
#include "hexa_kernels.h"
#include "hexa_sizes.h"
#include "hexa_simd.h"
#include "simd_finish.h"

#if SIMD_W > HEXA_SIMD_MAXW
#error "SIMD_W exceeds HEXA_SIMD_MAXW"
#endif

#include "hexa_core_lanes.h"
#define SIMD_BUILT 1

int SIMD_NAME(hexa_block)(int nb, const double *X, const double *D, int with_links, hexa_block_out *out) {
    double Xs[12 * SIMD_W], Jd[36 * SIMD_W], MJ[36 * SIMD_W];
    double reach[6 * SIMD_W], c1[6 * SIMD_W], c2[6 * SIMD_W], U[18 * SIMD_W], P[18 * SIMD_W];
    double rj[SIMD_W], rm[SIMD_W];
    const double *arg[2];
    double *res[7];
    int i, q, any = 0;
    if (nb < 1 || nb > SIMD_W) return -1;
    for (q = 0; q < SIMD_W; ++q) {          /* transpose; lanes past nb repeat the last pose */
        const double *x = X + 12 * (q < nb ? q : nb - 1);
        for (i = 0; i < 12; ++i) Xs[i * SIMD_W + q] = x[i];
    }
    arg[0] = Xs; arg[1] = D;          /* D is uniform (the same for every lane) */
    res[0] = Jd; res[1] = MJ; res[2] = reach; res[3] = c1; res[4] = c2;
    res[5] = with_links ? U : 0; res[6] = with_links ? P : 0;
    hexa_core_lanes(arg, res);
    for (q = 0; q < nb; ++q) {              /* same reductions, same order, as the scalar eval_pose */
        double rmin = reach[q], c1min = c1[q], c2max = c2[q];
        for (i = 1; i < 6; ++i) {
            double r = reach[i * SIMD_W + q], a = c1[i * SIMD_W + q], b = c2[i * SIMD_W + q];
            rmin = r < rmin ? r : rmin; c1min = a < c1min ? a : c1min; c2max = b > c2max ? b : c2max;
        }
        out->rmin[q] = rmin; out->c1min[q] = c1min; out->c2max[q] = c2max;
        any |= rmin >= 0.0;
    }
    if (any) gram_ratio_lanes(Jd, MJ, rj, rm);
    for (q = 0; q < nb; ++q) {
        int reached = out->rmin[q] >= 0.0;
        out->kj[q] = reached ? simd_finish_cond(rj[q], Jd, q) : NAN;
        out->km[q] = reached ? simd_finish_cond(rm[q], MJ, q) : NAN;
    }
    if (with_links)
        for (q = 0; q < nb; ++q)
            for (i = 0; i < 18; ++i) { out->U[18 * q + i] = U[i * SIMD_W + q]; out->P[18 * q + i] = P[i * SIMD_W + q]; }
    return 0;
}
