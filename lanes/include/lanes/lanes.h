// lanes.h: the one lane vocabulary of the project, templated on the width.
//
// Every hot function (raster's packets, textures' samplers, shading's shaders,
// metrics' per-pixel maths) is a template over a lane type F:
//   F = float, double   the scalar instance (width 1): the reference, used by unit
//                       tests and the reference renderer;
//   F = Float<N>        an xsimd batch of N floats, N = 8 (AVX2 + FMA) or 16 (AVX-512).
// The build renders with one width, kLanes (RASTER_LANES, set by CMake: 8 by default,
// 16 where the compiler targets AVX-512), whose types are vfloat, vint, vuint, vmask,
// vimask; other widths can be instantiated next to it (tests compare 16 lanes with 8).
// Mask<F> is bool for scalars and the batch's batch_bool for vectors, IntOf<F> the
// matching integer lanes. The free functions below (select, any, sqrt, ...) have one
// overload per kind, so a function body written once compiles for every width.
// Vec3<F>/Vec2<F> are the small vector types of shaders (GLM cannot hold a batch).
//
// Same bytes at every width: each per-lane operation computes the same IEEE result
// at 8 and 16 lanes. xsimd 8.1 has no fused multiply-add kernel for AVX-512 (its
// generic one is x * y + z, two roundings unless the compiler contracts it), so the
// fused ones are declared below before xsimd's API is read (its math functions,
// exp, log, pow, call them too); its AVX-512 rsqrt and int -> float bitwise_cast do
// not compile and are not used (rsqrt_fast, bitwise_cast here). The compiler's own
// FMA contraction (GCC's default) is the one thing left to the code: in a * b + c * d
// it may fuse either product, and which one can differ between the instances of one
// function at two widths; write lanes::fma there (shading/bump.h's half vector;
// tests/shading_lanes_test.cpp compares every program at 16 lanes with 8).
//
// Packet layout (set by raster/, relied on by the quad derivatives): a packet of N
// lanes is N / 4 2x2 quads; lane 4*q + (2*dy + dx) is pixel (dx, dy) of quad q
// (raster/framebuffer.h places the quads: 4x2 pixels for 8 lanes, 4x4 for 16).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#ifndef RASTER_LANES
#define RASTER_LANES 8
#endif

#if defined(__AVX512F__)
// The fused multiply-adds of AVX-512 floats, declared where xsimd's API (read last,
// by xsimd.hpp) finds them: xsimd.hpp's own prelude, then the batch types, then these.
#if defined(XSIMD_HPP)
#error "lanes/lanes.h must be included before xsimd/xsimd.hpp (it adds xsimd's AVX-512 FMA kernels)"
#endif
#ifndef XSIMD_NO_DISCARD
#define XSIMD_NO_DISCARD __attribute__((warn_unused_result))
#endif
#include <xsimd/arch/xsimd_scalar.hpp>
#include <xsimd/config/xsimd_config.hpp>
#include <xsimd/memory/xsimd_aligned_allocator.hpp>
#include <xsimd/types/xsimd_batch.hpp>
namespace xsimd::kernel {
template <class A>
inline batch<float, A> fma(batch<float, A> const& x, batch<float, A> const& y, batch<float, A> const& z,
                           requires_arch<avx512f>) noexcept {
  return _mm512_fmadd_ps(x, y, z);
}
template <class A>
inline batch<float, A> fms(batch<float, A> const& x, batch<float, A> const& y, batch<float, A> const& z,
                           requires_arch<avx512f>) noexcept {
  return _mm512_fmsub_ps(x, y, z);
}
template <class A>
inline batch<float, A> fnma(batch<float, A> const& x, batch<float, A> const& y, batch<float, A> const& z,
                            requires_arch<avx512f>) noexcept {
  return _mm512_fnmadd_ps(x, y, z);
}
template <class A>
inline batch<float, A> fnms(batch<float, A> const& x, batch<float, A> const& y, batch<float, A> const& z,
                            requires_arch<avx512f>) noexcept {
  return _mm512_fnmsub_ps(x, y, z);
}
}  // namespace xsimd::kernel
#endif
#include <xsimd/xsimd.hpp>

