// simd.h: the packet types of the pipeline (one xsimd architecture, set by CMake).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <xsimd/xsimd.hpp>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

// RASTER_SIMD_FMA3_AVX2 spells RASTER_SIMD_ARCH=xsimd::fma3<xsimd::avx2> without the
// '<' '>' that pkg-config escapes in Cflags (shaderlab-raster.pc).
#if !defined(RASTER_SIMD_ARCH) && defined(RASTER_SIMD_FMA3_AVX2)
#define RASTER_SIMD_ARCH xsimd::fma3<xsimd::avx2>
#endif
#ifndef RASTER_SIMD_ARCH
#error "RASTER_SIMD_ARCH must name the xsimd architecture (set by CMake or pkg-config)"
#endif

namespace raster {

using SimdArch = RASTER_SIMD_ARCH;
using vfloat = xsimd::batch<float, SimdArch>;
using vint = xsimd::batch<int32_t, SimdArch>;
using vuint = xsimd::batch<uint32_t, SimdArch>;
using vmask = vfloat::batch_bool_type;
using vimask = vint::batch_bool_type;
inline constexpr int kLanes = static_cast<int>(vfloat::size);

/// p[i] per lane. xsimd 8.1 emulates gathers element by element; use the AVX2
/// instruction where there is one.
inline vfloat gather(const float* p, const vint& i) {
#if defined(__AVX2__)
  if constexpr (kLanes == 8) return _mm256_i32gather_ps(p, i, 4);
#endif
  return vfloat::gather(p, i);
}

/// kLanes doubles, one per lane of a packet: the exact integer edge functions of
/// the interpolation (packet.h), which need more than float's 24 bits. Only what
/// that needs: exact products and sums of integers below 2^53, and the rounding to
/// float (to nearest, so every instruction set gives the same floats).
struct LaneDoubles {
#if defined(__AVX2__)
  __m256d lo, hi;  // lanes 0-3, 4-7
#else
  double d[kLanes];
#endif

  static LaneDoubles broadcast(double x) {
    LaneDoubles r;
#if defined(__AVX2__)
    r.lo = r.hi = _mm256_set1_pd(x);
#else
    for (double& v : r.d) v = x;
#endif
    return r;
  }
  /// The lanes of f, exactly.
  static LaneDoubles from(const vfloat& f) {
    LaneDoubles r;
#if defined(__AVX2__)
    if constexpr (kLanes == 8) {
      r.lo = _mm256_cvtps_pd(_mm256_castps256_ps128(f));
      r.hi = _mm256_cvtps_pd(_mm256_extractf128_ps(f, 1));
      return r;
    }
#endif
    alignas(64) float a[kLanes];
    f.store_aligned(a);
    r.set(a);
    return r;
  }
  /// Lane l: the double stored (memcpy) at p + off[l] floats.
  static LaneDoubles gather(const float* p, const vint& off) {
    LaneDoubles r;
#if defined(__AVX2__)
    if constexpr (kLanes == 8) {
      const double* b = reinterpret_cast<const double*>(p);  // gathers read 8 bytes at b + 4 off, any alignment
      // (the masked form: GCC 12 warns that the unmasked one's undefined source is uninitialized)
      const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
      r.lo = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), b, _mm256_castsi256_si128(off), all, 4);
      r.hi = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), b, _mm256_extracti128_si256(off, 1), all, 4);
      return r;
    }
#endif
    alignas(64) int32_t o[kLanes];
    off.store_aligned(o);
    double a[kLanes];
    for (int l = 0; l < kLanes; ++l) std::memcpy(&a[l], p + o[l], sizeof(double));
    r.set(a);
    return r;
  }
  /// a * b + c per lane, rounded once (exact where the result is an integer below 2^53).
  friend LaneDoubles fma(const LaneDoubles& a, const LaneDoubles& b, const LaneDoubles& c) {
    LaneDoubles r;
#if defined(__AVX2__)
    r.lo = _mm256_fmadd_pd(a.lo, b.lo, c.lo);
    r.hi = _mm256_fmadd_pd(a.hi, b.hi, c.hi);
#else
    for (int l = 0; l < kLanes; ++l) r.d[l] = std::fma(a.d[l], b.d[l], c.d[l]);
#endif
    return r;
  }
  /// Each lane rounded to the nearest float.
  vfloat to_float() const {
#if defined(__AVX2__)
    if constexpr (kLanes == 8) return _mm256_set_m128(_mm256_cvtpd_ps(hi), _mm256_cvtpd_ps(lo));
#endif
    alignas(64) float a[kLanes];
    double v[kLanes];
    get(v);
    for (int l = 0; l < kLanes; ++l) a[l] = float(v[l]);
    return vfloat::load_aligned(a);
  }

 private:
  void set(const double* v) {
#if defined(__AVX2__)
    lo = _mm256_loadu_pd(v), hi = _mm256_loadu_pd(v + 4);
#else
    for (int l = 0; l < kLanes; ++l) d[l] = v[l];
#endif
  }
  void set(const float* v) {
    double a[kLanes];
    for (int l = 0; l < kLanes; ++l) a[l] = v[l];
    set(a);
  }
  void get(double* v) const {
#if defined(__AVX2__)
    _mm256_storeu_pd(v, lo), _mm256_storeu_pd(v + 4, hi);
#else
    for (int l = 0; l < kLanes; ++l) v[l] = d[l];
#endif
  }
};

}  // namespace raster
