// coverage.h: which pixels of a tile a triangle covers.
//
// For one triangle in one tile: the triangle's bounding box is cut to the tile;
// large boxes are walked in 16x16 blocks, each trivially rejected (some edge is
// negative at the block's most positive corner) or accepted (all edges are
// non-negative at their most negative corners) from its corners; the 4x4 blocks
// inside are classified the same way, and only partially covered 4x4 blocks test
// each pixel a packet at a time (lanes::kLanes lanes, 4 x kPacketH pixels), on the
// fixed-point edge functions (exact: fixed_point.h bounds them). Each packet with a
// covered pixel goes to forward shading or to the visibility pass of deferred shading.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include "lanes/lanes.h"
#include "raster/check.h"
#include "raster/deferred.h"
#include "raster/forward.h"
#include "raster/setup.h"
#include "raster/tile.h"

namespace raster {

namespace detail {

/// TileContext::refine of the packet at (px, py) as a lane mask.
inline lanes::vmask refine_mask(const TileContext& tc, int px, int py) {
  const uint8_t* m = tc.refine->pixel + tile_index(px, py);
  // the 0 / 0xFF bytes, sign-extended to 32-bit lanes of 0 / -1
#if RASTER_LANES == 8 && defined(__AVX2__)
  const __m256i v = _mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(m)));
  return xsimd::bool_cast(lanes::vint(v) != lanes::vint(0));
#elif RASTER_LANES == 16 && defined(__AVX512F__)
  const __m512i v = _mm512_cvtepi8_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(m)));
  return xsimd::bool_cast(lanes::vint(v) != lanes::vint(0));
#else
  alignas(64) int32_t a[lanes::kLanes];
  for (int i = 0; i < lanes::kLanes; ++i) a[i] = m[i];
  return xsimd::bool_cast(lanes::vint::load_aligned(a) != lanes::vint(0));
#endif
}

}  // namespace detail

