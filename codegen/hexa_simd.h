/* hexa_simd.h -- the per-pose kernels across poses: the generated pose function (hexa_core, or robot_core
 * of a contract robot, robot_simd.h) and the fast inverse condition numbers of cond_gram.c on blocks of
 * 4 (AVX2) or 8 (AVX-512) poses, one pose per SIMD lane, in a structure-of-arrays layout, with run-time
 * dispatch from the CPU's features (hexa_simd.c, shared by every library).
 *
 * Levels: HEXA_SIMD_OFF (0: the scalar path, pose by pose, hexa_core + hexa_inv_cond_fast6x2),
 * HEXA_SIMD_AVX2 (2), HEXA_SIMD_AVX512 (3); HEXA_SIMD_AUTO (-1) picks the best level that was compiled
 * (the translation units hexa_simd_avx2.c / hexa_simd_avx512.c, or robot_simd_*.c, need -mavx2 -mfma /
 * -mavx512f) and that
 * the CPU supports.  Every level gives bitwise the same results: each lane performs the operations of
 * the scalar generated code and of cond_gram.c's paired routine, in the same order (with
 * -ffp-contract=off, as the library is built); poses whose fast result is below COND_GRAM_FAST_MIN go
 * to the accurate kernel hexa_inv_cond one by one, as on the scalar path. */
#ifndef HEXA_SIMD_H
#define HEXA_SIMD_H

#ifdef __cplusplus
extern "C" {
#endif

#define HEXA_SIMD_AUTO (-1)
#define HEXA_SIMD_OFF 0
#define HEXA_SIMD_AVX2 2
#define HEXA_SIMD_AVX512 3
/** Lanes (poses per block) of each level, and the largest. */
#ifndef HEXA_SIMD_W_AVX2     /* overridable (-D) to test the 8-lane logic on an AVX2 machine */
#define HEXA_SIMD_W_AVX2 4
#endif
#define HEXA_SIMD_W_AVX512 8
#define HEXA_SIMD_MAXW 8

/** What a block of poses gives the batch loops (index q: pose q of the block). */
typedef struct {
    double kj[HEXA_SIMD_MAXW], km[HEXA_SIMD_MAXW];   /* 1/k_J, 1/k_M; NaN where rmin < 0 */
    double rmin[HEXA_SIMD_MAXW], c1min[HEXA_SIMD_MAXW], c2max[HEXA_SIMD_MAXW];
    /* with with_links: the minimum distances between the rods (without the pairs of hexa_links.h),
       between all rods, between the arms, of pose q at dist + 3 q (meaningful where the pose is reached) */
    double dist[3 * HEXA_SIMD_MAXW];
} hexa_block_out;

/** Select the level (HEXA_SIMD_AUTO, _OFF, _AVX2, _AVX512); returns the level now in use, or -1 (and
 *  nothing changes) when that level was not compiled or the CPU does not support it. */
int hexa_simd_set(int level);
/** The level in use (HEXA_SIMD_AUTO until the first call resolves it). */
int hexa_simd_get(void);
/** 1 when the level is compiled into this library and supported by the CPU (HEXA_SIMD_OFF: always). */
int hexa_simd_available(int level);
/** Poses per block at the level in use (1 for HEXA_SIMD_OFF). */
int hexa_simd_width(void);

/* 1 when the translation unit of that level was compiled with its flags (defined there) */
int hexa_simd_built_avx2(void);
int hexa_simd_built_avx512(void);

/* the Hexa's per-level blocks (hexa_simd_block.h): nb (1 <= nb <= the level's width) poses X + 12 q of
   the design vector D; return 0, or -1 when that level is not compiled or nb is out of range */
int hexa_block_avx2(int nb, const double *X, const double *D, int with_links, hexa_block_out *out);
int hexa_block_avx512(int nb, const double *X, const double *D, int with_links, hexa_block_out *out);

/** The Hexa's block at the level in use (-1 for HEXA_SIMD_OFF: the caller runs the scalar path). */
static inline int hexa_block(int nb, const double *X, const double *D, int with_links, hexa_block_out *out) {
    switch (hexa_simd_get()) {
    case HEXA_SIMD_AVX2: return hexa_block_avx2(nb, X, D, with_links, out);
    case HEXA_SIMD_AVX512: return hexa_block_avx512(nb, X, D, with_links, out);
    default: return -1;
    }
}

#ifdef __cplusplus
}
#endif

#endif /* HEXA_SIMD_H */
