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

#include "raster/check.h"
#include "raster/framebuffer.h"
#include "raster/packet.h"
#include "raster/setup.h"
#include "raster/simd.h"
#include "raster/tile.h"

namespace raster {

namespace detail {
struct DrawRecord;
}  // namespace detail

/// Per-tile state of deferred shading: the attributes of the tile's triangles, in
/// the order they were rasterized, and the draws waiting to be shaded.
struct DeferredTile {
  struct Pending {
    const detail::DrawRecord* draw;  // the draw whose triangles these are
    int32_t first, end;              // its triangle ids in this tile
    size_t attr_base;                // index of its first attribute in attrs
  };
  std::vector<float> attrs;
  std::vector<Pending> pending;
  int32_t next_id = 0;
  void reset() {
    attrs.clear();
    pending.clear();
    next_id = 0;
  }
};

namespace detail {

/// Floats per triangle in the deferred attribute buffer: the tile's exact edge
/// functions (TileEdges: t as three doubles, a and b as floats, exact), 1/w and the
/// N varyings of the vertices, the gradients of 1/w and of the K varying/w with
/// derivatives, and the area.
template <int N, int K>
inline constexpr int kAttrStride = 12 + 3 + 3 * N + 2 + 2 * K + 1;

template <int N, int K>
inline void store_attrs(const TriSetup<N>& t, const TileContext& tc, float* a) {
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
  for (int k = 0; k < 3; ++k) pl.inv_w[k] = vfloat(*p++);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) pl.v[i][k] = vfloat(*p++);
  pl.wdx = vfloat(p[0]), pl.wdy = vfloat(p[1]);
  p += 2;
  for (int i = 0; i < K; ++i) pl.vdx[i] = vfloat(p[0]), pl.vdy[i] = vfloat(p[1]), p += 2;
  pl.area = vfloat(*p);
}

/// Each lane's triangle's attributes and edge functions, lane l's at attrs + off[l]
/// (store_attrs' layout).
template <int N, int K>
[[gnu::always_inline]] inline void gather_attrs(const float* attrs, const vint& off, LaneAttrs<N, K>& pl,
                                                LaneDoubles (&t)[3], LaneDoubles (&a)[3], LaneDoubles (&b)[3]) {
  for (int k = 0; k < 3; ++k) {
    t[k] = LaneDoubles::gather(attrs + 2 * k, off);
    a[k] = LaneDoubles::from(gather(attrs + 6 + k, off));
    b[k] = LaneDoubles::from(gather(attrs + 9 + k, off));
  }
  const float* p = attrs + 12;
  for (int k = 0; k < 3; ++k) pl.inv_w[k] = gather(p++, off);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) pl.v[i][k] = gather(p++, off);
  pl.wdx = gather(p, off), pl.wdy = gather(p + 1, off);
  p += 2;
  for (int i = 0; i < K; ++i) pl.vdx[i] = gather(p, off), pl.vdy[i] = gather(p + 1, off), p += 2;
  pl.area = gather(p, off);
}

/// Deferred shading, visibility pass: depth test and write, and the triangle id of
/// each winning pixel; shading happens once per pixel in shade_deferred().
template <int N, bool kTest, bool kWrite>
inline void visibility_packet(const TriSetup<N>& t, const TileContext& tc, int px, int py, vmask cover, int32_t id) {
  vfloat z, old_z;
  cover = depth_test<N, kTest, kWrite>(t, tc, px, py, cover, z, old_z);
  if (kTest && xsimd::none(cover)) return;
  const int idx = tile_index(px, py);
  int32_t* vp = tc.tb->vis + idx;
  xsimd::select(xsimd::bool_cast(cover), vint(id), vint::load_aligned(vp)).store_aligned(vp);
  if constexpr (kWrite) xsimd::select(cover, z, old_z).store_aligned(tc.tb->depth + idx);
}

