// packet.h: one packet's interpolation, depth test, shading and masked write,
// shared by forward and deferred shading.
//
// Varyings are perspective-correct, from the exact edge functions (setup.h): at a
// sample, E_k (an integer below 2^50, evaluated exactly in double and rounded to
// float) is the weight of vertex k times the doubled area, so with p_k = E_k / w_k
// the interpolated 1/w is q = (p_0 + p_1 + p_2) / area and varying i is
//   v_i = sum_k l_k v_ik = v_im + sum_k l_k (v_ik - v_im),   l_k = p_k / (p_0 + p_1 + p_2),
// the perspective barycentrics, anchored at the lane's largest l_m (exact for a
// constant varying and at the vertices). A covered sample has every E_k >= 0, so q
// is a sum of positive terms and the l_k are positive: nothing cancels, however thin
// and long the triangle and wherever the sample. Counting the roundings (E_k and
// 1/w_k once each, the product, two additions and the reciprocal: q within 6 u, the
// l_k within 10 u; then a difference and three fmas per varying, with l_m >= 1/3),
// u = 2^-24, l_k and v* the exact values for the snapped vertices:
//   |q - q*| <= 2^-20 q*, q > 0,
//   |v_i - v_i*| <= 2^-18 (l_0 |v_i0| + l_1 |v_i1| + l_2 |v_i2|)   (37 u to first
//   order; relative for a varying of one sign, such as w itself = 1/q*),
// for vertex w_k < 2^126 (1/w_k a normal float); tested on slivers and fans with w in
// 0.1..1000 (tests/raster_interp_test.cpp). The planes this replaced, evaluated
// thousands of pixels from their origin, gave q <= 0 on long slivers.
// The screen derivatives are exact, dv/dx = (P_x - v Q_x) / Q with P = v/w and Q =
// 1/w (their planes' gradients, setup.h), scaled by the frame's derivative scale
// (1/n at n x n samples) so texture filters match the sample spacing. A packet is
// shaded whole; uncovered lanes are helper lanes and are not written.
#pragma once

#include <cstdint>
#include <cstring>

#include "lanes/doubles.h"
#include "lanes/lanes.h"
#include "raster/framebuffer.h"
#include "raster/program.h"
#include "raster/reference.h"
#include "raster/setup.h"
#include "raster/tile.h"

