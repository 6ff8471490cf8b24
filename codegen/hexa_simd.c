/* hexa_simd.c -- run-time choice of the SIMD level of the pose kernels (see hexa_simd.h), in every
 * library (the Hexa's and each contract robot's).  Compiled with the library's baseline flags; the
 * kernels are in the per-level translation units (hexa_simd_avx2.c, robot_simd_avx2.c, ...). */
#include "hexa_simd.h"

static int g_level = HEXA_SIMD_AUTO;

static int cpu_has(int level) {
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
    __builtin_cpu_init();
    if (level == HEXA_SIMD_AVX2) return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    if (level == HEXA_SIMD_AVX512) return __builtin_cpu_supports("avx512f");
#endif
    return level == HEXA_SIMD_OFF;
}

int hexa_simd_available(int level) {
    if (level == HEXA_SIMD_OFF) return 1;
    if (level == HEXA_SIMD_AVX2) return hexa_simd_built_avx2() && cpu_has(level);
    if (level == HEXA_SIMD_AVX512) return hexa_simd_built_avx512() && cpu_has(level);
    return 0;
}

int hexa_simd_set(int level) {
    if (level == HEXA_SIMD_AUTO)
        level = hexa_simd_available(HEXA_SIMD_AVX512) ? HEXA_SIMD_AVX512
              : hexa_simd_available(HEXA_SIMD_AVX2) ? HEXA_SIMD_AVX2 : HEXA_SIMD_OFF;
    if (!hexa_simd_available(level)) return -1;
    g_level = level;
    return level;
}

int hexa_simd_get(void) {
    if (g_level == HEXA_SIMD_AUTO) hexa_simd_set(HEXA_SIMD_AUTO);
    return g_level;
}

int hexa_simd_width(void) {
    switch (hexa_simd_get()) {
    case HEXA_SIMD_AVX2: return HEXA_SIMD_W_AVX2;
    case HEXA_SIMD_AVX512: return HEXA_SIMD_W_AVX512;
    default: return 1;
    }
}
