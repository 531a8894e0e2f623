// framebuffer.h: render targets, the per-tile buffers and the write-out.
//
// A frame renders into a RenderTarget: up to three caller-owned planes, row 0 on
// top. Each tile is rendered into small buffers that stay in cache (colour and
// depth, laid out packet by packet so that a packet is one vector load/store),
// cleared there, and copied to the target once when the tile is done. Depth is
// written out only when the target asks for it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "raster/fixed_point.h"
#include "raster/simd.h"

namespace raster {

/// Destination of a frame. Planes that are null are not produced.
struct RenderTarget {
  int width = 0;
  int height = 0;
  uint32_t* rgba8 = nullptr;  ///< width*height packed R | G<<8 | B<<16 | A<<24
  float* rgba32f = nullptr;   ///< width*height*4 floats, unclamped shader output
  float* depth = nullptr;     ///< width*height window depths in [0, 1]
  int stride = 0;             ///< pixels from one rgba8 row to the next (0: width)

  int rgba8_stride() const { return stride > 0 ? stride : width; }
};

/// Clear values of a frame.
struct ClearValues {
  float colour[4] = {0.f, 0.f, 0.f, 1.f};
  float depth = 1.f;
};

/// byte = floor(clamp(v, 0, 1) * 255 + 0.5) in float, NaN -> 0 (SCENES.md); the
/// product and sum fused (one rounding), as in the vector version, whatever the
/// compiler's contraction setting.
inline uint8_t to_unorm8(float v) {
  const float c = v > 0.f ? (v < 1.f ? v : 1.f) : 0.f;  // NaN fails v > 0 -> 0
  return static_cast<uint8_t>(static_cast<int>(std::fma(c, 255.f, 0.5f)));
}
inline uint32_t pack_rgba8(const float c[4]) {
  return uint32_t(to_unorm8(c[0])) | uint32_t(to_unorm8(c[1])) << 8 | uint32_t(to_unorm8(c[2])) << 16 |
         uint32_t(to_unorm8(c[3])) << 24;
}
[[gnu::always_inline]] inline vint to_unorm8(const vfloat& v) {
  // max(v, 0) returns 0 for NaN (the second operand wins on x86 and in xsimd's
  // generic kernel), matching the scalar version.
  const vfloat c = xsimd::min(xsimd::max(v, vfloat(0.f)), vfloat(1.f));
  return xsimd::batch_cast<int32_t>(xsimd::fma(c, vfloat(255.f), vfloat(0.5f)));  // truncation = floor here
}
[[gnu::always_inline]] inline vint pack_rgba8(const vfloat& r, const vfloat& g, const vfloat& b, const vfloat& a) {
  return to_unorm8(r) | (to_unorm8(g) << 8) | (to_unorm8(b) << 16) | (to_unorm8(a) << 24);
}

/// Index of pixel (x, y) of a tile in the packet-ordered tile buffers.
inline constexpr int tile_index(int x, int y) {
  return ((y >> 1) * (kTileSize / 4) + (x >> 2)) * kLanes + ((x >> 1) & 1) * 4 + (y & 1) * 2 + (x & 1);
}
static_assert(kLanes == 8, "tile_index assumes 8-lane packets (4x2 pixels)");

/// Pixel offsets of lane l within its 4x2 packet, in the order tile_index() lays out.
inline constexpr int kLaneX[kLanes] = {0, 1, 0, 1, 2, 3, 2, 3};
inline constexpr int kLaneY[kLanes] = {0, 0, 1, 1, 0, 0, 1, 1};

/// A tile-relative pixel.
struct TilePixel {
  int x, y;
};
/// The pixel of the first lane of the packet stored from index i0 (a multiple of
/// kLanes) on: the inverse of tile_index() for packets.
inline constexpr TilePixel packet_origin(int i0) {
  const int q = i0 / kLanes;  // packets are stored row-major over the tile's 4x2 blocks
  return {q % (kTileSize / 4) * 4, q / (kTileSize / 4) * 2};
}

/// The cache-resident buffers of one tile being rendered.
struct alignas(64) TileBuffers {
  uint32_t colour8[kTileSize * kTileSize];
  float depth[kTileSize * kTileSize];
  float colourf[4][kTileSize * kTileSize];  // used only for float colours (rgba32f or FrameOptions::float_colour)
  int32_t vis[kTileSize * kTileSize];        // deferred: visible triangle id, -1 none

