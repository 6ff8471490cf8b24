/* hexa_simd_avx2.c -- the Hexa's pose kernels on 4 lanes (one 256-bit register per vector), built
 * with -mavx2 -mfma (and -ffp-contract=off, as the whole library); a stub without those flags. */
#include "hexa_simd.h"
#if defined(__AVX2__) && defined(__FMA__) && defined(__GNUC__)
#define SIMD_W HEXA_SIMD_W_AVX2
#define SIMD_NAME(x) x##_avx2
#include "hexa_simd_block.h"
int hexa_simd_built_avx2(void) { return SIMD_BUILT; }
#else
int hexa_simd_built_avx2(void) { return 0; }
int hexa_block_avx2(int nb, const double *X, const double *D, int with_links, hexa_block_out *out) {
    (void)nb; (void)X; (void)D; (void)with_links; (void)out;
    return -1;
}
#endif
