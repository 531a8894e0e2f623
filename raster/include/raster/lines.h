// lines.h: 1-pixel lines, aliased as GL draws them or box-filtered across.
//
// A line is stepped along its major axis one pixel centre at a time; aliased
// lines take eight steps per packet (line_steps), smooth lines and the reference
// the scalar loop of raster_line. Depth is tested per pixel; lines are shaded
// without derivatives (a program's derivative inputs are zero).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lanes/gather.h"
#include "raster/check.h"
#include "raster/clip.h"
#include "raster/framebuffer.h"
#include "raster/program.h"
#include "raster/reference.h"
#include "raster/setup.h"
#include "raster/tile.h"

namespace raster {

/// A line segment ready to rasterize: window-space end points, depth, 1/w and
/// varying/w at both ends (linear in the line parameter).
template <int N>
struct LineSetup {
  float xa, ya, xb, yb;
  float za, zb, wa, wb;
  float va[N > 0 ? N : 1], vb[N > 0 ? N : 1];
  int32_t minx, miny, maxx, maxy;  // pixel bounding box inside the image
  bool smooth = false;             // box-filtered across (DrawState::smooth_lines)
  bool rows_up = false;            // the target's rows run with GL's window y (FrameOptions::rows_up)
};

/// What setup_line made of a segment.
enum class LineStatus : uint8_t { kDrawn, kOutside, kNonFinite };

/// Sets up the segment from a to b (clip-space position and N varyings each) for a
/// width x height target: clipped to the guard band, to window space, varyings over
/// w, its pixel box (a pixel of margin) cut to the image.
template <int N>
LineStatus setup_line(const float* a_in, const float* b_in, const GuardBand& gb, int width, int height, bool smooth,
                      bool rows_up, LineSetup<N>& l) {
  constexpr int S = 4 + N;
  float a[S], b[S];
  std::copy_n(a_in, S, a);
  std::copy_n(b_in, S, b);
  if (!finite_position(a) || !finite_position(b)) return LineStatus::kNonFinite;
  const uint32_t oa = gb.outcode(a), ob = gb.outcode(b);
  if (oa & ob) return LineStatus::kOutside;
  if ((oa | ob) && !clip_segment(a, b, S, oa | ob, gb)) return LineStatus::kOutside;
  l.smooth = smooth;
  l.rows_up = rows_up;
  const WindowVertex wa = to_window(a, width, height);
  const WindowVertex wb = to_window(b, width, height);
  l.xa = wa.X * (1.f / kSubPixel);
  l.ya = wa.Y * (1.f / kSubPixel);
  l.xb = wb.X * (1.f / kSubPixel);
  l.yb = wb.Y * (1.f / kSubPixel);
  l.za = wa.z;
  l.zb = wb.z;
  l.wa = wa.inv_w;
  l.wb = wb.inv_w;
  for (int k = 0; k < N; ++k) {
    l.va[k] = a[4 + k] * wa.inv_w;
    l.vb[k] = b[4 + k] * wb.inv_w;
  }
  l.minx = std::max(0, int(std::floor(std::min(l.xa, l.xb))) - 1);
  l.maxx = std::min(width - 1, int(std::floor(std::max(l.xa, l.xb))) + 1);
  l.miny = std::max(0, int(std::floor(std::min(l.ya, l.yb))) - 1);
  l.maxy = std::min(height - 1, int(std::floor(std::max(l.ya, l.yb))) + 1);
  if (l.minx > l.maxx || l.miny > l.maxy) return LineStatus::kOutside;
  return LineStatus::kDrawn;
}

namespace detail {
/// Whether the pixel of minor coordinate m is floor(m) rather than ceil(m) - 1: they
/// differ only exactly on a pixel boundary, where GL's lower window coordinate wins
/// (raster_line): the left column; the lower row, the larger image row unless the
/// rows run upwards.
inline bool line_floor_tie(bool xmajor, bool rows_up) { return xmajor && !rows_up; }

/// Adaptive: whether line steps i..ie may draw a pixel that TileContext::refine
/// samples, from the minor coordinates ma, mb of steps i and ie. The minor
/// coordinate is monotonic in i, and a step draws rows (columns) floor(m) - 1 ...
/// floor(m) + 1 at most (aliased or smooth).
inline bool line_steps_sampled(const TileContext& tc, bool xmajor, int i, int ie, float ma, float mb) {
  const int m0 = xmajor ? tc.y0 : tc.x0, m1 = xmajor ? tc.y1 : tc.x1;
  const int lo = std::max(static_cast<int>(std::floor(std::min(ma, mb))) - 1, m0);
  const int hi = std::min(static_cast<int>(std::floor(std::max(ma, mb))) + 1, m1);
  return lo <= hi && (xmajor ? tc.refine->any(i - tc.x0, lo - tc.y0, ie - tc.x0, hi - tc.y0)
                             : tc.refine->any(lo - tc.x0, i - tc.y0, hi - tc.x0, ie - tc.y0));
}

/// The aliased steps i0..i1 of raster_line (its loop, as set up there), eight
/// consecutive steps per packet: each lane does the scalar step's arithmetic, the
/// same operations in the same order (the images of every scene and mode came out
/// the same bytes and floats as with the scalar loop). The steps of a packet hold
/// distinct pixels (distinct major coordinates), so their depth tests and writes do
/// not interact. The smooth lines and the reference keep the scalar loop.
template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRefine, class MinorAt>
void line_steps(const P& prog, const LineSetup<N>& l, const TileContext& tc, bool xmajor, float a0, float len, int i0,
                int i1, const MinorAt& minor_at) {
  constexpr int K = P::kDerivatives > 0 ? P::kDerivatives : 1;
  TileBuffers& tb = *tc.tb;
  const float dx = l.xb - l.xa, dy = l.yb - l.ya;
  const lanes::vfloat zero(0.f), one(1.f);
  const lanes::vfloat m_base(xmajor ? l.ya : l.xa), m_step(xmajor ? dy : dx);
  const int m0 = xmajor ? tc.y0 : tc.x0, m1 = xmajor ? tc.y1 : tc.x1;  // the tile's minor range
  const bool floor_tie = line_floor_tie(xmajor, l.rows_up);
  lanes::vfloat d[K];
  for (auto& v : d) v = zero;
  alignas(64) int32_t idx[lanes::kLanes];
  alignas(64) uint32_t c8[lanes::kLanes];
  alignas(64) float zs[lanes::kLanes], cf[4][lanes::kLanes];
  for (int i = i0; i <= i1; i += lanes::kLanes) {
    const int ie = std::min(i + lanes::kLanes - 1, i1);
    // adaptive: the packet skipped when no pixel its steps can draw is sampled
    if (kRefine && !line_steps_sampled(tc, xmajor, i, ie, minor_at(i), minor_at(ie))) continue;
    const lanes::vint ii = lanes::vint(i) + lane_index();
    const lanes::vfloat u = (xsimd::to_float(ii) + lanes::vfloat(0.5f) - lanes::vfloat(a0)) / lanes::vfloat(len);
    const lanes::vfloat s = xsimd::select(u < zero, zero, xsimd::select(one < u, one, u));  // std::clamp
    const lanes::vfloat minor = m_base + s * m_step;
    const lanes::vint j =
        floor_tie ? xsimd::to_int(xsimd::floor(minor)) : xsimd::to_int(xsimd::ceil(minor)) - lanes::vint(1);
    const lanes::vimask in = (ii <= lanes::vint(i1)) && (j >= lanes::vint(m0)) && (j <= lanes::vint(m1));
    if (xsimd::none(in)) continue;
    // the lanes' tile indices, those outside the tile at 0
    const lanes::vint ti = xsimd::select(
        in, tile_index((xmajor ? ii : j) - lanes::vint(tc.x0), (xmajor ? j : ii) - lanes::vint(tc.y0)), lanes::vint(0));
    ti.store_aligned(idx);
    const lanes::vfloat z = lanes::vfloat(l.za) + s * lanes::vfloat(l.zb - l.za);
    lanes::vmask live = xsimd::bool_cast(in);
    if constexpr (kRefine) {
      alignas(64) int32_t r[lanes::kLanes];
      for (int k = 0; k < lanes::kLanes; ++k) r[k] = tc.refine->pixel[idx[k]];
      live = live && xsimd::bool_cast(lanes::vint::load_aligned(r) != lanes::vint(0));
    }
    if constexpr (kTest) live = live && (z <= lanes::gather(tb.depth, ti));
    if (xsimd::none(live)) continue;
    // shade: raster_line's shade(s), per lane
    const lanes::vfloat q = (one - s) * lanes::vfloat(l.wa) + s * lanes::vfloat(l.wb);
    lanes::vfloat v[N > 0 ? N : 1];
    for (int k = 0; k < N; ++k) v[k] = (lanes::vfloat(l.va[k]) + s * lanes::vfloat(l.vb[k] - l.va[k])) / q;
    const auto c = call_fragment(prog, v, d, d, live);
    xsimd::bitwise_cast<lanes::vuint>(pack_rgba8(c.r, c.g, c.b, c.a)).store_aligned(c8);
    if constexpr (kFloat)
      c.r.store_aligned(cf[0]), c.g.store_aligned(cf[1]), c.b.store_aligned(cf[2]), c.a.store_aligned(cf[3]);
    if constexpr (kWrite) z.store_aligned(zs);
    alignas(64) int32_t on[lanes::kLanes];
    xsimd::select(xsimd::bool_cast(live), lanes::vint(1), lanes::vint(0)).store_aligned(on);
    for (int k = 0; k < lanes::kLanes; ++k) {
      if (!on[k]) continue;
      const int p = idx[k];
      tb.colour8[p] = c8[k];
      if constexpr (kFloat)
        for (int ch = 0; ch < 4; ++ch) tb.colourf[ch][p] = cf[ch][k];
      if constexpr (kWrite) tb.depth[p] = zs[k];
    }
  }
}
}  // namespace detail

/// Rasterizes a 1-pixel line into the tile. The major axis is stepped one pixel
/// centre at a time over the half-open span [start, end) of the segment (segments
/// sharing an end point draw it once), and the minor coordinate picks the pixel it
/// falls in; exactly on a pixel boundary (a tie GL leaves to the implementation) it
/// goes to the pixel with the smaller GL window coordinate, as Mesa does: the left
/// column, or the lower row (the larger image row where rows run downwards, the
/// smaller in a pass whose rows run upwards, LineSetup::rows_up).
///
/// A smooth line (LineSetup::smooth) is instead box-filtered across: at each step
/// the two pixels whose centres are nearest the minor coordinate m get the weights
/// 1 - |m - centre| (the 1-pixel-wide line convolved with the pixel's box: what the
/// average of many jittered aliased lines converges to for a line along an axis; a
/// sloped line's converged profile is a little wider), each blended over what the
/// tile holds: dst + w (src - dst). When supersampling (n x n samples, the
/// TileContext's derivative_scale f = 1/n), the box is the sample's cell, f wide:
/// w = |[m - 1/2, m + 1/2] intersected with [centre - f/2, centre + f/2]| / f, so
/// that the n x n samples average to about the pixel's box filter (exactly for
/// samples at the cells' centres). Coincident lines over-count (coverage taken as
/// opacity): two lines on the same pixels blend twice. The fragment is shaded once per step,
/// at the line's point; depth is tested per pixel and written only to the pixel the
/// aliased line would draw.
template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef, bool kRefine>
void raster_line(const P& prog, const LineSetup<N>& line, const TileContext& tc) {
  RASTER_ASSERT(kRefine == (tc.refine != nullptr));
  if (line.maxx < tc.x0 || line.minx > tc.x1 || line.maxy < tc.y0 || line.miny > tc.y1) return;
  // a sample moved by (ox, oy) sees the line moved by (-ox, -oy) (the box has a
  // pixel of margin)
  LineSetup<N> l = line;
  if (tc.sample_x | tc.sample_y) {
    const float ox = float(tc.sample_x) * (1.f / kSubPixel), oy = float(tc.sample_y) * (1.f / kSubPixel);
    l.xa -= ox, l.xb -= ox, l.ya -= oy, l.yb -= oy;
  }
  const float dx = l.xb - l.xa, dy = l.yb - l.ya;
  const bool xmajor = std::abs(dx) >= std::abs(dy);
  const float a0 = xmajor ? l.xa : l.ya, a1 = xmajor ? l.xb : l.yb;
  const float len = a1 - a0;
  if (len == 0.f) return;
  // Pixel centres c = i + 0.5 with min(a0,a1) <= c < max(a0,a1) along the major axis.
  const float lo = std::min(a0, a1), hi = std::max(a0, a1);
  int i0 = static_cast<int>(std::ceil(lo - 0.5f));
  int i1 = static_cast<int>(std::ceil(hi - 0.5f)) - 1;
  const int t0 = xmajor ? tc.x0 : tc.y0, t1 = xmajor ? tc.x1 : tc.y1;
  i0 = std::max(i0, t0);
  i1 = std::min(i1, t1);
  TileBuffers& tb = *tc.tb;
  // the sample's footprint in pixels (1 / n at n x n spp; 1 for anything not in (0, 1])
  const float fw = tc.derivative_scale > 0.f && tc.derivative_scale <= 1.f ? tc.derivative_scale : 1.f;
  const auto shade = [&](float s, float rgba[4]) {
    // 1/w as (1 - s) a + s b, not a + s (b - a): positive between two positive 1/w
    // (a + s (b - a) cancelled to 0 at s = 1 for 1/w of 1e5 and 1e-3). One product is
    // fused, written out so that no code around it moves the rounding: the reference
    // fuses s b, the smooth lines (1 - s) a, as their images have always been.
    const float q = kRef ? std::fma(s, l.wb, (1.f - s) * l.wa) : std::fma(1.f - s, l.wa, s * l.wb);
    float v[N > 0 ? N : 1];
    for (int k = 0; k < N; ++k) v[k] = (l.va[k] + s * (l.vb[k] - l.va[k])) / q;
    if constexpr (kRef && HasDoubleInstance<P>) {
      double vd[N > 0 ? N : 1], d[P::kDerivatives > 0 ? P::kDerivatives : 1] = {};
      for (int k = 0; k < N; ++k) vd[k] = v[k];
      const auto c = call_fragment(prog, vd, d, d, true);
      rgba[0] = float(c.r), rgba[1] = float(c.g), rgba[2] = float(c.b), rgba[3] = float(c.a);
    } else {
      float d[P::kDerivatives > 0 ? P::kDerivatives : 1] = {};
      const auto c = call_fragment(prog, v, d, d, true);
      rgba[0] = c.r, rgba[1] = c.g, rgba[2] = c.b, rgba[3] = c.a;
    }
  };
  // pixel (x, y) of the tile at coverage w (1: replace), depth z written if `depth`
  const auto plot = [&](int x, int y, float z, const float rgba[4], float w, bool depth) {
    if (x < tc.x0 || x > tc.x1 || y < tc.y0 || y > tc.y1 || !(w > 0.f)) return;
    const int idx = tile_index(x - tc.x0, y - tc.y0);
    if (kRefine && !tc.refine->pixel[idx]) return;
    if (kTest && !(z <= tb.depth[idx])) return;
    if (w >= 1.f) {
      tb.colour8[idx] = pack_rgba8(rgba);
      if constexpr (kFloat)
        for (int k = 0; k < 4; ++k) tb.colourf[k][idx] = rgba[k];
    } else {
      float out[4];
      const uint32_t d8 = tb.colour8[idx];
      for (int k = 0; k < 4; ++k) {
        const float dst = kFloat ? tb.colourf[k][idx] : float((d8 >> (8 * k)) & 0xFFu) / 255.f;
        out[k] = dst + w * (rgba[k] - dst);
      }
      tb.colour8[idx] = pack_rgba8(out);
      if constexpr (kFloat)
        for (int k = 0; k < 4; ++k) tb.colourf[k][idx] = out[k];
    }
    if (kWrite && depth) tb.depth[idx] = z;
  };
  const bool floor_tie = detail::line_floor_tie(xmajor, l.rows_up);
  const auto minor_at = [&](int i) {  // as in the loop below
    const float s = std::clamp((float(i) + 0.5f - a0) / len, 0.f, 1.f);
    return xmajor ? l.ya + s * dy : l.xa + s * dx;
  };
  if constexpr (!kRef) {
    if (!l.smooth) {
      detail::line_steps<P, N, kTest, kWrite, kFloat, kRefine>(prog, l, tc, xmajor, a0, len, i0, i1, minor_at);
      return;
    }
  }
  for (int i = i0; i <= i1; ++i) {
    if (kRefine && ((i - i0) & 3) == 0) {
      // adaptive: four steps at a time skipped when no pixel they can draw is sampled
      const int ie = std::min(i + 3, i1);
      if (!detail::line_steps_sampled(tc, xmajor, i, ie, minor_at(i), minor_at(ie))) {
        i = ie;
        continue;
      }
    }
    const float s = std::clamp((float(i) + 0.5f - a0) / len, 0.f, 1.f);  // line parameter
    const float minor = xmajor ? l.ya + s * dy : l.xa + s * dx;
    const int j = floor_tie ? static_cast<int>(std::floor(minor)) : static_cast<int>(std::ceil(minor)) - 1;
    const float z = l.za + s * (l.zb - l.za);
    if (!l.smooth) {
      const int x = xmajor ? i : j, y = xmajor ? j : i;
      if (x < tc.x0 || x > tc.x1 || y < tc.y0 || y > tc.y1) continue;
      if (kRefine && !tc.refine->pixel[tile_index(x - tc.x0, y - tc.y0)]) continue;
      if (kTest && !(z <= tb.depth[tile_index(x - tc.x0, y - tc.y0)])) continue;
      float rgba[4];
      shade(s, rgba);
      plot(x, y, z, rgba, 1.f, true);
      continue;
    }
    const int jl = static_cast<int>(std::floor(minor - 0.5f));  // nearest centres jl + 0.5, jl + 1.5
    // coverage of the line [minor - 1/2, minor + 1/2] over the footprint [c - f/2, c + f/2]
    const auto cover = [&](float c) {
      return std::clamp(std::min(minor + 0.5f, c + 0.5f * fw) - std::max(minor - 0.5f, c - 0.5f * fw), 0.f, fw) / fw;
    };
    const float w0 = cover(float(jl) + 0.5f), w1 = cover(float(jl) + 1.5f);
    // the step's pixels inside the tile (the major coordinate i is)
    const int m0 = xmajor ? tc.y0 : tc.x0, m1 = xmajor ? tc.y1 : tc.x1;
    if (jl + 1 < m0 || jl > m1) continue;
    // shaded only when one of the two pixels is visible (plot tests them again)
    const auto visible = [&](int jk, float w) {
      const int x = xmajor ? i : jk, y = xmajor ? jk : i;
      if (x < tc.x0 || x > tc.x1 || y < tc.y0 || y > tc.y1 || !(w > 0.f)) return false;
      if (kRefine && !tc.refine->pixel[tile_index(x - tc.x0, y - tc.y0)]) return false;
      return !kTest || z <= tb.depth[tile_index(x - tc.x0, y - tc.y0)];
    };
    if (!visible(jl, w0) && !visible(jl + 1, w1)) continue;
    float rgba[4];
    shade(s, rgba);
    for (int k = 0; k < 2; ++k) {
      const int jk = jl + k;
      plot(xmajor ? i : jk, xmajor ? jk : i, z, rgba, k == 0 ? w0 : w1, jk == j);
    }
  }
}

}  // namespace raster
