// doubles.h: kLanes doubles, one per lane of a packet.
//
// The exact interpolation path (raster/packet.h) evaluates the integer edge functions
// of a triangle per lane, which need more than float's 24 bits. LaneDoubles holds only
// what that needs: exact products and sums of integers below 2^53 (one fused multiply-
// add per term) and the rounding of each lane to the nearest float. Every width gives
// the same values (the operations are exact or correctly rounded), so the 8- and
// 16-lane builds render the same bytes: two AVX2 or AVX-512 double registers where the
// build has them, a plain array otherwise.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "lanes/lanes.h"

namespace lanes {

struct LaneDoubles {
#if defined(__AVX512F__) && RASTER_LANES == 16
  __m512d lo, hi;  // lanes 0-7, 8-15
#elif defined(__AVX2__) && RASTER_LANES == 8
  __m256d lo, hi;  // lanes 0-3, 4-7
#else
  double d[kLanes];
#endif

  static LaneDoubles broadcast(double x) {
    LaneDoubles r;
#if defined(__AVX512F__) && RASTER_LANES == 16
    r.lo = r.hi = _mm512_set1_pd(x);
#elif defined(__AVX2__) && RASTER_LANES == 8
    r.lo = r.hi = _mm256_set1_pd(x);
#else
    for (double& v : r.d) v = x;
#endif
    return r;
  }
  /// The lanes of f, exactly.
  static LaneDoubles from(const vfloat& f) {
    LaneDoubles r;
#if defined(__AVX512F__) && RASTER_LANES == 16
    const __m512 v = f;
    r.lo = _mm512_cvtps_pd(_mm512_castps512_ps256(v));
    r.hi = _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
#elif defined(__AVX2__) && RASTER_LANES == 8
    r.lo = _mm256_cvtps_pd(_mm256_castps256_ps128(f));
    r.hi = _mm256_cvtps_pd(_mm256_extractf128_ps(f, 1));
#else
    alignas(64) float a[kLanes];
    f.store_aligned(a);
    for (int l = 0; l < kLanes; ++l) r.d[l] = a[l];
#endif
    return r;
  }
  /// Lane l: the double stored (memcpy) at p + off[l] floats.
  static LaneDoubles gather(const float* p, const vint& off) {
    LaneDoubles r;
#if defined(__AVX512F__) && RASTER_LANES == 16
    const double* b = reinterpret_cast<const double*>(p);  // gathers read 8 bytes at b + 4 off, any alignment
    const __m512i o = off;
    r.lo = _mm512_i32gather_pd(_mm512_castsi512_si256(o), b, 4);
    r.hi = _mm512_i32gather_pd(_mm512_extracti64x4_epi64(o, 1), b, 4);
#elif defined(__AVX2__) && RASTER_LANES == 8
    const double* b = reinterpret_cast<const double*>(p);
    // (the masked form: GCC 12 warns that the unmasked one's undefined source is uninitialized)
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    r.lo = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), b, _mm256_castsi256_si128(off), all, 4);
    r.hi = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), b, _mm256_extracti128_si256(off, 1), all, 4);
#else
    alignas(64) int32_t o[kLanes];
    off.store_aligned(o);
    for (int l = 0; l < kLanes; ++l) std::memcpy(&r.d[l], p + o[l], sizeof(double));
#endif
    return r;
  }
  /// a * b + c per lane, rounded once (exact where the result is an integer below 2^53).
  friend LaneDoubles fma(const LaneDoubles& a, const LaneDoubles& b, const LaneDoubles& c) {
    LaneDoubles r;
#if defined(__AVX512F__) && RASTER_LANES == 16
    r.lo = _mm512_fmadd_pd(a.lo, b.lo, c.lo);
    r.hi = _mm512_fmadd_pd(a.hi, b.hi, c.hi);
#elif defined(__AVX2__) && RASTER_LANES == 8
    r.lo = _mm256_fmadd_pd(a.lo, b.lo, c.lo);
    r.hi = _mm256_fmadd_pd(a.hi, b.hi, c.hi);
#else
    for (int l = 0; l < kLanes; ++l) r.d[l] = std::fma(a.d[l], b.d[l], c.d[l]);
#endif
    return r;
  }
  /// Each lane rounded to the nearest float.
  vfloat to_float() const {
#if defined(__AVX512F__) && RASTER_LANES == 16
    const __m256 l = _mm512_cvtpd_ps(lo), h = _mm512_cvtpd_ps(hi);
    return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(l)), _mm256_castps_pd(h), 1));
#elif defined(__AVX2__) && RASTER_LANES == 8
    return _mm256_set_m128(_mm256_cvtpd_ps(hi), _mm256_cvtpd_ps(lo));
#else
    alignas(64) float a[kLanes];
    for (int l = 0; l < kLanes; ++l) a[l] = float(d[l]);
    return vfloat::load_aligned(a);
#endif
  }
};

}  // namespace lanes
