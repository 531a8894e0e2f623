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
/// test, shading, colour and depth writes.
template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef>
[[gnu::always_inline]] inline void shade_packet(const P& prog, const TriSetup<N>& t, const TileContext& tc, int px,
                                                int py, lanes::vmask cover) {
  lanes::vfloat z, old_z;
  cover = depth_test<N, kTest, kWrite>(t, tc, px, py, cover, z, old_z);
  if (kTest && xsimd::none(cover)) return;
  shade_lanes<P, N, kFloat, kRef>(prog, broadcast_planes(t), tc, px, py, cover);
  if constexpr (kWrite) xsimd::select(cover, z, old_z).store_aligned(tc.tb->depth + tile_index(px, py));
}

}  // namespace detail

}  // namespace raster