namespace raster {

namespace detail {

/// The plane path (TriSetup::exact false, setup.h): the interpolation planes of
/// each lane's triangle: broadcast from one triangle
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

/// The exact edge functions of a triangle over one tile: E_k at tile pixel (x, y),
/// sampled as the tile context says, is t_k + a_k x + b_k y (a_k = 256 A_k, b_k =
/// 256 B_k). Every term is an integer below 2^50 (fixed_point.h: |A|, |B| <= 2^24
/// with the clipper's margin, |C| <= 2^48), so double holds it exactly.
struct TileEdges {
  double t[3], a[3], b[3];
};
template <int N>
inline TileEdges tile_edges(const TriSetup<N>& t, const TileContext& tc) {
  TileEdges te;
  for (int k = 0; k < 3; ++k) {
    const int64_t A = t.edge.A[k], B = t.edge.B[k];
    const int64_t e =
        t.e_centre[k] + A * (tc.sample_x + int64_t(kSubPixel) * tc.x0) + B * (tc.sample_y + int64_t(kSubPixel) * tc.y0);
    RASTER_ASSERT(e > -(int64_t(1) << 53) && e < (int64_t(1) << 53));
    te.t[k] = double(e), te.a[k] = double(A * kSubPixel), te.b[k] = double(B * kSubPixel);
  }
  return te;
}

/// Each lane's triangle's vertex attributes and gradients (setup.h): broadcast from
/// one triangle (forward shading) or gathered per lane (deferred shading).
template <int N, int K>
struct LaneAttrs {
  lanes::vfloat inv_w[3];
  lanes::vfloat v[N > 0 ? N : 1][3];
  lanes::vfloat wdx, wdy;                                // gradient of 1/w, per pixel
  lanes::vfloat vdx[K > 0 ? K : 1], vdy[K > 0 ? K : 1];  // gradients of varying/w
  lanes::vfloat area;
};

template <int N, int K>
[[gnu::always_inline]] inline LaneAttrs<N, K> broadcast_attrs(const TriSetup<N>& t) {
  LaneAttrs<N, K> p;
  for (int k = 0; k < 3; ++k) p.inv_w[k] = lanes::vfloat(t.inv_w[k]);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) p.v[i][k] = lanes::vfloat(t.var[i][k]);
  p.wdx = lanes::vfloat(t.w.qx), p.wdy = lanes::vfloat(t.w.qy);
  for (int i = 0; i < K; ++i) p.vdx[i] = lanes::vfloat(t.v[i].qx), p.vdy[i] = lanes::vfloat(t.v[i].qy);
  p.area = lanes::vfloat(t.area);
  return p;
}

/// The edge functions of the lanes at tile-relative pixels (x, y), each lane's from
/// its triangle's TileEdges (t, a, b per edge), rounded to float: the barycentric
/// weights times the area.
[[gnu::always_inline]] inline void edge_values(const lanes::LaneDoubles (&t)[3], const lanes::LaneDoubles (&a)[3],
                                               const lanes::LaneDoubles (&b)[3], const lanes::vfloat& px,
                                               const lanes::vfloat& py, lanes::vfloat (&e)[3]) {
  const lanes::LaneDoubles x = lanes::LaneDoubles::from(px), y = lanes::LaneDoubles::from(py);
  for (int k = 0; k < 3; ++k) e[k] = fma(a[k], x, fma(b[k], y, t[k])).to_float();
}
[[gnu::always_inline]] inline void edge_values(const TileEdges& te, const lanes::vfloat& px, const lanes::vfloat& py,
                                               lanes::vfloat (&e)[3]) {
  lanes::LaneDoubles t[3], a[3], b[3];
  for (int k = 0; k < 3; ++k)
    t[k] = lanes::LaneDoubles::broadcast(te.t[k]), a[k] = lanes::LaneDoubles::broadcast(te.a[k]),
    b[k] = lanes::LaneDoubles::broadcast(te.b[k]);
  edge_values(t, a, b, px, py, e);
}

/// Interpolates and shades the lanes in `cover` whose edge functions are e (see
/// edge_values); returns their colours.
template <class P, int N, bool kRef>
[[gnu::always_inline]] inline auto shade_at(const P& prog, const LaneAttrs<N, P::kDerivatives>& pl,
                                            const TileContext& tc, const lanes::vfloat (&e)[3], lanes::vmask cover) {
  constexpr int K = P::kDerivatives;
  // Perspective barycentrics l_k = p_k / (p_0 + p_1 + p_2), p_k = E_k / w_k.
  const lanes::vfloat p0 = e[0] * pl.inv_w[0], p1 = e[1] * pl.inv_w[1], p2 = e[2] * pl.inv_w[2];
  const lanes::vfloat qsum = (p0 + p1) + p2;
  const lanes::vfloat r = lanes::vfloat(1.f) / qsum;
  lanes::vfloat l0 = p0 * r, l1 = p1 * r, l2 = p2 * r;
  lanes::vfloat wv = pl.area * r;  // w = 1 / q = area / (p_0 + p_1 + p_2)
  // A covered lane has qsum > 0 (one E_k >= area / 3) unless every 1/w_k is below
  // about 2^-126; such a lane, or a helper lane outside the triangle where the sum
  // is <= 0, takes vertex 0's values (0 * inf = NaN otherwise: a fuzzer finding).
  // (a branch, not selects per packet: it is rarely taken)
  const lanes::vmask lost = !(qsum >= lanes::vfloat(0x1p-126f));
  if (xsimd::any(lost)) [[unlikely]] {
    l0 = xsimd::select(lost, lanes::vfloat(1.f), l0);
    l1 = xsimd::select(lost, lanes::vfloat(0.f), l1), l2 = xsimd::select(lost, lanes::vfloat(0.f), l2);
    wv = xsimd::select(lost, lanes::vfloat(1.f) / pl.inv_w[0], wv);
  }
  lanes::vfloat v[N > 0 ? N : 1];
  lanes::vfloat dvdx[K > 0 ? K : 1], dvdy[K > 0 ? K : 1];
  // Anchored at the lane's heaviest vertex m (l_m >= 1/3): v = v_m + sum_k l_k (v_k -
  // v_m) is exact where a varying is constant and at the vertices, and its error
  // stays a small multiple of sum_k l_k |v_k| (|v_m| is at most 3 times it).
  const lanes::vmask m1 = (l1 > l0) && (l1 >= l2), m2 = (l2 > l0) && (l2 > l1);
  for (int i = 0; i < N; ++i) {
    const lanes::vfloat* vk = pl.v[i];
    const lanes::vfloat vm = xsimd::select(m2, vk[2], xsimd::select(m1, vk[1], vk[0]));
    v[i] = xsimd::fma(l2, vk[2] - vm, xsimd::fma(l1, vk[1] - vm, xsimd::fma(l0, vk[0] - vm, vm)));
  }
  const lanes::vfloat dscale = wv * lanes::vfloat(tc.derivative_scale);
  for (int i = 0; i < K; ++i) {
    dvdx[i] = xsimd::fnma(v[i], pl.wdx, pl.vdx[i]) * dscale;
    dvdy[i] = xsimd::fnma(v[i], pl.wdy, pl.vdy[i]) * dscale;
  }
  auto c = call_fragment(prog, v, dvdx, dvdy, cover);
  if constexpr (kRef) shade_lanes_double<P, N, K>(prog, v, dvdx, dvdy, cover, c);
  return c;
}

/// The edge functions of the lanes of the packet at tile-relative (px, py).
[[gnu::always_inline]] inline void packet_edge_values(const TileEdges& te, int px, int py, lanes::vfloat (&e)[3]) {
  edge_values(te, lanes::vfloat(float(px)) + lane_dx(), lanes::vfloat(float(py)) + lane_dy(), e);
}

/// Interpolates, shades and writes the colour of the lanes in `cover` of the 4x2
/// packet at tile-relative (px, py).
/// e: the lanes' edge functions (edge_values).
template <class P, int N, bool kFloat, bool kRef>
[[gnu::always_inline]] inline void shade_lanes(const P& prog, const LaneAttrs<N, P::kDerivatives>& pl,
                                               const TileContext& tc, const lanes::vfloat (&e)[3], int px, int py,
                                               lanes::vmask cover) {
  TileBuffers& tb = *tc.tb;
  const int idx = tile_index(px, py);
  auto c = shade_at<P, N, kRef>(prog, pl, tc, e, cover);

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
