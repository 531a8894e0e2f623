// packet.h: one packet's interpolation, depth test, shading and masked write,
// shared by forward and deferred shading.
//
// Varyings are perspective-correct: v = P / Q with P and Q affine in the pixel
// position (planes set up per triangle, setup.h), and their screen derivatives are
// exact, dv/dx = (P_x - v Q_x) / Q, scaled by the frame's derivative scale (1/n at
// n x n samples) so texture filters match the sample spacing. A packet is shaded
// whole; uncovered lanes are helper lanes and are not written.
#pragma once

#include <cstdint>

#include "lanes/lanes.h"
#include "raster/framebuffer.h"
#include "raster/program.h"
#include "raster/reference.h"
#include "raster/setup.h"
#include "raster/tile.h"

namespace raster {

namespace detail {

/// The interpolation planes of each lane's triangle: broadcast from one triangle
/// (forward shading) or gathered per lane (deferred shading).
template <int N>
struct LanePlanes {
  lanes::vfloat x0, y0;
  lanes::vfloat w[3];
  lanes::vfloat v[N > 0 ? N : 1][3];
};

template <int N>
[[gnu::always_inline]] inline LanePlanes<N> broadcast_planes(const TriSetup<N>& t) {
  LanePlanes<N> p;
  p.x0 = lanes::vfloat(t.x0), p.y0 = lanes::vfloat(t.y0);
  p.w[0] = lanes::vfloat(t.w.q0), p.w[1] = lanes::vfloat(t.w.qx), p.w[2] = lanes::vfloat(t.w.qy);
  for (int i = 0; i < N; ++i)
    p.v[i][0] = lanes::vfloat(t.v[i].q0), p.v[i][1] = lanes::vfloat(t.v[i].qx), p.v[i][2] = lanes::vfloat(t.v[i].qy);
  return p;
}

/// Interpolates and shades the lanes in `cover` at (fx, fy), each lane's pixel
/// position relative to its triangle's plane origin; returns their colours.
template <class P, int N, bool kRef>
[[gnu::always_inline]] inline auto shade_at(const P& prog, const LanePlanes<N>& pl, const TileContext& tc,
                                            const lanes::vfloat& x, const lanes::vfloat& y, lanes::vmask cover) {
  constexpr int K = P::kDerivatives;
  // Perspective-correct varyings and their exact screen derivatives:
  // v = P / Q with P, Q affine, so dv/dx = (P_x - v Q_x) / Q.
  const lanes::vfloat qxy = xsimd::fma(pl.w[2], y, xsimd::fma(pl.w[1], x, pl.w[0]));
  // 1/w is positive in the clip volume, but a plane from 1/w = 1e6 (w = kMinW) to ~0
  // can round to 0 or below (0 * inf = NaN): such a lane has no digit of 1/w left and
  // is shaded at the plane origin, vertex 0, whose values are exact (fuzzer finding).
  // (a branch, not three selects per packet: it is almost never taken, and the
  // selects cost toon and env 2-3 % of their frame time)
  const lanes::vmask lost = !(qxy >= lanes::vfloat(0x1p-126f));
  lanes::vfloat fx = x, fy = y, q = qxy;
  if (xsimd::any(lost)) [[unlikely]] {
    fx = xsimd::select(lost, lanes::vfloat(0.f), x), fy = xsimd::select(lost, lanes::vfloat(0.f), y);
    q = xsimd::select(lost, pl.w[0], qxy);
  }
  const lanes::vfloat wv = lanes::vfloat(1.f) / q;
  lanes::vfloat v[N > 0 ? N : 1];
  lanes::vfloat dvdx[K > 0 ? K : 1], dvdy[K > 0 ? K : 1];
  for (int i = 0; i < N; ++i) v[i] = xsimd::fma(pl.v[i][2], fy, xsimd::fma(pl.v[i][1], fx, pl.v[i][0])) * wv;
  const lanes::vfloat dscale = wv * lanes::vfloat(tc.derivative_scale);
  for (int i = 0; i < K; ++i) {
    dvdx[i] = xsimd::fnma(v[i], pl.w[1], pl.v[i][1]) * dscale;
    dvdy[i] = xsimd::fnma(v[i], pl.w[2], pl.v[i][2]) * dscale;
  }
  auto c = call_fragment(prog, v, dvdx, dvdy, cover, tc.derivative_scale);
  if constexpr (kRef) shade_lanes_double<P, N, K>(prog, v, dvdx, dvdy, cover, c);
  return c;
}

/// Interpolates, shades and writes the colour of the lanes in `cover` of the
/// packet at tile-relative (px, py).
template <class P, int N, bool kFloat, bool kRef>
[[gnu::always_inline]] inline void shade_lanes(const P& prog, const LanePlanes<N>& pl, const TileContext& tc, int px,
                                               int py, lanes::vmask cover) {
  TileBuffers& tb = *tc.tb;
  const int idx = tile_index(px, py);
  const lanes::vfloat fx = lanes::vfloat(float(tc.x0 + px) + tc.cx()) + lane_dx() - pl.x0;
  const lanes::vfloat fy = lanes::vfloat(float(tc.y0 + py) + tc.cy()) + lane_dy() - pl.y0;
  auto c = shade_at<P, N, kRef>(prog, pl, tc, fx, fy, cover);

  // Write under the mask.
  const lanes::vimask icover = xsimd::bool_cast(cover);
  uint32_t* cptr = tb.colour8 + idx;
  const lanes::vint old_c = xsimd::bitwise_cast<lanes::vint>(lanes::vuint::load_aligned(cptr));
  const lanes::vint new_c = pack_rgba8(c.r, c.g, c.b, c.a);
  xsimd::bitwise_cast<lanes::vuint>(xsimd::select(icover, new_c, old_c)).store_aligned(cptr);
  if constexpr (kFloat) {
    const lanes::vfloat* ch[4] = {&c.r, &c.g, &c.b, &c.a};
    for (int k = 0; k < 4; ++k) {
      float* f = tb.colourf[k] + idx;
      xsimd::select(cover, *ch[k], lanes::vfloat::load_aligned(f)).store_aligned(f);
    }
  }
}

/// Depth test of the packet at (px, py): narrows cover; returns the interpolated z
/// and the stored depths through z and old_z.
template <int N, bool kTest, bool kWrite>
[[gnu::always_inline]] inline lanes::vmask depth_test(const TriSetup<N>& t, const TileContext& tc, int px, int py,
                                                      lanes::vmask cover, lanes::vfloat& z, lanes::vfloat& old_z) {
  const lanes::vfloat fx = lanes::vfloat(float(tc.x0 + px) + tc.cx() - t.x0) + lane_dx();
  const lanes::vfloat fy = lanes::vfloat(float(tc.y0 + py) + tc.cy() - t.y0) + lane_dy();
  // Window depth, clamped to [0, 1] as GL does (the plane can overshoot by rounding).
  z = xsimd::min(
      xsimd::max(xsimd::fma(lanes::vfloat(t.z.qy), fy, xsimd::fma(lanes::vfloat(t.z.qx), fx, lanes::vfloat(t.z.q0))),
                 lanes::vfloat(0.f)),
      lanes::vfloat(1.f));
  if constexpr (kTest || kWrite) old_z = lanes::vfloat::load_aligned(tc.tb->depth + tile_index(px, py));
  if constexpr (kTest) cover = cover && (z <= old_z);
  return cover;
}

}  // namespace detail

}  // namespace raster
