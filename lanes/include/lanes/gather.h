// gather.h: index conversion and gathers, for code written over the lane type F.
//
// Texel indices are computed in float, made safe (clamped, NaN -> 0) and converted
// with to_index() to IntOf<F> (lanes.h); every texel read then goes through
// gather(), a plain load for scalars and a hardware gather for batches (xsimd 8.1
// emulates gathers element by element): _mm256_i32gather for 8 lanes,
// _mm512_i32gather for 16. The shortcuts of 8 lanes (gather_pair's 64-bit gathers,
// window_pairs' row loads, byte_of's byte shuffle) give the same values as the plain
// gathers and shifts that other widths take.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "lanes/lanes.h"

namespace lanes {

/// Float -> int by truncation; x must already be finite and in int range.
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline int32_t to_index(T x) {
  return static_cast<int32_t>(x);
}
template <class A>
inline xsimd::batch<int32_t, A> to_index(const xsimd::batch<float, A>& x) {
  return xsimd::to_int(x);
}

/// Int -> F.
template <class F>
inline F to_f(int32_t i) {
  return F(i);
}
template <class F, class A>
inline F to_f(const xsimd::batch<int32_t, A>& i) {
  return xsimd::to_float(i);
}

/// NaN-safe clamp to [0, hi]: max() first returns 0 for NaN (x86 max/min return the
/// second operand when one is NaN, and the scalar max is written the same way).
template <class F>
inline F clamp_index(F x, F hi) {
  return lanes::min(lanes::max(x, F(0)), hi);
}

/// Read p[i] per lane.
inline int32_t gather(const int32_t* p, int32_t i) { return p[i]; }
inline float gather(const float* p, int32_t i) { return p[i]; }
template <class A>
inline xsimd::batch<int32_t, A> gather(const int32_t* p, const xsimd::batch<int32_t, A>& i) {
#if defined(__AVX2__)
  if constexpr (xsimd::batch<int32_t, A>::size == 8) return _mm256_i32gather_epi32(p, i, 4);
#endif
#if defined(__AVX512F__)
  if constexpr (xsimd::batch<int32_t, A>::size == 16) return _mm512_i32gather_epi32(i, p, 4);
#endif
  return xsimd::batch<int32_t, A>::gather(p, i);
}
template <class A>
inline xsimd::batch<float, A> gather(const float* p, const xsimd::batch<int32_t, A>& i) {
#if defined(__AVX2__)
  if constexpr (xsimd::batch<int32_t, A>::size == 8) return _mm256_i32gather_ps(p, i, 4);
#endif
#if defined(__AVX512F__)
  if constexpr (xsimd::batch<int32_t, A>::size == 16) return _mm512_i32gather_ps(i, p, 4);
#endif
  return xsimd::batch<float, A>::gather(p, i);
}
/// Read p[i] and p[i + 1] per lane (a horizontal texel pair). Batches use two
/// 64-bit gathers of four lanes each instead of two 32-bit gathers of eight.
inline void gather_pair(const int32_t* p, int32_t i, int32_t& q0, int32_t& q1) {
  q0 = p[i];
  q1 = p[i + 1];
}
template <class A>
inline void gather_pair(const int32_t* p, const xsimd::batch<int32_t, A>& i, xsimd::batch<int32_t, A>& q0,
                        xsimd::batch<int32_t, A>& q1) {
#if defined(__AVX2__)
  if constexpr (xsimd::batch<int32_t, A>::size == 8) {
    const __m256i idx = i;
    const auto* base = reinterpret_cast<const long long*>(p);
    const __m256 a = _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_castsi256_si128(idx), 4));
    const __m256 b = _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_extracti128_si256(idx, 1), 4));
    // a = p[i0] p[i0+1] p[i1] p[i1+1] ..., b likewise for lanes 4..7; even elements
    // are the first texels (in lane order 0 1 4 5 2 3 6 7), odd ones the second.
    const __m256 e = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
    const __m256 o = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
    q0 = _mm256_castpd_si256(_mm256_permute4x64_pd(_mm256_castps_pd(e), 0xD8));
    q1 = _mm256_castpd_si256(_mm256_permute4x64_pd(_mm256_castps_pd(o), 0xD8));
    return;
  }
#endif
  q0 = gather(p, i);
  q1 = gather(p, i + 1);
}

