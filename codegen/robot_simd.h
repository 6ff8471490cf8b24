/* robot_simd.h -- a contract robot's pose kernels across poses (generated robot_core on lanes,
 * robot_core_lanes.h, and the lane form of cond_gram.c), levels and dispatch as in hexa_simd.h.
 * Built for 6x6 matrices (6-DOF robots); for other sizes the per-level units are stubs and the
 * loops run the scalar path. */
#ifndef ROBOT_SIMD_H
#define ROBOT_SIMD_H

#include "hexa_simd.h"
#include "robot_sizes.h"

#if !defined(ROBOT_NDOF) || ROBOT_NDOF == 6
#define ROBOT_SIMD_OK 1
#else
#define ROBOT_SIMD_OK 0
#endif

/** What a block of poses gives robot_batch.c (index q: pose q of the block). */
typedef struct {
    double kj[HEXA_SIMD_MAXW], km[HEXA_SIMD_MAXW], rmin[HEXA_SIMD_MAXW];  /* kj, km NaN where rmin < 0 */
    double quant[(ROBOT_NQUANT > 0 ? ROBOT_NQUANT : 1) * HEXA_SIMD_MAXW]; /* pose q: quant + NQUANT q */
} robot_block_out;

/* nb poses X + 12 q of parameters p (robot_simd_block.h); 0, or -1 when not compiled / nb out of range */
int robot_block_avx2(int nb, const double *X, const double *p, robot_block_out *out);
int robot_block_avx512(int nb, const double *X, const double *p, robot_block_out *out);

/** The block at the level in use (-1 for HEXA_SIMD_OFF: the caller runs the scalar path). */
static inline int robot_block(int nb, const double *X, const double *p, robot_block_out *out) {
    switch (hexa_simd_get()) {
    case HEXA_SIMD_AVX2: return robot_block_avx2(nb, X, p, out);
    case HEXA_SIMD_AVX512: return robot_block_avx512(nb, X, p, out);
    default: return -1;
    }
}

#endif /* ROBOT_SIMD_H */
