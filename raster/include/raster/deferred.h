// deferred.h: deferred shading: a visibility pass, then each visible pixel shaded
// once in full packets.
//
// The visibility pass depth-tests every triangle of the tile and records the id of
// the winner per pixel; each triangle's attributes (its exact edge functions over
// the tile, its vertices' 1/w and varyings, packet.h) go to the tile's attribute
// buffer in rasterization order. The shading pass then walks the tile once per
// draw: packets whose lanes hold one triangle broadcast its attributes, mixed
// packets gather each lane's. The arithmetic per lane is that of forward shading, so
// the image is the same byte for byte (tested); under adaptive supersampling only
// the refined pixels are packed into full packets and scattered back.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "lanes/gather.h"
#include "raster/check.h"
#include "raster/framebuffer.h"
#include "raster/packet.h"
#include "raster/setup.h"
#include "raster/tile.h"

namespace raster {

namespace detail {
struct DrawRecord;
}  // namespace detail

/// Per-tile state of deferred shading: the attributes of the tile's triangles, in
/// the order they were rasterized, and the draws waiting to be shaded. Each
/// interpolation path (TriSetup::exact, setup.h) has its own attribute buffer and its
/// own range of ids (the exact path's from kExactIds up), so that the plane path
/// keeps its small record and each shading pass is one compile-time variant.
struct DeferredTile {
  static constexpr int32_t kExactIds = int32_t(1) << 30;
  struct Pending {
    const detail::DrawRecord* draw;  // the draw whose triangles these are
    int32_t first, end;              // its plane-path triangle ids in this tile
    size_t attr_base;                // index of their first attribute in attrs
    int32_t first_exact, end_exact;  // its exact-path triangle ids
    size_t exact_base;               // index of their first attribute in exact_attrs
  };
  std::vector<float> attrs, exact_attrs;
  std::vector<Pending> pending;
  int32_t next_id = 0, next_exact_id = kExactIds;
  void reset() {
    attrs.clear();
    exact_attrs.clear();
    pending.clear();
    next_id = 0;
    next_exact_id = kExactIds;
  }
};

namespace detail {

/// Floats per triangle in the deferred attribute buffer. The plane path
/// (TriSetup::exact false): x0, y0, the 1/w plane and the N varying planes. The exact
/// path: the tile's exact edge functions (TileEdges: t as three doubles, a and b as
/// floats, exact), 1/w and the N varyings of the vertices, the gradients of 1/w and
/// of the K varying/w with derivatives, and the area.
template <int N, int K, bool kExact>
inline constexpr int kAttrStride = kExact ? 12 + 3 + 3 * N + 2 + 2 * K + 1 : 5 + 3 * N;

template <int N>
inline void store_planes(const TriSetup<N>& t, float* a) {
  a[0] = t.x0, a[1] = t.y0, a[2] = t.w.q0, a[3] = t.w.qx, a[4] = t.w.qy;
  for (int i = 0; i < N; ++i) a[5 + 3 * i] = t.v[i].q0, a[6 + 3 * i] = t.v[i].qx, a[7 + 3 * i] = t.v[i].qy;
}

/// The planes of each lane's triangle from the deferred attribute buffer, lane l's
/// at attrs + off[l] (store_planes' layout).
template <int N>
[[gnu::always_inline]] inline LanePlanes<N> gather_planes(const float* attrs, const lanes::vint& off) {
  LanePlanes<N> p;
  p.x0 = lanes::gather(attrs, off), p.y0 = lanes::gather(attrs + 1, off);
  for (int k = 0; k < 3; ++k) p.w[k] = lanes::gather(attrs + 2 + k, off);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) p.v[i][k] = lanes::gather(attrs + 5 + 3 * i + k, off);
  return p;
}

template <int N, int K>
inline void store_exact_attrs(const TriSetup<N>& t, const TileContext& tc, float* a) {
  const TileEdges te = tile_edges(t, tc);
  std::memcpy(a, te.t, sizeof(te.t));
  for (int k = 0; k < 3; ++k) a[6 + k] = float(te.a[k]), a[9 + k] = float(te.b[k]);  // 256 A: exact
  float* p = a + 12;
  for (int k = 0; k < 3; ++k) *p++ = t.inv_w[k];
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) *p++ = t.var[i][k];
  *p++ = t.w.qx, *p++ = t.w.qy;
  for (int i = 0; i < K; ++i) *p++ = t.v[i].qx, *p++ = t.v[i].qy;
  *p++ = t.area;
}

