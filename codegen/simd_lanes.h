/* simd_lanes.h -- vectors of SIMD_W doubles (GCC/Clang vector extensions) for the kernels that run
 * across poses: lane q of every vector belongs to pose q of a block (structure-of-arrays layout).
 * Element-wise operations only, so each lane computes exactly the IEEE operations of the scalar code
 * whatever the other lanes hold.  The including file defines SIMD_W (a power of two, >= 2); the
 * instruction set comes from the flags of its translation unit (-mavx2 -mfma, -mavx512f, or none). */
#ifndef SIMD_LANES_H
#define SIMD_LANES_H

#include <math.h>
#include <string.h>

#if !defined(SIMD_W)
#error "define SIMD_W (lanes per vector) before including simd_lanes.h"
#endif
#if defined(__FAST_MATH__)
#error "the SIMD kernels rely on IEEE semantics (NaN tests): do not compile them with -ffast-math"
#endif

#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"   /* the vectors never cross a non-inlined call */
#endif

typedef double vd __attribute__((vector_size(8 * SIMD_W)));
typedef long long vl __attribute__((vector_size(8 * SIMD_W)));
typedef double vdu __attribute__((vector_size(8 * SIMD_W), aligned(8)));   /* unaligned access */

#define SIMD_INLINE static inline __attribute__((always_inline))

SIMD_INLINE vd VB(double x) { vd r; int q; for (q = 0; q < SIMD_W; ++q) r[q] = x; return r; }
SIMD_INLINE vd vld(const double *p) { return *(const vdu *)p; }
SIMD_INLINE void vst(double *p, vd x) { *(vdu *)p = x; }
/* m ? a : b lane by lane (m: all-ones or all-zeros per lane, as vector comparisons give) */
SIMD_INLINE vd vsel(vl m, vd a, vd b) { return (vd)((m & (vl)a) | (~m & (vl)b)); }
SIMD_INLINE int vany(vl m) {
    long long r = 0; int q;
    for (q = 0; q < SIMD_W; ++q) r |= m[q];
    return r != 0;
}
/* 1.0 where m, else 0.0 (what a C comparison gives as a double) */
SIMD_INLINE vd vbool(vl m) { return (vd)(m & (vl)VB(1.0)); }
/* C99 fmax / fmin: the other operand when one is NaN */
SIMD_INLINE vd vfmax(vd a, vd b) { return vsel((vl)(a >= b) | (vl)(b != b), a, b); }
SIMD_INLINE vd vfmin(vd a, vd b) { return vsel((vl)(a <= b) | (vl)(b != b), a, b); }
SIMD_INLINE vd vfabs(vd a) { return (vd)((vl)a & ~(vl)VB(-0.0)); }
SIMD_INLINE vd vcopysign(vd a, vd b) { return (vd)(((vl)a & ~(vl)VB(-0.0)) | ((vl)b & (vl)VB(-0.0))); }

#if defined(__AVX512F__) && SIMD_W >= 8
#include <immintrin.h>
#define SIMD_NATIVE 8
typedef __m512d simd_native;
#define SIMD_SQRT _mm512_sqrt_pd
#elif defined(__AVX__) && SIMD_W >= 4
#include <immintrin.h>
#define SIMD_NATIVE 4
typedef __m256d simd_native;
#define SIMD_SQRT _mm256_sqrt_pd
#elif defined(__SSE2__)
#include <emmintrin.h>
#define SIMD_NATIVE 2
typedef __m128d simd_native;
#define SIMD_SQRT _mm_sqrt_pd
#endif

SIMD_INLINE vd vsqrt(vd x) {
#if defined(SIMD_NATIVE)
    union { vd v; simd_native n[SIMD_W / SIMD_NATIVE]; } u;
    int i;
    u.v = x;
    for (i = 0; i < SIMD_W / SIMD_NATIVE; ++i) u.n[i] = SIMD_SQRT(u.n[i]);
    return u.v;
#else
    int q;
    for (q = 0; q < SIMD_W; ++q) x[q] = sqrt(x[q]);
    return x;
#endif
}

/* operations without a vector form: lane by lane with libm */
#define LANEWISE1(r, fn, a) do { int q_; for (q_ = 0; q_ < SIMD_W; ++q_) (r)[q_] = fn((a)[q_]); } while (0)
#define LANEWISE2(r, fn, a, b) \
    do { int q_; for (q_ = 0; q_ < SIMD_W; ++q_) (r)[q_] = fn((a)[q_], (b)[q_]); } while (0)

#endif /* SIMD_LANES_H */