/// The bilinear footprints of a packet from one window of rows instead of gathers:
/// per lane the pairs q00 = p[y0 * stride + x0], q10 (x0 + 1) and q01, q11 (row
/// y0 + 1), when the packet's x0 span at most 7 texels and its y0 at most 3 rows
/// (magnified or near 1:1 lookups, the common case of a coherent packet): up to four
/// row loads of 8 texels and in-register permutes. Returns false (nothing written)
/// when the footprint is wider; the caller gathers then. p must be readable 8 texels
/// from the first texel of each row read, and lie 16 texels beyond it still inside
/// the buffer (a prefetch). Scalars and other lane counts always return false.
inline bool window_pairs(const int32_t*, int32_t, int32_t, int32_t, int32_t&, int32_t&, int32_t&, int32_t&) {
  return false;
}
template <class A>
inline bool window_pairs(const int32_t* p, int32_t stride, const xsimd::batch<int32_t, A>& x0,
                         const xsimd::batch<int32_t, A>& y0, xsimd::batch<int32_t, A>& q00,
                         xsimd::batch<int32_t, A>& q10, xsimd::batch<int32_t, A>& q01, xsimd::batch<int32_t, A>& q11) {
#if defined(__AVX2__)
  if constexpr (xsimd::batch<int32_t, A>::size == 8) {
    // min / max over the lanes, in every lane
    const auto all = [](__m256i v, auto op) {
      v = op(v, _mm256_permute2x128_si256(v, v, 1));
      v = op(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
      return op(v, _mm256_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
    };
    const auto mn = [](__m256i a, __m256i b) { return _mm256_min_epi32(a, b); };
    const auto mx = [](__m256i a, __m256i b) { return _mm256_max_epi32(a, b); };
    const __m256i xs = x0, ys = y0;
    const __m256i xmin = all(xs, mn), ymin = all(ys, mn);
    const int span_x = _mm256_cvtsi256_si32(all(xs, mx)) - _mm256_cvtsi256_si32(xmin);
    const int span_y = _mm256_cvtsi256_si32(all(ys, mx)) - _mm256_cvtsi256_si32(ymin);
    if (span_x > 6 || span_y > 2) return false;
    const __m256i i0 = _mm256_sub_epi32(xs, xmin), i1 = _mm256_add_epi32(i0, _mm256_set1_epi32(1));
    const __m256i dy = _mm256_sub_epi32(ys, ymin);
    const int32_t* row = p + ptrdiff_t(_mm256_cvtsi256_si32(ymin)) * stride + _mm256_cvtsi256_si32(xmin);
    // 16 texels (64 bytes) on in each row: the cache line the packets to the right
    // read next (the loads below would otherwise stall on it, rows being a face's
    // width apart)
    for (int k = 0; k <= span_y + 1; ++k)
      _mm_prefetch(reinterpret_cast<const char*>(row + ptrdiff_t(k) * stride + 16), _MM_HINT_T0);
    // row 0 feeds the upper pair only, row span_y + 1 the lower pair only
    __m256i r = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row));
    __m256i a00 = _mm256_permutevar8x32_epi32(r, i0), a10 = _mm256_permutevar8x32_epi32(r, i1);
    __m256i a01 = a00, a11 = a10;  // overwritten: every lane has dy + 1 >= 1
    for (int k = 1; k <= span_y + 1; ++k) {
      r = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + ptrdiff_t(k) * stride));
      const __m256i b0 = _mm256_permutevar8x32_epi32(r, i0), b1 = _mm256_permutevar8x32_epi32(r, i1);
      const __m256i lower = _mm256_cmpeq_epi32(dy, _mm256_set1_epi32(k - 1));
      a01 = _mm256_blendv_epi8(a01, b0, lower);
      a11 = _mm256_blendv_epi8(a11, b1, lower);
      if (k <= span_y) {
        const __m256i upper = _mm256_cmpeq_epi32(dy, _mm256_set1_epi32(k));
        a00 = _mm256_blendv_epi8(a00, b0, upper);
        a10 = _mm256_blendv_epi8(a10, b1, upper);
      }
    }
    q00 = a00, q10 = a10, q01 = a01, q11 = a11;
    return true;
  }
#endif
  (void)p, (void)stride, (void)x0, (void)y0, (void)q00, (void)q10, (void)q01, (void)q11;
  return false;
}

/// Read p[i] per lane as F.
template <class F>
inline F gather_f(const float* p, int32_t i) {
  return F(p[i]);
}
template <class F, class A>
inline F gather_f(const float* p, const xsimd::batch<int32_t, A>& i) {
  return gather(p, i);
}

/// Byte k (0 = lowest) of each lane of x, as F in 0..255.
template <class F, int K>
inline F byte_of(int32_t x) {
  return F((static_cast<uint32_t>(x) >> (8 * K)) & 0xFFu);
}
template <class F, int K, class A>
inline F byte_of(const xsimd::batch<int32_t, A>& x) {
#if defined(__AVX2__)
  if constexpr (xsimd::batch<int32_t, A>::size == 8) {
    // one byte shuffle (byte K of each lane to its low byte, zeros above) per channel
    constexpr char z = char(0x80), k = char(K);
    const __m256i pick =
        _mm256_setr_epi8(k, z, z, z, char(4 + K), z, z, z, char(8 + K), z, z, z, char(12 + K), z, z, z, k, z, z, z,
                         char(4 + K), z, z, z, char(8 + K), z, z, z, char(12 + K), z, z, z);
    return _mm256_cvtepi32_ps(_mm256_shuffle_epi8(x, pick));
  }
#endif
  if constexpr (K == 0)
    return xsimd::to_float(x & xsimd::batch<int32_t, A>(0xFF));
  else
    return xsimd::to_float((x >> (8 * K)) & xsimd::batch<int32_t, A>(0xFF));
}

}  // namespace lanes