namespace lanes {

/// The xsimd architecture of N float lanes.
template <int N>
struct ArchOf;
#if defined(__AVX2__) && defined(__FMA__)
template <>
struct ArchOf<8> {
  using type = xsimd::fma3<xsimd::avx2>;
  static constexpr const char* name = "xsimd::fma3<xsimd::avx2>";
};
#endif
#if defined(__AVX512F__) && defined(__AVX512BW__)
template <>
struct ArchOf<16> {
  using type = xsimd::avx512bw;
  static constexpr const char* name = "xsimd::avx512bw";
};
#endif
template <int N>
using Arch = typename ArchOf<N>::type;

template <int N>
struct FloatOfT {
  using type = xsimd::batch<float, Arch<N>>;
};
template <>
struct FloatOfT<1> {
  using type = float;
};
/// N float lanes: float for N = 1, else an xsimd batch.
template <int N>
using Float = typename FloatOfT<N>::type;
template <int N>
using Int = xsimd::batch<int32_t, Arch<N>>;
template <int N>
using UInt = xsimd::batch<uint32_t, Arch<N>>;

template <class F>
struct MaskOf {
  using type = bool;
};
template <class T, class A>
struct MaskOf<xsimd::batch<T, A>> {
  using type = typename xsimd::batch<T, A>::batch_bool_type;
};
/// The mask of F: bool for scalars, the batch's batch_bool for batches.
template <class F>
using Mask = typename MaskOf<F>::type;

template <class F>
struct IntOfT {
  using type = int32_t;
};
template <class A>
struct IntOfT<xsimd::batch<float, A>> {
  using type = xsimd::batch<int32_t, A>;
};
/// The integer lane type of F: int32_t for scalars (float, double), int32 batches.
template <class F>
using IntOf = typename IntOfT<F>::type;

template <class F>
inline constexpr bool kIsScalar = std::is_floating_point_v<F>;

/// The width the build renders with (RASTER_LANES) and its types.
inline constexpr int kLanes = RASTER_LANES;
static_assert(kLanes == 8 || kLanes == 16, "RASTER_LANES must be 8 or 16");
using vfloat = Float<kLanes>;
using vint = Int<kLanes>;
using vuint = UInt<kLanes>;
using vmask = Mask<vfloat>;
using vimask = Mask<vint>;

/// The bits of x as To (xsimd::bitwise_cast, whose AVX-512 int -> float overload is
/// ambiguous in xsimd 8.1).
template <class To, class From>
inline To bitwise_cast(const From& x) {
#if defined(__AVX512F__)
  if constexpr (To::size == 16 && std::is_same_v<typename To::value_type, float> &&
                std::is_integral_v<typename From::value_type>)
    return _mm512_castsi512_ps(x);
  else
#endif
    return xsimd::bitwise_cast<To>(x);
}

// ---- scalar overloads (float and double) -------------------------------------
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T select(bool m, T a, T b) {
  return m ? a : b;
}
inline bool any(bool m) { return m; }
inline bool all(bool m) { return m; }
inline bool none(bool m) { return !m; }
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T sqrt(T x) {
  return std::sqrt(x);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T rsqrt(T x) {
  return T(1) / std::sqrt(x);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T min(T a, T b) {
  return a < b ? a : b;
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T max(T a, T b) {
  return a > b ? a : b;
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T abs(T x) {
  return std::fabs(x);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T floor(T x) {
  return std::floor(x);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T fma(T a, T b, T c) {
  return std::fma(a, b, c);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T pow(T a, T b) {
  return std::pow(a, b);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T pow_non_negative(T a, T b) {
  return std::pow(a, b);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T cbrt(T a) {
  return std::cbrt(a);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T exp2(T a) {
  return std::exp2(a);
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T log2(T a) {
  return std::log2(a);
}

// ---- vector overloads (forward to xsimd) -------------------------------------
template <class T, class A>
inline xsimd::batch<T, A> select(const typename xsimd::batch<T, A>::batch_bool_type& m, const xsimd::batch<T, A>& a,
                                 const xsimd::batch<T, A>& b) {
  return xsimd::select(m, a, b);
}
template <class T, class A>
inline bool any(const xsimd::batch_bool<T, A>& m) {
  return xsimd::any(m);
}
template <class T, class A>
inline bool all(const xsimd::batch_bool<T, A>& m) {
  return xsimd::all(m);
}
template <class T, class A>
inline bool none(const xsimd::batch_bool<T, A>& m) {
  return xsimd::none(m);
}
template <class T, class A>
inline xsimd::batch<T, A> sqrt(const xsimd::batch<T, A>& x) {
  return xsimd::sqrt(x);
}
// Exact 1/sqrt (a division): the fast estimate is a separate, opt-in function.
template <class T, class A>
inline xsimd::batch<T, A> rsqrt(const xsimd::batch<T, A>& x) {
  return T(1) / xsimd::sqrt(x);
}
template <class T, class A>
inline xsimd::batch<T, A> min(const xsimd::batch<T, A>& a, const xsimd::batch<T, A>& b) {
  return xsimd::min(a, b);
}
template <class T, class A>
inline xsimd::batch<T, A> max(const xsimd::batch<T, A>& a, const xsimd::batch<T, A>& b) {
  return xsimd::max(a, b);
}
template <class T, class A>
inline xsimd::batch<T, A> abs(const xsimd::batch<T, A>& x) {
  return xsimd::abs(x);
}
template <class T, class A>
inline xsimd::batch<T, A> floor(const xsimd::batch<T, A>& x) {
  return xsimd::floor(x);
}
template <class T, class A>
inline xsimd::batch<T, A> fma(const xsimd::batch<T, A>& a, const xsimd::batch<T, A>& b, const xsimd::batch<T, A>& c) {
  return xsimd::fma(a, b, c);
}
template <class T, class A>
inline xsimd::batch<T, A> pow(const xsimd::batch<T, A>& a, const xsimd::batch<T, A>& b) {
  return xsimd::pow(a, b);
}
/// pow for bases a >= 0 (NaN for negative ones): xsimd::pow's own exp(b log(a)) and
/// its 0 for a = 0, without its handling of negative bases, so the same values on
/// that domain. Scalars: std::pow.
template <class T, class A>
inline xsimd::batch<T, A> pow_non_negative(const xsimd::batch<T, A>& a, const xsimd::batch<T, A>& b) {
  using B = xsimd::batch<T, A>;
  return xsimd::select(a == B(0), B(0), xsimd::exp(b * xsimd::log(a)));
}
template <class T, class A>
inline xsimd::batch<T, A> cbrt(const xsimd::batch<T, A>& a) {
  return xsimd::cbrt(a);
}
template <class T, class A>
inline xsimd::batch<T, A> exp2(const xsimd::batch<T, A>& a) {
  return xsimd::exp2(a);
}
template <class T, class A>
inline xsimd::batch<T, A> log2(const xsimd::batch<T, A>& a) {
  return xsimd::log2(a);
}

// ---- fast approximations (opt-in quality knobs: --fast-rsqrt, --fast-log2) ----
// Their errors are measured in tests/textures_sampler_test.cpp (FastApproximations).
// Double instances (the reference renderer) always take the exact functions.

/// 1/sqrt(x): the hardware estimate (12 bits) refined by one Newton step,
/// y (1.5 - 0.5 x y^2); relative error < 5e-7 for normal positive x (measured 1.8e-7).
/// 0 gives +inf (the estimate's) and NaN after the step, like the exact 1/sqrt(0)
/// times 0 in normalize. Scalar instances return the exact value.
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
inline T rsqrt_fast(T x) {
  return T(1) / std::sqrt(x);
}
/// The estimate is AVX's 12-bit _mm256_rsqrt_ps at every width (AVX-512 has only
/// the 14-bit rsqrt14, other values): 16 lanes take it on each half.
template <class A>
inline xsimd::batch<float, A> rsqrt_fast(const xsimd::batch<float, A>& x) {
  using B = xsimd::batch<float, A>;
  B y;
#if defined(__AVX512F__)
  if constexpr (B::size == 16) {
    const __m512 v = x;
    const __m256 lo = _mm256_rsqrt_ps(_mm512_castps512_ps256(v));
    const __m256 hi = _mm256_rsqrt_ps(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
    y = _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castps_pd(_mm512_castps256_ps512(lo)), _mm256_castps_pd(hi), 1));
  } else
#endif
    y = xsimd::rsqrt(x);
  return y * xsimd::fnma(B(0.5f) * x, y * y, B(1.5f));
}

namespace detail {
// log2(1 + t) on [0, 1] as t (c1 + t (c2 + t (c3 + t c4))), fitted (weighted least
// squares, p(1) = 1 so it is continuous across powers of two): max error 1.2e-4.
inline constexpr float kLog2C1 = 1.43872525f, kLog2C2 = -0.67778152f, kLog2C3 = 0.32118536f, kLog2C4 = -0.08212908f;
}  // namespace detail
/// log2(x) from the exponent bits and a degree-4 polynomial of the mantissa: absolute
/// error < 1.5e-4 for normal positive x (a mip LOD off by < 1e-4). 0 and denormals
/// give about -127, +inf gives 128, negative x and NaN garbage (LOD callers clamp).
/// Double instances return std::log2.
inline float log2_fast(float x) {
  uint32_t b;
  std::memcpy(&b, &x, 4);
  const float e = float(int32_t(b >> 23 & 0xFFu) - 127);
  const uint32_t mb = (b & 0x7FFFFFu) | 0x3F800000u;
  float m;
  std::memcpy(&m, &mb, 4);
  const float t = m - 1.f;
  using namespace detail;
  return std::fma(t, std::fma(t, std::fma(t, std::fma(t, kLog2C4, kLog2C3), kLog2C2), kLog2C1), e);
}
inline double log2_fast(double x) { return std::log2(x); }
template <class A>
inline xsimd::batch<float, A> log2_fast(const xsimd::batch<float, A>& x) {
  using Fb = xsimd::batch<float, A>;
  using Ib = xsimd::batch<int32_t, A>;
  const Ib b = xsimd::bitwise_cast<Ib>(x);
  const Fb e = xsimd::to_float(((b >> 23) & Ib(0xFF)) - Ib(127));
  const Fb m = lanes::bitwise_cast<Fb>((b & Ib(0x7FFFFF)) | Ib(0x3F800000));
  const Fb t = m - Fb(1.f);
  using namespace detail;
  const Fb p = xsimd::fma(t, xsimd::fma(t, xsimd::fma(t, Fb(kLog2C4), Fb(kLog2C3)), Fb(kLog2C2)), Fb(kLog2C1));
  return xsimd::fma(t, p, e);
}

template <class F>
inline F clamp(F x, F lo, F hi) {
  return lanes::min(lanes::max(x, lo), hi);
}
template <class F>
inline F mix(F a, F b, F t) {
  return a + (b - a) * t;
}

// ---- quad derivatives (GLSL's dFdx/dFdy over the packet's 2x2 quads) ----------
// Differences between the pixels of each 2x2 quad, as GLSL defines them (GLSL 4.50,
// section 8.14.1), in pixels of the image: x rightwards, y downwards (image rows;
// callers wanting GL's y-up sign negate the y ones). Quad pixel (dx, dy) is lane
// 4*q + 2*dy + dx:
//   fine   dFdxFine:   v(1, dy) - v(0, dy)   (per row)
//          dFdyFine:   v(dx, 1) - v(dx, 0)   (per column)
//   coarse dFdxCoarse: v(1, 0) - v(0, 0)     (one value per quad, from its upper-left
//          dFdyCoarse: v(0, 1) - v(0, 0)      pixel, as Mesa's llvmpipe takes them)
// The uncovered lanes of a packet are helper lanes interpolated from the same
// primitive (raster/packet.h), so every difference is taken within one primitive's
// values. These need a packet: scalar code (F = float, double) has no neighbours and
// differentiates a computed value with dependent_derivatives() below.
namespace detail {
template <int kXor, int kAnd>
struct QuadLane {  // lane i ^ kXor (fine) or lane (i & ~3) | kAnd (coarse)
  static constexpr uint32_t get(uint32_t i, uint32_t) { return kXor >= 0 ? i ^ uint32_t(kXor) : (i & ~3u) | kAnd; }
};
template <int kXor, int kAnd, class A>
inline xsimd::batch<float, A> quad_lane(const xsimd::batch<float, A>& v) {
  return xsimd::swizzle(v, xsimd::make_batch_constant<xsimd::batch<uint32_t, A>, QuadLane<kXor, kAnd>>());
}
/// +1 in the lanes whose bit `bit` of the quad index is 0, -1 where it is 1.
template <int kBit, class A>
inline const xsimd::batch<float, A>& quad_sign() {
  using B = xsimd::batch<float, A>;
  static_assert(B::size % 4 == 0, "quad derivatives need whole 2x2 quads per packet");
  static const B sign = [] {
    alignas(64) float s[B::size];
    for (int i = 0; i < int(B::size); ++i) s[i] = (i & kBit) ? -1.f : 1.f;
    return B::load_aligned(s);
  }();
  return sign;
}
}  // namespace detail
template <class A>
inline xsimd::batch<float, A> quad_dfdx_fine(const xsimd::batch<float, A>& v) {
  return (detail::quad_lane<1, 0>(v) - v) * detail::quad_sign<1, A>();
}
template <class A>
inline xsimd::batch<float, A> quad_dfdy_fine(const xsimd::batch<float, A>& v) {
  return (detail::quad_lane<2, 0>(v) - v) * detail::quad_sign<2, A>();
}
template <class A>
inline xsimd::batch<float, A> quad_dfdx_coarse(const xsimd::batch<float, A>& v) {
  return detail::quad_lane<-1, 1>(v) - detail::quad_lane<-1, 0>(v);
}
template <class A>
inline xsimd::batch<float, A> quad_dfdy_coarse(const xsimd::batch<float, A>& v) {
  return detail::quad_lane<-1, 2>(v) - detail::quad_lane<-1, 0>(v);
}

// ---- small vectors over a lane type -------------------------------------------
template <class F>
struct Vec2 {
  F x, y;
};
template <class F>
struct Vec3 {
  F x, y, z;
  Vec3() = default;
  Vec3(F x_, F y_, F z_) : x(x_), y(y_), z(z_) {}
  template <class S, std::enable_if_t<std::is_arithmetic_v<S> && !std::is_same_v<S, F>, int> = 0>
  Vec3(S x_, S y_, S z_) : x(F(x_)), y(F(y_)), z(F(z_)) {}
};
template <class F>
inline Vec3<F> operator+(const Vec3<F>& a, const Vec3<F>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class F>
inline Vec3<F> operator-(const Vec3<F>& a, const Vec3<F>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class F>
inline Vec3<F> operator*(const Vec3<F>& a, F s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class F>
inline Vec3<F> operator*(F s, const Vec3<F>& a) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class F>
inline Vec3<F> operator*(const Vec3<F>& a, const Vec3<F>& b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <class F>
inline F dot(const Vec3<F>& a, const Vec3<F>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class F>
inline Vec3<F> cross(const Vec3<F>& a, const Vec3<F>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// GLSL normalize; a zero vector gives NaN as in GLSL (callers that can see one guard it).
template <class F>
inline Vec3<F> normalize(const Vec3<F>& a) {
  return a * lanes::rsqrt(lanes::dot(a, a));
}
/// normalize with rsqrt_fast (--fast-rsqrt), or the exact one when fast is false.
template <class F>
inline Vec3<F> normalize(const Vec3<F>& a, bool fast) {
  return fast ? a * lanes::rsqrt_fast(lanes::dot(a, a)) : normalize(a);
}
// GLSL reflect(I, N) = I - 2 dot(N, I) N, N assumed unit length.
template <class F>
inline Vec3<F> reflect(const Vec3<F>& i, const Vec3<F>& n) {
  return i - n * (F(2) * dot(n, i));
}
template <class F>
inline Vec3<F> mix(const Vec3<F>& a, const Vec3<F>& b, F t) {
  return a + (b - a) * t;
}
template <class F>
inline Vec3<F> select(const Mask<F>& m, const Vec3<F>& a, const Vec3<F>& b) {
  return {lanes::select(m, a.x, b.x), lanes::select(m, a.y, b.y), lanes::select(m, a.z, b.z)};
}

// A computed texture coordinate with its screen derivatives (per pixel, x right, y down).
template <class F>
struct Grad2 {
  Vec2<F> value, dx, dy;
};
/// The value of f (a function of the N varyings, returning Vec2<F>) at v and its
/// derivatives as a GPU takes them for a dependent texture lookup: lanes (F =
/// Float<N>) evaluate f once and take the coarse quad differences (GLSL's
/// dFdxCoarse/dFdyCoarse, as llvmpipe does); scalars (F = float, double: the
/// reference and unit tests) have no quad, so f is also evaluated at the
/// neighbouring sample positions, the varyings moved on by their derivatives
/// (v + dvdx, v + dvdy: first order in the varyings, exact where they are
/// affine), and differenced: the coarse difference of the quad whose upper-left
/// pixel this one is. dvdx, dvdy hold all N varyings' derivatives (kDerivatives = N).
/// scale multiplies the lanes' differences (one pixel apart) into the analytic
/// derivatives' unit (the sample spacing, raster's derivative scale: 1/n at n x n
/// samples); the scalar neighbours are one sample spacing apart already.
template <int N, class F, class Fn>
inline Grad2<F> dependent_derivatives(const Fn& f, const F* v, const F* dvdx, const F* dvdy, float scale = 1.f) {
  const Vec2<F> c = f(v);
  if constexpr (kIsScalar<F>) {
    F vx[N], vy[N];
    for (int i = 0; i < N; ++i) vx[i] = v[i] + dvdx[i], vy[i] = v[i] + dvdy[i];
    const Vec2<F> ax = f(vx), ay = f(vy);
    return {c, {ax.x - c.x, ax.y - c.y}, {ay.x - c.x, ay.y - c.y}};
  } else {
    const F s(scale);
    return {c,
            {quad_dfdx_coarse(c.x) * s, quad_dfdx_coarse(c.y) * s},
            {quad_dfdy_coarse(c.x) * s, quad_dfdy_coarse(c.y) * s}};
  }
}

// A colour with alpha, as fragment shaders return it.
template <class F>
struct Rgba {
  F r, g, b, a;
};

}  // namespace lanes