/// Rasterizes one set-up triangle into the tile: shades it (forward) or records
/// it as the visible triangle `id` of its pixels (deferred).
/// kRefine: TileContext::refine is set (adaptive supersampling), a variant of its own
/// so that the blocks of a frame without it test nothing.
template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef, bool kDeferred, bool kRefine, bool kExact>
void raster_triangle(const P& prog, const TriSetup<N>& t, const TileContext& tc, int32_t id) {
  RASTER_ASSERT(kRefine == (tc.refine != nullptr));
  RASTER_ASSERT(tc.sample_x >= -kSubPixel / 2 && tc.sample_x < kSubPixel / 2 && tc.sample_y >= -kSubPixel / 2 &&
                tc.sample_y < kSubPixel / 2);
  const EdgeSetup& e = t.edge;
  // Region: the bounding box cut to the tile, tile-relative, inclusive.
  const TileRegion region = tile_region(e, tc);
  if (!region.drawn(tc)) return;
  const int rx0 = region.x0, rx1 = region.x1, ry0 = region.y0, ry1 = region.y1;
  // forward shading on the exact path: the triangle's attributes and edge functions
  // in this tile (deferred shading keeps them in the tile's attribute buffer)
  constexpr bool kTileEdges = kExact && !kDeferred;
  [[maybe_unused]] const detail::LaneAttrs<N, P::kDerivatives> attrs =
      kTileEdges ? detail::broadcast_attrs<N, P::kDerivatives>(t) : detail::LaneAttrs<N, P::kDerivatives>{};
  [[maybe_unused]] const detail::TileEdges te = kTileEdges ? detail::tile_edges(t, tc) : detail::TileEdges{};
  auto emit = [&](int px, int py, lanes::vmask cover) {
    RASTER_ASSERT((px & 3) == 0 && (py & (kPacketH - 1)) == 0);  // packets start on packet boundaries
    if constexpr (kRefine) {
      cover = cover && detail::refine_mask(tc, px, py);
      if (xsimd::none(cover)) return;
    }
    if constexpr (kDeferred) {
      detail::visibility_packet<N, kTest, kWrite>(t, tc, px, py, cover, id);
    } else {
      detail::shade_packet<P, N, kTest, kWrite, kFloat, kRef, kExact>(prog, t, attrs, te, tc, px, py, cover);
    }
  };

  // Edge values at the tile origin (64-bit) and the corner offsets per block size.
  int64_t et[3];
  for (int k = 0; k < 3; ++k) {
    const int64_t c = (tc.sample_x | tc.sample_y)
                          ? (e.e00[k] + int64_t(e.A[k]) * tc.sample_x + int64_t(e.B[k]) * tc.sample_y) >> kSubPixelBits
                          : e.c[k];
    et[k] = int64_t(e.A[k]) * tc.x0 + int64_t(e.B[k]) * tc.y0 + c;
  }
  auto corner = [&](int k, int bx, int by) { return et[k] + int64_t(e.A[k]) * bx + int64_t(e.B[k]) * by; };
  auto reject_off = [&](int k, int s) {
    return int64_t(std::max(e.A[k], 0)) * (s - 1) + int64_t(std::max(e.B[k], 0)) * (s - 1);
  };
  auto accept_off = [&](int k, int s) {
    return int64_t(std::min(e.A[k], 0)) * (s - 1) + int64_t(std::min(e.B[k], 0)) * (s - 1);
  };
  int64_t rej4[3], acc4[3], rej16[3], acc16[3];
  lanes::vint lane_e[3];
  for (int k = 0; k < 3; ++k) {
    rej4[k] = reject_off(k, 4);
    acc4[k] = accept_off(k, 4);
    rej16[k] = reject_off(k, 16);
    acc16[k] = accept_off(k, 16);
    lane_e[k] = lanes::vint(e.A[k]) * detail::lane_dxi() + lanes::vint(e.B[k]) * detail::lane_dyi();
  }

  // One 4x4 block at (bx, by); `full` when known covered.
  auto block4 = [&](int bx, int by, bool full) {
    if constexpr (kRefine)
      if (!tc.refine->block4(bx, by)) return;
    if (!full) {
      int64_t c[3];
      bool all_in = true;
      for (int k = 0; k < 3; ++k) {
        c[k] = corner(k, bx, by);
        if (c[k] + rej4[k] < 0) return;
        all_in = all_in && (c[k] + acc4[k] >= 0);
      }
      if (!all_in) {
        // Partial: per-pixel tests, a packet at a time (4 / kPacketH packets per
        // block); |values| < 2^27 here (fixed_point.h).
        for (int dy = 0; dy < 4; dy += kPacketH) {
          lanes::vint m = lanes::vint(0);
          for (int k = 0; k < 3; ++k) {
            // An edge that contains the whole block can be far from it (its value
            // needs 64 bits): any positive value will do. A crossing edge is
            // within 3 (|A| + |B|) < 2^26 of zero here.
            RASTER_ASSERT(c[k] + acc4[k] >= 0 || std::abs(c[k] + int64_t(e.B[k]) * dy) < (int64_t(1) << 27));
            const int32_t base =
                c[k] + acc4[k] >= 0 ? (int32_t(1) << 30) : static_cast<int32_t>(c[k] + int64_t(e.B[k]) * dy);
            m = m | (lanes::vint(base) + lane_e[k]);
          }
          const lanes::vmask cover = xsimd::bool_cast(m >= lanes::vint(0));
          if (xsimd::any(cover)) emit(bx, by + dy, cover);
        }
        return;
      }
    }
    const lanes::vmask all = lanes::vfloat(0.f) == lanes::vfloat(0.f);  // (the bool constructor is slow in xsimd 8.1)
    for (int dy = 0; dy < 4; dy += kPacketH) emit(bx, by + dy, all);
  };

  const int bx0 = rx0 & ~3, by0 = ry0 & ~3;
  if (rx1 - rx0 < 16 && ry1 - ry0 < 16) {
    for (int by = by0; by <= ry1; by += 4)
      for (int bx = bx0; bx <= rx1; bx += 4) block4(bx, by, false);
    return;
  }
  // Large: 16x16 blocks first.
  for (int sy = ry0 & ~15; sy <= ry1; sy += 16) {
    for (int sx = rx0 & ~15; sx <= rx1; sx += 16) {
      if constexpr (kRefine)
        if (!tc.refine->any(sx, sy, sx + 15, sy + 15)) continue;
      bool all_in = true, out = false;
      for (int k = 0; k < 3; ++k) {
        const int64_t c = corner(k, sx, sy);
        if (c + rej16[k] < 0) {
          out = true;
          break;
        }
        all_in = all_in && (c + acc16[k] >= 0);
      }
      if (out) continue;
      const int ys = std::max(sy, by0), ye = std::min(sy + 15, ry1);
      const int xs = std::max(sx, bx0), xe = std::min(sx + 15, rx1);
      for (int by = ys; by <= ye; by += 4)
        for (int bx = xs; bx <= xe; bx += 4) block4(bx, by, all_in);
    }
  }
}

}  // namespace raster
