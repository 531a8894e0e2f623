// forward.h: forward shading: each covered packet of a triangle is depth-tested,
// shaded and written while the triangle is rasterized.
//
// Fastest where triangles are large (no visibility pass); where they are small most
// lanes of a packet are helpers, and deferred shading (deferred.h) wins.
#pragma once

#include "raster/packet.h"
#include "raster/setup.h"
#include "raster/tile.h"

namespace raster {

namespace detail {

/// Forward shading of the packet at (px, py) for the pixels in `cover`: early depth
/// test, shading, colour and depth writes. kExact: the triangle's interpolation path
/// (TriSetup::exact, setup.h); attrs and te: the exact path's (broadcast_attrs,
/// tile_edges), made once per tile, empty on the plane path.
template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef, bool kExact>
[[gnu::always_inline]] inline void shade_packet(const P& prog, const TriSetup<N>& t,
                                                const LaneAttrs<N, P::kDerivatives>& attrs, const TileEdges& te,
                                                const TileContext& tc, int px, int py, lanes::vmask cover) {
  lanes::vfloat z, old_z;
  cover = depth_test<N, kTest, kWrite>(t, tc, px, py, cover, z, old_z);
  if (kTest && xsimd::none(cover)) return;
  if constexpr (kExact) {
    lanes::vfloat e[3];
    packet_edge_values(te, px, py, e);
    shade_lanes<P, N, kFloat, kRef>(prog, attrs, tc, e, px, py, cover);
  } else {
    shade_lanes<P, N, kFloat, kRef>(prog, broadcast_planes(t), tc, px, py, cover);
  }
  if constexpr (kWrite) xsimd::select(cover, z, old_z).store_aligned(tc.tb->depth + tile_index(px, py));
}

}  // namespace detail

}  // namespace raster