/// One triangle's attributes from the buffer (store_attrs' layout), broadcast.
template <int N, int K>
[[gnu::always_inline]] inline void load_attrs(const float* a, LaneAttrs<N, K>& pl, TileEdges& te) {
  std::memcpy(te.t, a, sizeof(te.t));
  for (int k = 0; k < 3; ++k) te.a[k] = a[6 + k], te.b[k] = a[9 + k];
  const float* p = a + 12;
  for (int k = 0; k < 3; ++k) pl.inv_w[k] = lanes::vfloat(*p++);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) pl.v[i][k] = lanes::vfloat(*p++);
  pl.wdx = lanes::vfloat(p[0]), pl.wdy = lanes::vfloat(p[1]);
  p += 2;
  for (int i = 0; i < K; ++i) pl.vdx[i] = lanes::vfloat(p[0]), pl.vdy[i] = lanes::vfloat(p[1]), p += 2;
  pl.area = lanes::vfloat(*p);
}

/// Each lane's triangle's attributes and edge functions, lane l's at attrs + off[l]
/// (store_attrs' layout).
template <int N, int K>
[[gnu::always_inline]] inline void gather_attrs(const float* attrs, const lanes::vint& off, LaneAttrs<N, K>& pl,
                                                lanes::LaneDoubles (&t)[3], lanes::LaneDoubles (&a)[3],
                                                lanes::LaneDoubles (&b)[3]) {
  for (int k = 0; k < 3; ++k) {
    t[k] = lanes::LaneDoubles::gather(attrs + 2 * k, off);
    a[k] = lanes::LaneDoubles::from(lanes::gather(attrs + 6 + k, off));
    b[k] = lanes::LaneDoubles::from(lanes::gather(attrs + 9 + k, off));
  }
  const float* p = attrs + 12;
  for (int k = 0; k < 3; ++k) pl.inv_w[k] = lanes::gather(p++, off);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) pl.v[i][k] = lanes::gather(p++, off);
  pl.wdx = lanes::gather(p, off), pl.wdy = lanes::gather(p + 1, off);
  p += 2;
  for (int i = 0; i < K; ++i) pl.vdx[i] = lanes::gather(p, off), pl.vdy[i] = lanes::gather(p + 1, off), p += 2;
  pl.area = lanes::gather(p, off);
}

/// Deferred shading, visibility pass: depth test and write, and the triangle id of
/// each winning pixel; shading happens once per pixel in shade_deferred().
template <int N, bool kTest, bool kWrite>
inline void visibility_packet(const TriSetup<N>& t, const TileContext& tc, int px, int py, lanes::vmask cover,
                              int32_t id) {
  lanes::vfloat z, old_z;
  cover = depth_test<N, kTest, kWrite>(t, tc, px, py, cover, z, old_z);
  if (kTest && xsimd::none(cover)) return;
  const int idx = tile_index(px, py);
  int32_t* vp = tc.tb->vis + idx;
  xsimd::select(xsimd::bool_cast(cover), lanes::vint(id), lanes::vint::load_aligned(vp)).store_aligned(vp);
  if constexpr (kWrite) xsimd::select(cover, z, old_z).store_aligned(tc.tb->depth + idx);
}

/// Calls pass(rep, cover) until every lane of `todo` has been in a cover: rep holds
/// in each lane the triangle (of `local`, per lane) of the first lane of its 2x2 quad
/// still to do, cover the lanes to do whose triangle that is.
template <class Pass>
inline void quad_passes(const lanes::vint& local, lanes::vimask todo, const Pass& pass) {
  alignas(64) int32_t loc[lanes::kLanes], left[lanes::kLanes], rep[lanes::kLanes];
  local.store_aligned(loc);
  while (xsimd::any(todo)) {
    xsimd::select(todo, lanes::vint(1), lanes::vint(0)).store_aligned(left);
    for (int q = 0; q < lanes::kLanes; q += 4) {
      int r = loc[q];
      for (int l = q + 3; l >= q; --l)
        if (left[l]) r = loc[l];
      for (int l = q; l < q + 4; ++l) rep[l] = r;
    }
    const lanes::vint rv = lanes::vint::load_aligned(rep);
    const lanes::vimask cover = todo && (local == rv);
    pass(rv, cover);
    todo = todo && !cover;
  }
}

