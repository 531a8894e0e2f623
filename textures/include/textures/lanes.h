// lanes.h: the lane vocabulary that samplers and shaders are written over.
//
// Every hot function of textures/ and shading/ is a template over a lane type F:
//   F = float         the scalar instance: the reference, used by unit tests and
//                     the reference renderer (and F = double for the latter);
//   F = lanes::vfloat an xsimd batch of kWidth floats: the instance that renders.
// Mask<F> is bool for scalars and the batch's batch_bool for vectors. The free
// functions below (select, any, sqrt, ...) have one overload per kind, so a
// function body written once compiles for both. Vec3<F>/Vec2<F> are the small
// vector types of shaders (GLM cannot hold a batch).
//
// Packet layout (set by raster/, relied on by the quad derivatives): lane 4*q + (2*dy + dx) is
// pixel (dx, dy) of 2x2 quad q; quads of one packet sit side by side in x.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <xsimd/xsimd.hpp>

// RASTER_SIMD_FMA3_AVX2 spells RASTER_SIMD_ARCH=xsimd::fma3<xsimd::avx2> without the
// '<' '>' that pkg-config escapes in Cflags (shaderlab-raster.pc).
#if !defined(RASTER_SIMD_ARCH) && defined(RASTER_SIMD_FMA3_AVX2)
#define RASTER_SIMD_ARCH xsimd::fma3<xsimd::avx2>
#endif
#ifndef RASTER_SIMD_ARCH
#error "RASTER_SIMD_ARCH must name the xsimd architecture (set by CMake or pkg-config)"
#endif

namespace lanes {

using Arch = RASTER_SIMD_ARCH;
using vfloat = xsimd::batch<float, Arch>;
using vint = xsimd::batch<int32_t, Arch>;
using vmask = vfloat::batch_bool_type;
inline constexpr int kWidth = static_cast<int>(vfloat::size);

template <class F>
struct MaskOf {
  using type = bool;
};
template <class T, class A>
struct MaskOf<xsimd::batch<T, A>> {
  using type = typename xsimd::batch<T, A>::batch_bool_type;
};
template <class F>
using Mask = typename MaskOf<F>::type;

template <class F>
inline constexpr bool kIsScalar = std::is_floating_point_v<F>;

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
template <class A>
inline xsimd::batch<float, A> rsqrt_fast(const xsimd::batch<float, A>& x) {
  const xsimd::batch<float, A> y = xsimd::rsqrt(x);
  return y * xsimd::fnma(xsimd::batch<float, A>(0.5f) * x, y * y, xsimd::batch<float, A>(1.5f));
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
  const Fb m = xsimd::bitwise_cast<Fb>((b & Ib(0x7FFFFF)) | Ib(0x3F800000));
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
template <int kXor, int kAnd>
inline vfloat quad_lane(const vfloat& v) {
  return xsimd::swizzle(v, xsimd::make_batch_constant<xsimd::batch<uint32_t, Arch>, QuadLane<kXor, kAnd>>());
}
/// +1 in the lanes whose bit `bit` of the quad index is 0, -1 where it is 1.
template <int kBit>
inline const vfloat& quad_sign() {
  static const vfloat sign = [] {
    alignas(64) float s[kWidth];
    for (int i = 0; i < kWidth; ++i) s[i] = (i & kBit) ? -1.f : 1.f;
    return vfloat::load_aligned(s);
  }();
  return sign;
}
}  // namespace detail
static_assert(kWidth % 4 == 0, "quad derivatives need whole 2x2 quads per packet");
inline vfloat quad_dfdx_fine(const vfloat& v) { return (detail::quad_lane<1, 0>(v) - v) * detail::quad_sign<1>(); }
inline vfloat quad_dfdy_fine(const vfloat& v) { return (detail::quad_lane<2, 0>(v) - v) * detail::quad_sign<2>(); }
inline vfloat quad_dfdx_coarse(const vfloat& v) { return detail::quad_lane<-1, 1>(v) - detail::quad_lane<-1, 0>(v); }
inline vfloat quad_dfdy_coarse(const vfloat& v) { return detail::quad_lane<-1, 2>(v) - detail::quad_lane<-1, 0>(v); }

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
/// vfloat) evaluate f once and take the coarse quad differences (GLSL's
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
