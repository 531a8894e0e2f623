// fixed_point.h: the fixed-point grid, the tile/block hierarchy and their limits.
//
// Window coordinates are snapped to a grid of 1/256 pixel (8 sub-pixel bits).
// Sample positions are pixel centres (i + 0.5, j + 0.5); row 0 is the top row.
//
//   screen ── 64x64 tiles (binning unit, one task each) ──┐
//   tile   ── 16x16 blocks (trivial reject / accept) ─────┤  tested with the edge
//   block  ── 4x4 blocks  (trivial reject / accept) ──────┤  functions at the
//   4x4    ── 4 / kPacketH packets of 2x2 quads ──────────┘  rectangle corners
//             (8 lanes: two 4x2 packets; 16 lanes: one 4x4, framebuffer.h)
//
//   packet lanes:   x:  0  1  2  3
//                  y=0  0  1  4  5      lane = 4*quad + 2*dy + dx
//                  y=1  2  3  6  7
//                  y=2  8  9 12 13      (16 lanes only)
//                  y=3 10 11 14 15
//
// Fill rule: top-left. A pixel centre exactly on an edge belongs to the triangle
// when the edge is a left edge (interior to its right) or a top edge (horizontal,
// interior below it, rows growing downwards): triangles sharing an edge cover
// each pixel on it exactly once.
#pragma once

#include <cstdint>

namespace raster {

inline constexpr int kSubPixelBits = 8;
inline constexpr int kSubPixel = 1 << kSubPixelBits;  // 256 steps per pixel

inline constexpr int kTileSize = 64;
inline constexpr int kBlockSize = 16;
inline constexpr int kQuadBlock = 4;

// Largest image side the rasterizer accepts.
inline constexpr int kMaxImageSize = 8192;

// Guard band: after clipping, every window coordinate lies in [-kGuardBand, kGuardBand]
// pixels. Overflow limits: |X| <= 2^14 * 2^8 = 2^22 sub-pixels, so the edge-function
// coefficients A, B (coordinate differences) satisfy |A|, |B| <= 2^23, and the
// constant term and the values at tile and block corners are computed in 64 bits.
// Only inside a 4x4 block that an edge crosses do the per-pixel values run in
// 32-bit lanes; there |e| <= (|A| + |B|) * 3 * 2 <= 2^27. Raising kGuardBand past
// 2^20 breaks that bound: re-derive it first.
inline constexpr int kGuardBand = 1 << 14;
static_assert(kMaxImageSize <= kGuardBand, "the image must lie inside the guard band");
static_assert(int64_t(2) * (int64_t(2) * kGuardBand * kSubPixel) * 2 * kQuadBlock < (int64_t(1) << 31),
              "per-lane edge values would overflow int32");

}  // namespace raster
