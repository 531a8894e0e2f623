// sampler.h: filtered lookups of Texture2D, written once over the lane type F.
//
//   Rgba<F> sample(tex, sampler, u, v, dudx, dvdx, dudy, dvdy)   // LOD from derivatives
//   Rgba<F> sample_lod(tex, sampler, u, v, lod)                    // explicit LOD
//
// F = float (or double) is the scalar reference; F = lanes::vfloat samples a packet,
// each lane with its own coordinates and level (texels are read with gathers).
// Filters (GL names in brackets):
//   Nearest   [NEAREST]                 nearest texel of level 0, no mip-mapping;
//   Bilinear  [LINEAR]                  bilinear on level 0, no mip-mapping;
//   Trilinear [LINEAR_MIPMAP_LINEAR]    bilinear on levels floor(lod) and floor(lod)+1,
//                                       blended by fract(lod); lod clamped to
//                                       [0, min(levels-1, max_lod)] (magnification =
//                                       lod <= 0 = bilinear on level 0, as GL_LINEAR).
// LOD (GL lambda): lambda = log2(rho), rho = max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|)
// with du, dv in texels of level 0; computed as 0.5 * log2(rho^2).
//
// Robustness: every index is clamped before it is read, so any input (1e7, inf, NaN)
// reads a valid texel; NaN coordinates read texel 0 of their row/column.
// The filter, format and the two wrap modes are dispatched once per call (a switch to
// a template instance), so the per-texel arithmetic has no mode branches. Call
// sample_t<> directly to pick the instance at compile time.
#pragma once

#include <algorithm>

#include "lanes/gather.h"
#include "lanes/lanes.h"
#include "textures/texture2d.h"

