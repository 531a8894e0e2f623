// Tile write-out (see framebuffer.h).
#include "raster/framebuffer.h"

#include <algorithm>


namespace raster {

namespace {
// Packet lanes in image order: row 0 is lanes 0 1 4 5, row 1 is lanes 2 3 6 7.
struct RowOrder {
  static constexpr uint32_t get(uint32_t i, uint32_t) { return (i & 1) | ((i & 2) << 1) | ((i & 4) >> 1); }
};
}  // namespace

void fill_tile(const RenderTarget& target, const ClearValues& cv, int x0, int y0) {
  const int w = std::min(kTileSize, target.width - x0);
  const int h = std::min(kTileSize, target.height - y0);
  const uint32_t c8 = pack_rgba8(cv.colour);
  for (int y = 0; y < h; ++y) {
    if (target.rgba8) std::fill_n(target.rgba8 + size_t(y0 + y) * target.rgba8_stride() + x0, w, c8);
    const size_t base = size_t(y0 + y) * target.width + x0;
    if (target.rgba32f && target.accumulate)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c) target.rgba32f[4 * (base + x) + c] += cv.colour[c];
    else if (target.rgba32f)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c) target.rgba32f[4 * (base + x) + c] = cv.colour[c];
    if (target.depth) std::fill_n(target.depth + base, w, cv.depth);
  }
}

void write_tile(const TileBuffers& tb, const RenderTarget& target, int x0, int y0) {
  const int w = std::min(kTileSize, target.width - x0);
  const int h = std::min(kTileSize, target.height - y0);
  if (target.rgba8) {
    const size_t stride8 = size_t(target.rgba8_stride());
    const auto perm = xsimd::make_batch_constant<vuint, RowOrder>();
    for (int py = 0; py < h; py += 2) {
      uint32_t* row0 = target.rgba8 + size_t(y0 + py) * stride8 + x0;
      uint32_t* row1 = py + 1 < h ? row0 + stride8 : nullptr;
      for (int px = 0; px < w; px += 4) {
        alignas(32) uint32_t lanes[kLanes];
        xsimd::swizzle(vuint::load_aligned(tb.colour8 + tile_index(px, py)), perm).store_aligned(lanes);
        const int n = std::min(4, w - px);
        if (n == 4) {  // constant sizes: one 16-byte store per row
          std::memcpy(row0 + px, lanes, 16);
          if (row1) std::memcpy(row1 + px, lanes + 4, 16);
        } else {
          std::memcpy(row0 + px, lanes, 4 * size_t(n));
          if (row1) std::memcpy(row1 + px, lanes + 4, 4 * size_t(n));
        }
      }
    }
  }
  if (target.rgba32f || target.depth) {
    // Packet by packet: lane l is pixel (px + kLaneX[l], py + kLaneY[l]).
    static constexpr int kLaneX[kLanes] = {0, 1, 0, 1, 2, 3, 2, 3};
    static constexpr int kLaneY[kLanes] = {0, 0, 1, 1, 0, 0, 1, 1};
    for (int py = 0; py < h; py += 2) {
      for (int px = 0; px < w; px += 4) {
        const int idx = tile_index(px, py);
        for (int l = 0; l < kLanes; ++l) {
          const int x = px + kLaneX[l], y = py + kLaneY[l];
          if (x >= w || y >= h) continue;
          const size_t o = size_t(y0 + y) * target.width + x0 + x;
          if (target.rgba32f) {
            float* d = target.rgba32f + 4 * o;
            if (target.accumulate)
              for (int c = 0; c < 4; ++c) d[c] += tb.colourf[c][idx + l];
            else
              for (int c = 0; c < 4; ++c) d[c] = tb.colourf[c][idx + l];
          }
          if (target.depth) target.depth[o] = tb.depth[idx + l];
        }
      }
    }
  }
}

}  // namespace raster