/// Deferred shading, shading pass: shades every pixel of the tile whose visible
/// triangle id lies in [first, end), the ids of one draw's triangles of one
/// interpolation path (kExact, setup.h), whose attributes are at
/// attrs[(id - first) * kAttrStride<N, K, kExact>]. Packets mixing triangles gather
/// each lane's attributes; the arithmetic per lane is that of forward shading, so
/// the image is the same byte for byte.
template <class P, int N, bool kFloat, bool kRef, bool kRefine, bool kExact>
void shade_deferred(const P& prog, const TileContext& tc, const float* attrs, int32_t first, int32_t end) {
  RASTER_ASSERT(first <= end && kRefine == (tc.refine != nullptr));
  constexpr int K = P::kDerivatives;
  constexpr int S = kAttrStride<N, K, kExact>;
  // only: the lanes that may be shaded (the refined pixels under adaptive supersampling)
  const auto packet = [&](int px, int py, lanes::vimask only) {
    const lanes::vint id = lanes::vint::load_aligned(tc.tb->vis + tile_index(px, py));
    const lanes::vimask mine = (id >= lanes::vint(first)) && (id < lanes::vint(end)) && only;
    if (xsimd::none(mine)) return;
    const lanes::vint local = xsimd::select(mine, id - lanes::vint(first), lanes::vint(0));
    const int32_t l0 = local.get(0);
    if constexpr (kExact) {
      // tri: each lane's triangle (of this draw); cover: the lanes written
      const auto shade_exact = [&](const lanes::vint& tri, lanes::vimask cover) {
        LaneAttrs<N, K> pl;
        lanes::vfloat e[3];
        const int32_t t0 = tri.get(0);
        if (xsimd::all(tri == lanes::vint(t0))) {
          TileEdges te;
          load_attrs<N, K>(attrs + size_t(t0) * S, pl, te);
          packet_edge_values(te, px, py, e);
        } else {
          lanes::LaneDoubles t[3], a[3], b[3];
          gather_attrs<N, K>(attrs, tri * lanes::vint(S), pl, t, a, b);
          edge_values(t, a, b, lanes::vfloat(float(px)) + lane_dx(), lanes::vfloat(float(py)) + lane_dy(), e);
        }
        shade_lanes<P, N, kFloat, kRef>(prog, pl, tc, e, px, py, xsimd::bool_cast(cover));
      };
      // quad derivatives: a quad of mixed triangles is shaded once per triangle (below)
      if (!WantsQuadDerivatives<P> || xsimd::all(local == lanes::vint(l0)))
        shade_exact(local, mine);
      else
        quad_passes(local, mine, shade_exact);
    } else {
      LanePlanes<N> pl;
      if (xsimd::all(local == lanes::vint(l0))) {
        const float* a = attrs + size_t(l0) * S;
        pl.x0 = lanes::vfloat(a[0]), pl.y0 = lanes::vfloat(a[1]);
        for (int k = 0; k < 3; ++k) pl.w[k] = lanes::vfloat(a[2 + k]);
        for (int i = 0; i < N; ++i)
          for (int k = 0; k < 3; ++k) pl.v[i][k] = lanes::vfloat(a[5 + 3 * i + k]);
      } else if constexpr (WantsQuadDerivatives<P>) {
        // Quad derivatives: each quad is shaded once per triangle it shows, all four
        // lanes from that triangle's planes (those it does not cover are helpers), as
        // forward shading does, so the differences stay within one triangle.
        quad_passes(local, mine, [&](const lanes::vint& rep, lanes::vimask cover) {
          shade_lanes<P, N, kFloat, kRef>(prog, gather_planes<N>(attrs, rep * lanes::vint(S)), tc, px, py,
                                          xsimd::bool_cast(cover));
        });
        return;
      } else {
        pl = gather_planes<N>(attrs, local * lanes::vint(S));
      }
      shade_lanes<P, N, kFloat, kRef>(prog, pl, tc, px, py, xsimd::bool_cast(mine));
    }
  };
  if constexpr (kRefine && WantsQuadDerivatives<P>) {
    // Adaptive with quad derivatives: the refined packets whole (their quads intact),
    // only the refined pixels shaded.
    for (int p = 0; p < tc.refine->npackets; ++p) {
      const int i0 = tc.refine->packets[p];
      const TilePixel o = packet_origin(i0);
      alignas(64) int32_t r[lanes::kLanes];
      for (int l = 0; l < lanes::kLanes; ++l) r[l] = tc.refine->pixel[i0 + l];
      packet(o.x, o.y, lanes::vint::load_aligned(r) != lanes::vint(0));
    }
  } else if constexpr (kRefine) {
    // Adaptive: only the refined packets, about half of whose lanes are drawn. This
    // draw's pixels there are packed lanes::kLanes at a time into full packets, each lane
    // with its own pixel, and shaded with shade_lanes' arithmetic per lane (the
    // same bits), then scattered back.
    alignas(64) int32_t off[lanes::kLanes], pix[lanes::kLanes];
    alignas(64) float bx[lanes::kLanes], by[lanes::kLanes], dx[lanes::kLanes], dy[lanes::kLanes];
    int n = 0;
    const auto flush = [&] {
      for (int l = n; l < lanes::kLanes; ++l)  // idle lanes repeat the first (masked off)
        off[l] = off[0], pix[l] = pix[0], bx[l] = bx[0], by[l] = by[0], dx[l] = dx[0], dy[l] = dy[0];
      const lanes::vmask cover = xsimd::bool_cast(lane_index() < lanes::vint(n));
      const auto c = [&] {
        if constexpr (kExact) {
          LaneAttrs<N, K> pl;
          lanes::LaneDoubles t[3], a[3], b[3];
          gather_attrs<N, K>(attrs, lanes::vint::load_aligned(off), pl, t, a, b);
          lanes::vfloat e[3];
          edge_values(t, a, b, lanes::vfloat::load_aligned(bx), lanes::vfloat::load_aligned(by), e);
          return shade_at<P, N, kRef>(prog, pl, tc, e, cover);
        } else {
          const LanePlanes<N> pl = gather_planes<N>(attrs, lanes::vint::load_aligned(off));
          const lanes::vfloat fx = lanes::vfloat::load_aligned(bx) + lanes::vfloat::load_aligned(dx) - pl.x0;
          const lanes::vfloat fy = lanes::vfloat::load_aligned(by) + lanes::vfloat::load_aligned(dy) - pl.y0;
          return shade_at<P, N, kRef>(prog, pl, tc, fx, fy, cover);
        }
      }();
      alignas(64) uint32_t c8[lanes::kLanes];
      xsimd::bitwise_cast<lanes::vuint>(pack_rgba8(c.r, c.g, c.b, c.a)).store_aligned(c8);
      alignas(64) float cf[4][lanes::kLanes];
      if constexpr (kFloat)
        c.r.store_aligned(cf[0]), c.g.store_aligned(cf[1]), c.b.store_aligned(cf[2]), c.a.store_aligned(cf[3]);
      for (int l = 0; l < n; ++l) {
        tc.tb->colour8[pix[l]] = c8[l];
        if constexpr (kFloat)
          for (int k = 0; k < 4; ++k) tc.tb->colourf[k][pix[l]] = cf[k][l];
      }
      n = 0;
    };
    for (int p = 0; p < tc.refine->npackets; ++p) {
      const int i0 = tc.refine->packets[p];
      const TilePixel o = packet_origin(i0);
      // the plane path's sample position, window pixels; the exact path's, tile pixels
      const float px = kExact ? float(o.x) : float(tc.x0 + o.x) + tc.cx();
      const float py = kExact ? float(o.y) : float(tc.y0 + o.y) + tc.cy();
      const int32_t* vis = tc.tb->vis + i0;
      for (int l = 0; l < lanes::kLanes; ++l) {
        if (vis[l] < first || vis[l] >= end) continue;
        off[n] = (vis[l] - first) * S, pix[n] = i0 + l;
        if constexpr (kExact)
          bx[n] = float(o.x + kLaneX[l]), by[n] = float(o.y + kLaneY[l]), dx[n] = dy[n] = 0.f;
        else
          bx[n] = px, by[n] = py, dx[n] = float(kLaneX[l]), dy[n] = float(kLaneY[l]);
        if (++n == lanes::kLanes) flush();
      }
    }
    if (n > 0) flush();
  } else {
    const int w = tc.x1 - tc.x0 + 1, h = tc.y1 - tc.y0 + 1;
    for (int py = 0; py < h; py += kPacketH)
      for (int px = 0; px < w; px += kPacketW) packet(px, py, lanes::vint(0) == lanes::vint(0));
  }
}

}  // namespace detail

}  // namespace raster
