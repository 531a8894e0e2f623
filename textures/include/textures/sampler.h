// sampler.h: filtered lookups of Texture2D, written once over the lane type F.
//
//   Rgba<F> sample(tex, sampler, u, v, dudx, dvdx, dudy, dvdy)   // LOD from derivatives
//   Rgba<F> sampleLod(tex, sampler, u, v, lod)                    // explicit LOD
//
// F = float (or double) is the scalar reference; F = lanes::vfloat samples a packet,
// each lane with its own coordinates and level (texels are read with gathers).
// Filters (GL names in brackets):
//   Nearest   [NEAREST]                 nearest texel of level 0, no mip-mapping;
//   Bilinear  [LINEAR]                  bilinear on level 0, no mip-mapping;
//   Trilinear [LINEAR_MIPMAP_LINEAR]    bilinear on levels floor(lod) and floor(lod)+1,
//                                       blended by fract(lod); lod clamped to
//                                       [0, min(levels-1, maxLod)] (magnification =
//                                       lod <= 0 = bilinear on level 0, as GL_LINEAR).
// LOD (GL lambda): lambda = log2(rho), rho = max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|)
// with du, dv in texels of level 0; computed as 0.5 * log2(rho^2).
//
// Robustness: every index is clamped before it is read, so any input (1e7, inf, NaN)
// reads a valid texel; NaN coordinates read texel 0 of their row/column.
// The filter and format are dispatched once per call (a switch to a template
// instance); wrap modes are uniform branches inside. Call sampleT<> directly to pick
// the instance at compile time.
#pragma once

#include <algorithm>

#include "textures/gather.h"
#include "textures/lanes.h"
#include "textures/texture2d.h"

