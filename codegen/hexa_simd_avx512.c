/* hexa_simd_avx512.c -- the Hexa's pose kernels on 8 lanes (one 512-bit register per vector), built
 * with -mavx512f (and -ffp-contract=off, as the whole library); a stub without those flags. */
#include "hexa_simd.h"
#if defined(__AVX512F__) && defined(__GNUC__)
#define SIMD_W HEXA_SIMD_W_AVX512
#define SIMD_NAME(x) x##_avx512
#include "hexa_simd_block.h"
int hexa_simd_built_avx512(void) { return SIMD_BUILT; }
#else
int hexa_simd_built_avx512(void) { return 0; }
int hexa_block_avx512(int nb, const double *X, const double *D, int with_links, hexa_block_out *out) {
    (void)nb; (void)X; (void)D; (void)with_links; (void)out;
    return -1;
}
#endif