/// Deferred shading, shading pass: shades every pixel of the tile whose visible
/// triangle id lies in [first, end), the ids of one draw, whose attributes are at
/// attrs[(id - first) * kAttrStride<N, K>]. Packets mixing triangles gather each
/// lane's attributes; the arithmetic per lane is that of forward shading (the edge
/// functions are exact integers either way), so the image is the same byte for byte.
template <class P, int N, bool kFloat, bool kRef, bool kRefine>
void shade_deferred(const P& prog, const TileContext& tc, const float* attrs, int32_t first, int32_t end) {
  RASTER_ASSERT(first <= end && kRefine == (tc.refine != nullptr));
  constexpr int K = P::kDerivatives;
  constexpr int S = kAttrStride<N, K>;
  const auto packet = [&](int px, int py) {
    const vint id = vint::load_aligned(tc.tb->vis + tile_index(px, py));
    const vimask mine = (id >= vint(first)) && (id < vint(end));
    if (xsimd::none(mine)) return;
    const vint local = xsimd::select(mine, id - vint(first), vint(0));
    const int32_t l0 = local.get(0);
    LaneAttrs<N, K> pl;
    vfloat e[3];
    if (xsimd::all(local == vint(l0))) {
      TileEdges te;
      load_attrs<N, K>(attrs + size_t(l0) * S, pl, te);
      packet_edge_values(te, px, py, e);
    } else {
      LaneDoubles t[3], a[3], b[3];
      gather_attrs<N, K>(attrs, local * vint(S), pl, t, a, b);
      edge_values(t, a, b, vfloat(float(px)) + lane_dx(), vfloat(float(py)) + lane_dy(), e);
    }
    shade_lanes<P, N, kFloat, kRef>(prog, pl, tc, e, px, py, xsimd::bool_cast(mine));
  };
  if constexpr (kRefine) {
    // Adaptive: only the refined packets, about half of whose lanes are drawn. This
    // draw's pixels there are packed eight at a time into full packets, each lane
    // with its own pixel, and shaded with shade_lanes' arithmetic per lane (the
    // same bits), then scattered back.
    alignas(64) int32_t off[kLanes], pix[kLanes];
    alignas(64) float bx[kLanes], by[kLanes];
    int n = 0;
    const auto flush = [&] {
      for (int l = n; l < kLanes; ++l)  // idle lanes repeat the first (masked off)
        off[l] = off[0], pix[l] = pix[0], bx[l] = bx[0], by[l] = by[0];
      LaneAttrs<N, K> pl;
      LaneDoubles t[3], a[3], b[3];
      gather_attrs<N, K>(attrs, vint::load_aligned(off), pl, t, a, b);
      vfloat e[3];
      edge_values(t, a, b, vfloat::load_aligned(bx), vfloat::load_aligned(by), e);
      const vmask cover = xsimd::bool_cast(lane_index() < vint(n));
      auto c = shade_at<P, N, kRef>(prog, pl, tc, e, cover);
      alignas(64) uint32_t c8[kLanes];
      xsimd::bitwise_cast<vuint>(pack_rgba8(c.r, c.g, c.b, c.a)).store_aligned(c8);
      alignas(64) float cf[4][kLanes];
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
      const int32_t* vis = tc.tb->vis + i0;
      for (int l = 0; l < kLanes; ++l) {
        if (vis[l] < first || vis[l] >= end) continue;
        off[n] = (vis[l] - first) * S, pix[n] = i0 + l;
        bx[n] = float(o.x + kLaneX[l]), by[n] = float(o.y + kLaneY[l]);
        if (++n == kLanes) flush();
      }
    }
    if (n > 0) flush();
  } else {
    const int w = tc.x1 - tc.x0 + 1, h = tc.y1 - tc.y0 + 1;
    for (int py = 0; py < h; py += 2)
      for (int px = 0; px < w; px += 4) packet(px, py);
  }
}

}  // namespace detail

}  // namespace raster