namespace textures {

/// Texture-coordinate wrap modes (GL REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT).
enum class Wrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
/// Filters, see the header comment.
enum class Filter : uint8_t { Nearest, Bilinear, Trilinear };

/// How a texture is read. Runtime fields; the lookup dispatches on them once.
struct Sampler {
  Filter filter = Filter::Trilinear;
  Wrap wrapS = Wrap::Repeat;  ///< along u (x)
  Wrap wrapT = Wrap::Repeat;  ///< along v (y)
  float maxLod = 1000.f;      ///< upper clamp of the level of detail
  /// LOD with lanes::log2Fast instead of log2 (--fast-log2; lambda off by < 1e-4)
  bool fastLog2 = false;
};

/// log2 for a LOD: exact, or lanes::log2Fast.
template <class F>
[[gnu::always_inline]] inline F lodLog2(F x, bool fast) {
  return fast ? lanes::log2Fast(x) : lanes::log2(x);
}

/// GL's lambda for a level-0 size of width x height texels (see header comment).
template <class F>
inline F mipLambda(int width, int height, F dudx, F dvdx, F dudy, F dvdy, bool fastLog2 = false) {
  const F w = F(float(width)), h = F(float(height));
  const F ax = dudx * w, ay = dvdx * h, bx = dudy * w, by = dvdy * h;
  const F rho2 = lanes::max(ax * ax + ay * ay, bx * bx + by * by);
  return F(0.5f) * lodLog2(rho2, fastLog2);
}

namespace detail {

/// Texel-space coordinate of texture coordinate u on an axis of `size` texels, first
/// reduced to one period for the periodic modes (keeps precision for huge u).
template <class F>
inline F wrapCoord(Wrap w, F u, F size) {
  switch (w) {
    case Wrap::Repeat: return (u - lanes::floor(u)) * size;
    case Wrap::MirroredRepeat: return (u - F(2.f) * lanes::floor(u * F(0.5f))) * size;
    default: return u * size;
  }
}

/// Integer texel coordinate i (as F, from a wrapCoord result: within one texel of the
/// reduced period) to an index in [0, size-1]; NaN -> 0.
template <class F>
inline F wrapTexel(Wrap w, F i, F size) {
  switch (w) {
    case Wrap::Repeat:
      i = lanes::select(i < F(0.f), i + size, lanes::select(i >= size, i - size, i));
      break;
    case Wrap::MirroredRepeat: {
      const F two = size + size;
      i = lanes::select(i < F(0.f), i + two, lanes::select(i >= two, i - two, i));
      i = lanes::select(i >= size, two - F(1.f) - i, i);
      break;
    }
    default: break;
  }
  return lane::clampIndex(i, size - F(1.f));
}

/// Four channels in storage units (bytes 0..255 for Rgba8, floats otherwise).
template <class F>
struct Texel4 {
  F r, g, b, a;
};

template <Format Fm, class F>
inline Texel4<F> fetch(const Texture2D& t, const lane::IntOf<F>& idx) {
  if constexpr (Fm == Format::Rgba8) {
    const auto x = lane::gather(t.texels8(), idx);
    return {lane::byteOf<F, 0>(x), lane::byteOf<F, 1>(x), lane::byteOf<F, 2>(x), lane::byteOf<F, 3>(x)};
  } else {
    const auto i4 = idx * 4;
    const float* p = t.texelsF();
    return {lane::gatherF<F>(p, i4), lane::gatherF<F>(p, i4 + 1), lane::gatherF<F>(p, i4 + 2),
            lane::gatherF<F>(p, i4 + 3)};
  }
}

template <class F>
inline Texel4<F> lerp4(const Texel4<F>& a, const Texel4<F>& b, F f) {
  return {lanes::fma(b.r - a.r, f, a.r), lanes::fma(b.g - a.g, f, a.g), lanes::fma(b.b - a.b, f, a.b),
          lanes::fma(b.a - a.a, f, a.a)};
}

template <Format Fm, class F>
inline lanes::Rgba<F> toRgba(const Texel4<F>& c) {
  if constexpr (Fm == Format::Rgba8) {
    const F k = F(255.f);
    return {c.r / k, c.g / k, c.b / k, c.a / k};
  } else {
    return {c.r, c.g, c.b, c.a};
  }
}

/// Nearest texel of `level`, in storage units.
/// Size and offset of the level each lane reads.
template <class F>
struct LevelParams {
  lane::IntOf<F> wi, off;
  F wf, hf;
};
/// Per-lane levels: read from the level tables (gathers for batches).
template <class F>
inline LevelParams<F> levelParams(const Texture2D& t, const lane::IntOf<F>& level) {
  const lane::IntOf<F> wi = lane::gather(t.widthTable(), level);
  return {wi, lane::gather(t.offsetTable(), level), lane::toF<F>(wi),
          lane::toF<F>(lane::gather(t.heightTable(), level))};
}
/// One level for all lanes: broadcast.
template <class F>
inline LevelParams<F> levelParamsUniform(const Texture2D& t, int level) {
  using I = lane::IntOf<F>;
  return {I(t.width(level)), I(t.offsetTable()[level]), F(float(t.width(level))), F(float(t.height(level)))};
}

/// Lane 0 of x as an int, and whether all lanes equal it.
template <class F>
inline bool uniformLevel(F x, int& level) {
  if constexpr (lanes::kIsScalar<F>) {
    level = int(x);
    return true;
  } else {
    alignas(64) float a[F::size];
    x.store_aligned(a);
    level = int(a[0]);
    return xsimd::all(x == F(a[0]));
  }
}

template <Format Fm, class F>
inline Texel4<F> nearestAt(const Texture2D& t, const Sampler& s, F u, F v, const LevelParams<F>& L) {
  const auto& wi = L.wi;
  const auto& off = L.off;
  const F wf = L.wf, hf = L.hf;
  const F x = wrapTexel(s.wrapS, lanes::floor(wrapCoord(s.wrapS, u, wf)), wf);
  const F y = wrapTexel(s.wrapT, lanes::floor(wrapCoord(s.wrapT, v, hf)), hf);
  return fetch<Fm, F>(t, off + lane::toIndex(y) * wi + lane::toIndex(x));
}

/// Bilinear lookup on `level` (per lane), in storage units.
template <Format Fm, class F>
inline Texel4<F> bilinearAt(const Texture2D& t, const Sampler& s, F u, F v, const LevelParams<F>& L) {
  using I = lane::IntOf<F>;
  const I& wi = L.wi;
  const I& off = L.off;
  const F wf = L.wf, hf = L.hf;
  // texel-space position relative to texel centres
  const F x = wrapCoord(s.wrapS, u, wf) - F(0.5f);
  const F y = wrapCoord(s.wrapT, v, hf) - F(0.5f);
  const F x0 = lanes::floor(x), y0 = lanes::floor(y);
  const F fx = lanes::clamp(x - x0, F(0.f), F(1.f)), fy = lanes::clamp(y - y0, F(0.f), F(1.f));
  // wrapped indices of the 2x2 footprint
  const I i0 = lane::toIndex(wrapTexel(s.wrapS, x0, wf)), i1 = lane::toIndex(wrapTexel(s.wrapS, x0 + F(1.f), wf));
  const I r0 = off + lane::toIndex(wrapTexel(s.wrapT, y0, hf)) * wi;
  const I r1 = off + lane::toIndex(wrapTexel(s.wrapT, y0 + F(1.f), hf)) * wi;
  const Texel4<F> c00 = fetch<Fm, F>(t, r0 + i0), c10 = fetch<Fm, F>(t, r0 + i1);
  const Texel4<F> c01 = fetch<Fm, F>(t, r1 + i0), c11 = fetch<Fm, F>(t, r1 + i1);
  return lerp4(lerp4(c00, c10, fx), lerp4(c01, c11, fx), fy);
}

}  // namespace detail

/// Lookup with filter Fl on a texture of format Fm at level of detail `lod`
/// (ignored unless Fl is Trilinear).
template <Filter Fl, Format Fm, class F>
inline lanes::Rgba<F> sampleT(const Texture2D& t, const Sampler& s, F u, F v, F lod) {
  using detail::levelParams;
  using detail::levelParamsUniform;
  if constexpr (Fl == Filter::Nearest) {
    return detail::toRgba<Fm, F>(detail::nearestAt<Fm, F>(t, s, u, v, levelParamsUniform<F>(t, 0)));
  } else if constexpr (Fl == Filter::Bilinear) {
    return detail::toRgba<Fm, F>(detail::bilinearAt<Fm, F>(t, s, u, v, levelParamsUniform<F>(t, 0)));
  } else {
    // pick the two levels and the blend factor
    const float maxLs = std::min(float(t.levels() - 1), std::max(s.maxLod, 0.f));
    const F maxL = F(maxLs);
    const F lam = lanes::clamp(lod, F(0.f), maxL);  // NaN -> 0
    const F l0 = lanes::floor(lam);
    const F f = lam - l0;
    const bool two = lanes::any(f > F(0.f));
    int lvl;
    if (detail::uniformLevel(l0, lvl)) {
      // common case: one level pair for the whole packet, no table gathers
      const detail::Texel4<F> a = detail::bilinearAt<Fm, F>(t, s, u, v, levelParamsUniform<F>(t, lvl));
      if (!two) return detail::toRgba<Fm, F>(a);
      const int lvl1 = std::min(lvl + 1, int(maxLs));
      const detail::Texel4<F> b = detail::bilinearAt<Fm, F>(t, s, u, v, levelParamsUniform<F>(t, lvl1));
      return detail::toRgba<Fm, F>(detail::lerp4(a, b, f));
    }
    const detail::Texel4<F> a = detail::bilinearAt<Fm, F>(t, s, u, v, levelParams<F>(t, lane::toIndex(l0)));
    if (!two) return detail::toRgba<Fm, F>(a);
    const detail::Texel4<F> b =
        detail::bilinearAt<Fm, F>(t, s, u, v, levelParams<F>(t, lane::toIndex(lanes::min(l0 + F(1.f), maxL))));
    return detail::toRgba<Fm, F>(detail::lerp4(a, b, f));
  }
}

/// Lookup at an explicit level of detail (used by Trilinear only).
template <class F>
inline lanes::Rgba<F> sampleLod(const Texture2D& t, const Sampler& s, F u, F v, F lod) {
  const bool f8 = t.format() == Format::Rgba8;
  switch (s.filter) {
    case Filter::Nearest:
      return f8 ? sampleT<Filter::Nearest, Format::Rgba8>(t, s, u, v, lod)
                : sampleT<Filter::Nearest, Format::RgbaFloat>(t, s, u, v, lod);
    case Filter::Bilinear:
      return f8 ? sampleT<Filter::Bilinear, Format::Rgba8>(t, s, u, v, lod)
                : sampleT<Filter::Bilinear, Format::RgbaFloat>(t, s, u, v, lod);
    default:
      return f8 ? sampleT<Filter::Trilinear, Format::Rgba8>(t, s, u, v, lod)
                : sampleT<Filter::Trilinear, Format::RgbaFloat>(t, s, u, v, lod);
  }
}

/// Lookup with the LOD computed from the screen-space derivatives of (u, v).
template <class F>
inline lanes::Rgba<F> sample(const Texture2D& t, const Sampler& s, F u, F v, F dudx, F dvdx, F dudy, F dvdy) {
  const F lod =
      s.filter == Filter::Trilinear ? mipLambda(t.width(), t.height(), dudx, dvdx, dudy, dvdy, s.fastLog2) : F(0.f);
  return sampleLod(t, s, u, v, lod);
}

}  // namespace textures