  void clear(const ClearValues& cv, bool float_colour) {
    const uint32_t c8 = pack_rgba8(cv.colour);
    for (int i = 0; i < kTileSize * kTileSize; ++i) colour8[i] = c8;
    for (int i = 0; i < kTileSize * kTileSize; ++i) depth[i] = cv.depth;
    if (float_colour)
      for (int c = 0; c < 4; ++c)
        for (int i = 0; i < kTileSize * kTileSize; ++i) colourf[c][i] = cv.colour[c];
  }
  void clear_vis() {
    for (int i = 0; i < kTileSize * kTileSize; ++i) vis[i] = -1;
  }
  /// clear() and clear_vis() of the listed packets only (indices of their first lane).
  void clear_packets(const ClearValues& cv, bool float_colour, bool vis_too, const uint16_t* packets, int n) {
    const uint32_t c8 = pack_rgba8(cv.colour);
    for (int p = 0; p < n; ++p) {
      const int i0 = packets[p];
      for (int i = i0; i < i0 + kLanes; ++i) {
        colour8[i] = c8;
        depth[i] = cv.depth;
        if (vis_too) vis[i] = -1;
      }
      if (float_colour)
        for (int c = 0; c < 4; ++c)
          for (int i = i0; i < i0 + kLanes; ++i) colourf[c][i] = cv.colour[c];
    }
  }
};

/// The pixels of one tile that adaptive supersampling samples (TileContext::refine),
/// with the coarser views the rasterizer skips by.
struct RefineTile {
  alignas(64) uint8_t pixel[kTileSize * kTileSize];  ///< tile_index() order: 0xFF sampled, 0 not
  uint16_t packets[kTileSize * kTileSize / kLanes];  ///< first lanes of the packets with a sampled pixel
  int npackets = 0;
  uint16_t rows4[kTileSize / 4];  ///< per row of 4x4 blocks: bit bx / 4 set when block (bx, by) has one
  static_assert(kTileSize / 4 <= 16, "rows4 holds one bit per 4x4 block column");

  /// Whether the 4x4 block holding tile-relative pixel (x, y) has a sampled pixel.
  bool block4(int x, int y) const { return rows4[y >> 2] >> (x >> 2) & 1u; }

  /// Whether a pixel of the tile-relative box [x0, x1] x [y0, y1] may be sampled (by
  /// 4x4 blocks): primitives elsewhere are skipped before any per-pixel work.
  bool any(int x0, int y0, int x1, int y1) const {
    const uint32_t cols = (2u << (x1 >> 2)) - (1u << (x0 >> 2));
    for (int by = y0 >> 2; by <= (y1 >> 2); ++by)
      if (rows4[by] & cols) return true;
    return false;
  }

  /// From width*height bytes (nonzero: sampled), for the tile at (x0, y0) of an image
  /// of the given size; false when no pixel of the tile is sampled.
  bool build(const uint8_t* image, int width, int height, int x0, int y0) {
    npackets = 0;
    std::memset(rows4, 0, sizeof rows4);
    const int w = std::min(kTileSize, width - x0), h = std::min(kTileSize, height - y0);
    const auto at = [&](int x, int y) { return x < w && y < h && image[size_t(y0 + y) * width + x0 + x] != 0; };
    // whether row y of the tile has a sampled pixel, eight bytes at a time
    const auto row_any = [&](int y) {
      const uint8_t* p = image + size_t(y0 + y) * width + x0;
      uint64_t m = 0;
      int x = 0;
      for (; x + 8 <= w; x += 8) {
        uint64_t v;
        std::memcpy(&v, p + x, 8);
        m |= v;
      }
      for (; x < w; ++x) m |= p[x];
      return m != 0;
    };
    // most tiles have no sampled pixel: all rows first, their loads independent;
    // bit y: row y has one
    static_assert(kTileSize <= 64, "one bit per row");
    uint64_t rows = 0;
    for (int y = 0; y < h; ++y) rows |= uint64_t(row_any(y)) << y;
    if (!rows) return false;  // (pixel[] left as it was: such a tile is not rendered)
    std::memset(pixel, 0, sizeof pixel);
    for (int y = 0; y < h; y += 2) {
      if (!(rows >> y & 3u)) continue;  // most row pairs
      for (int x = 0; x < w; x += 4) {
        if (x + 4 <= w) {  // the common case: nothing to sample in the packet
          uint32_t a, b = 0;
          std::memcpy(&a, image + size_t(y0 + y) * width + x0 + x, 4);
          if (y + 1 < h) std::memcpy(&b, image + size_t(y0 + y + 1) * width + x0 + x, 4);
          if (!(a | b)) continue;
        }
        uint8_t l[kLanes];
        bool any = false;
        for (int k = 0; k < kLanes; ++k) {
          l[k] = at(x + kLaneX[k], y + kLaneY[k]) ? 0xFF : 0;
          any |= l[k] != 0;
        }
        if (!any) continue;
        const int i = tile_index(x, y);
        std::memcpy(pixel + i, l, kLanes);
        rows4[y >> 2] = uint16_t(rows4[y >> 2] | 1u << (x >> 2));
        packets[npackets++] = uint16_t(i);
      }
    }
    return npackets > 0;
  }
};

/// TileBuffers::clear (and clear_vis when vis) of the whole tile, or with refine of
/// its sampled packets only.
inline void clear_tile(TileBuffers& tb, const ClearValues& cv, bool float_colour, bool vis, const RefineTile* refine) {
  if (refine) {
    tb.clear_packets(cv, float_colour, vis, refine->packets, refine->npackets);
    return;
  }
  tb.clear(cv, float_colour);
  if (vis) tb.clear_vis();
}

/// Writes the clear values into the part of the tile at (x0, y0) inside the target.
void fill_tile(const RenderTarget& target, const ClearValues& cv, int x0, int y0);

/// Copies the part of a finished tile at (x0, y0) that lies inside the target.
void write_tile(const TileBuffers& tb, const RenderTarget& target, int x0, int y0);

}  // namespace raster