namespace textures {

/// Texture-coordinate wrap modes (GL REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT).
enum class Wrap : uint8_t { kRepeat, kClampToEdge, kMirroredRepeat };
/// Filters, see the header comment.
enum class Filter : uint8_t { kNearest, kBilinear, kTrilinear };

/// How a texture is read. Runtime fields; the lookup dispatches on them once.
struct Sampler {
  Filter filter = Filter::kTrilinear;
  Wrap wrap_s = Wrap::kRepeat;  ///< along u (x)
  Wrap wrap_t = Wrap::kRepeat;  ///< along v (y)
  float max_lod = 1000.f;       ///< upper clamp of the level of detail
  /// LOD with lanes::log2_fast instead of log2 (--fast-log2; lambda off by < 1e-4)
  bool fast_log2 = false;
};

/// log2 for a LOD: exact, or lanes::log2_fast.
template <class F>
[[gnu::always_inline]] inline F lod_log2(F x, bool fast) {
  return fast ? lanes::log2_fast(x) : lanes::log2(x);
}

/// GL's lambda for a level-0 size of width x height texels (see header comment).
template <class F>
inline F mip_lambda(int width, int height, F dudx, F dvdx, F dudy, F dvdy, bool fast_log2 = false) {
  const F w = F(float(width)), h = F(float(height));
  const F ax = dudx * w, ay = dvdx * h, bx = dudy * w, by = dvdy * h;
  const F rho2 = lanes::max(ax * ax + ay * ay, bx * bx + by * by);
  return F(0.5f) * lod_log2(rho2, fast_log2);
}

namespace detail {

/// Texel-space coordinate of texture coordinate u on an axis of `size` texels, first
/// reduced to one period for the periodic modes (keeps precision for huge u).
template <Wrap W, class F>
inline F wrap_coord(F u, F size) {
  if constexpr (W == Wrap::kRepeat)
    return (u - lanes::floor(u)) * size;
  else if constexpr (W == Wrap::kMirroredRepeat)
    return (u - F(2.f) * lanes::floor(u * F(0.5f))) * size;
  else
    return u * size;
}

/// Integer texel coordinate i (as F, from a wrap_coord result: within one texel of the
/// reduced period) to an index in [0, size-1]; NaN -> 0.
template <Wrap W, class F>
inline F wrap_texel(F i, F size) {
  if constexpr (W == Wrap::kRepeat) {
    i = lanes::select(i < F(0.f), i + size, lanes::select(i >= size, i - size, i));
  } else if constexpr (W == Wrap::kMirroredRepeat) {
    const F two = size + size;
    i = lanes::select(i < F(0.f), i + two, lanes::select(i >= two, i - two, i));
    i = lanes::select(i >= size, two - F(1.f) - i, i);
  }
  return lanes::clamp_index(i, size - F(1.f));
}

/// Four channels in storage units (bytes 0..255 for Rgba8, floats otherwise).
template <class F>
struct Texel4 {
  F r, g, b, a;
};

template <Format Fm, class F>
inline Texel4<F> fetch(const Texture2D& t, const lanes::IntOf<F>& idx) {
  if constexpr (Fm == Format::kRgba8) {
    const auto x = lanes::gather(t.texels8(), idx);
    return {lanes::byte_of<F, 0>(x), lanes::byte_of<F, 1>(x), lanes::byte_of<F, 2>(x), lanes::byte_of<F, 3>(x)};
  } else {
    const auto i4 = idx * 4;
    const float* p = t.texels_f();
    return {lanes::gather_f<F>(p, i4), lanes::gather_f<F>(p, i4 + 1), lanes::gather_f<F>(p, i4 + 2),
            lanes::gather_f<F>(p, i4 + 3)};
  }
}

template <class F>
inline Texel4<F> lerp4(const Texel4<F>& a, const Texel4<F>& b, F f) {
  return {lanes::fma(b.r - a.r, f, a.r), lanes::fma(b.g - a.g, f, a.g), lanes::fma(b.b - a.b, f, a.b),
          lanes::fma(b.a - a.a, f, a.a)};
}

template <Format Fm, class F>
inline lanes::Rgba<F> to_rgba(const Texel4<F>& c) {
  if constexpr (Fm == Format::kRgba8) {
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
  lanes::IntOf<F> wi, off;
  F wf, hf;
};
/// Per-lane levels: read from the level tables (gathers for batches).
template <class F>
inline LevelParams<F> level_params(const Texture2D& t, const lanes::IntOf<F>& level) {
  const lanes::IntOf<F> wi = lanes::gather(t.width_table(), level);
  return {wi, lanes::gather(t.offset_table(), level), lanes::to_f<F>(wi),
          lanes::to_f<F>(lanes::gather(t.height_table(), level))};
}
/// One level for all lanes: broadcast.
template <class F>
inline LevelParams<F> level_params_uniform(const Texture2D& t, int level) {
  using I = lanes::IntOf<F>;
  return {I(t.width(level)), I(t.offset_table()[level]), F(float(t.width(level))), F(float(t.height(level)))};
}

/// Lane 0 of x as an int, and whether all lanes equal it.
template <class F>
inline bool uniform_level(F x, int& level) {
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

template <Format Fm, Wrap Ws, Wrap Wt, class F>
inline Texel4<F> nearest_at(const Texture2D& t, F u, F v, const LevelParams<F>& L) {
  const auto& wi = L.wi;
  const auto& off = L.off;
  const F wf = L.wf, hf = L.hf;
  const F x = wrap_texel<Ws>(lanes::floor(wrap_coord<Ws>(u, wf)), wf);
  const F y = wrap_texel<Wt>(lanes::floor(wrap_coord<Wt>(v, hf)), hf);
  return fetch<Fm, F>(t, off + lanes::to_index(y) * wi + lanes::to_index(x));
}

/// Bilinear lookup on `level` (per lane), in storage units.
template <Format Fm, Wrap Ws, Wrap Wt, class F>
inline Texel4<F> bilinear_at(const Texture2D& t, F u, F v, const LevelParams<F>& L) {
  using I = lanes::IntOf<F>;
  const I& wi = L.wi;
  const I& off = L.off;
  const F wf = L.wf, hf = L.hf;
  // texel-space position relative to texel centres
  const F x = wrap_coord<Ws>(u, wf) - F(0.5f);
  const F y = wrap_coord<Wt>(v, hf) - F(0.5f);
  const F x0 = lanes::floor(x), y0 = lanes::floor(y);
  const F fx = lanes::clamp(x - x0, F(0.f), F(1.f)), fy = lanes::clamp(y - y0, F(0.f), F(1.f));
  // wrapped indices of the 2x2 footprint
  const I i0 = lanes::to_index(wrap_texel<Ws>(x0, wf)), i1 = lanes::to_index(wrap_texel<Ws>(x0 + F(1.f), wf));
  const I r0 = off + lanes::to_index(wrap_texel<Wt>(y0, hf)) * wi;
  const I r1 = off + lanes::to_index(wrap_texel<Wt>(y0 + F(1.f), hf)) * wi;
  const Texel4<F> c00 = fetch<Fm, F>(t, r0 + i0), c10 = fetch<Fm, F>(t, r0 + i1);
  const Texel4<F> c01 = fetch<Fm, F>(t, r1 + i0), c11 = fetch<Fm, F>(t, r1 + i1);
  return lerp4(lerp4(c00, c10, fx), lerp4(c01, c11, fx), fy);
}

}  // namespace detail

/// Lookup with filter Fl and wrap modes Ws (along u), Wt (along v) on a texture of
/// format Fm at level of detail `lod` (ignored unless Fl is Trilinear). Of the
/// sampler, only max_lod is read: the modes are the template's.
template <Filter Fl, Format Fm, Wrap Ws, Wrap Wt, class F>
inline lanes::Rgba<F> sample_t(const Texture2D& t, const Sampler& s, F u, F v, F lod) {
  using detail::level_params;
  using detail::level_params_uniform;
  if constexpr (Fl == Filter::kNearest) {
    return detail::to_rgba<Fm, F>(detail::nearest_at<Fm, Ws, Wt, F>(t, u, v, level_params_uniform<F>(t, 0)));
  } else if constexpr (Fl == Filter::kBilinear) {
    return detail::to_rgba<Fm, F>(detail::bilinear_at<Fm, Ws, Wt, F>(t, u, v, level_params_uniform<F>(t, 0)));
  } else {
    // pick the two levels and the blend factor
    const float max_ls = std::min(float(t.levels() - 1), std::max(s.max_lod, 0.f));
    const F max_l = F(max_ls);
    const F lam = lanes::clamp(lod, F(0.f), max_l);  // NaN -> 0
    const F l0 = lanes::floor(lam);
    const F f = lam - l0;
    const bool two = lanes::any(f > F(0.f));
    int lvl;
    if (detail::uniform_level(l0, lvl)) {
      // common case: one level pair for the whole packet, no table gathers
      const detail::Texel4<F> a = detail::bilinear_at<Fm, Ws, Wt, F>(t, u, v, level_params_uniform<F>(t, lvl));
      if (!two) return detail::to_rgba<Fm, F>(a);
      const int lvl1 = std::min(lvl + 1, int(max_ls));
      const detail::Texel4<F> b = detail::bilinear_at<Fm, Ws, Wt, F>(t, u, v, level_params_uniform<F>(t, lvl1));
      return detail::to_rgba<Fm, F>(detail::lerp4(a, b, f));
    }
    const detail::Texel4<F> a = detail::bilinear_at<Fm, Ws, Wt, F>(t, u, v, level_params<F>(t, lanes::to_index(l0)));
    if (!two) return detail::to_rgba<Fm, F>(a);
    const detail::Texel4<F> b = detail::bilinear_at<Fm, Ws, Wt, F>(
        t, u, v, level_params<F>(t, lanes::to_index(lanes::min(l0 + F(1.f), max_l))));
    return detail::to_rgba<Fm, F>(detail::lerp4(a, b, f));
  }
}

namespace detail {
/// fn.template operator()<W>() for the mode w (a switch once per call).
template <class Fn>
inline decltype(auto) with_wrap(Wrap w, const Fn& fn) {
  switch (w) {
    case Wrap::kRepeat:
      return fn.template operator()<Wrap::kRepeat>();
    case Wrap::kMirroredRepeat:
      return fn.template operator()<Wrap::kMirroredRepeat>();
    default:
      return fn.template operator()<Wrap::kClampToEdge>();
  }
}

/// sample_t for the sampler's wrap modes, filter Fl and the texture's format.
template <Filter Fl, class F>
inline lanes::Rgba<F> sample_modes(const Texture2D& t, const Sampler& s, F u, F v, F lod) {
  return with_wrap(s.wrap_s, [&]<Wrap Ws>() {
    return with_wrap(s.wrap_t, [&]<Wrap Wt>() {
      return t.format() == Format::kRgba8 ? sample_t<Fl, Format::kRgba8, Ws, Wt>(t, s, u, v, lod)
                                          : sample_t<Fl, Format::kRgbaFloat, Ws, Wt>(t, s, u, v, lod);
    });
  });
}
}  // namespace detail

/// Lookup at an explicit level of detail (used by Trilinear only).
template <class F>
inline lanes::Rgba<F> sample_lod(const Texture2D& t, const Sampler& s, F u, F v, F lod) {
  switch (s.filter) {
    case Filter::kNearest:
      return detail::sample_modes<Filter::kNearest>(t, s, u, v, lod);
    case Filter::kBilinear:
      return detail::sample_modes<Filter::kBilinear>(t, s, u, v, lod);
    default:
      return detail::sample_modes<Filter::kTrilinear>(t, s, u, v, lod);
  }
}

/// Lookup with the LOD computed from the screen-space derivatives of (u, v).
template <class F>
inline lanes::Rgba<F> sample(const Texture2D& t, const Sampler& s, F u, F v, F dudx, F dvdx, F dudy, F dvdy) {
  const F lod =
      s.filter == Filter::kTrilinear ? mip_lambda(t.width(), t.height(), dudx, dvdx, dudy, dvdy, s.fast_log2) : F(0.f);
  return sample_lod(t, s, u, v, lod);
}

}  // namespace textures
