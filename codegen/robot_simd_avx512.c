/* robot_simd_avx512.c -- a contract robot's pose kernels on 8 lanes, built
 * with -mavx512f (and -ffp-contract=off, as the whole library); a stub without those flags. */
#include "robot_simd.h"
#if ROBOT_SIMD_OK && defined(__AVX512F__) && defined(__GNUC__)
#define SIMD_W HEXA_SIMD_W_AVX512
#define SIMD_NAME(x) x##_avx512
#include "robot_simd_block.h"
int hexa_simd_built_avx512(void) { return SIMD_BUILT; }
#else
int hexa_simd_built_avx512(void) { return 0; }
int robot_block_avx512(int nb, const double *X, const double *p, robot_block_out *out) {
    (void)nb; (void)X; (void)p; (void)out;
    return -1;
}
#endif
