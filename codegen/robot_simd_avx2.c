/* robot_simd_avx2.c -- a contract robot's pose kernels on 4 lanes, built
 * with -mavx2 -mfma (and -ffp-contract=off, as the whole library); a stub without those flags. */
#include "robot_simd.h"
#if ROBOT_SIMD_OK && defined(__AVX2__) && defined(__FMA__) && defined(__GNUC__)
#define SIMD_W HEXA_SIMD_W_AVX2
#define SIMD_NAME(x) x##_avx2
#include "robot_simd_block.h"
int hexa_simd_built_avx2(void) { return SIMD_BUILT; }
#else
int hexa_simd_built_avx2(void) { return 0; }
int robot_block_avx2(int nb, const double *X, const double *p, robot_block_out *out) {
    (void)nb; (void)X; (void)p; (void)out;
    return -1;
}
#endif
