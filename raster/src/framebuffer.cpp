// Tile write-out (see framebuffer.h).
#include "raster/framebuffer.h"

#include <algorithm>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace raster {

namespace {
// Packet lanes in image order: row 0 is lanes 0 1 4 5, row 1 is lanes 2 3 6 7.
struct RowOrder {
  static constexpr uint32_t get(uint32_t i, uint32_t) { return (i & 1) | ((i & 2) << 1) | ((i & 4) >> 1); }
};

// A tile's first row inside the image: 1 for the top tiles of a grid that starts a
// row above it (Frame::row_offset), else 0.
int first_row(int y0) { return y0 < 0 ? -y0 : 0; }
}  // namespace

void fill_tile(const RenderTarget& target, const ClearValues& cv, int x0, int y0, bool colour) {
  const int w = std::min(kTileSize, target.width - x0);
  const int h = std::min(kTileSize, target.height - y0);
  const uint32_t c8 = pack_rgba8(cv.colour);
  for (int y = first_row(y0); y < h; ++y) {
    if (!colour) {
      if (target.depth) std::fill_n(target.depth + size_t(y0 + y) * target.width + x0, w, cv.depth);
      continue;
    }
    if (target.rgba8) std::fill_n(target.rgba8 + size_t(y0 + y) * target.rgba8_stride() + x0, w, c8);
    const size_t base = size_t(y0 + y) * target.width + x0;
    if (target.rgba32f)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c) target.rgba32f[4 * (base + x) + c] = cv.colour[c];
    if (target.depth) std::fill_n(target.depth + base, w, cv.depth);
  }
}

void load_tile(TileBuffers& tb, const Rgba8Image& image, int x0, int y0) {
  const int w = std::min(kTileSize, image.width - x0);
  const int h = std::min(kTileSize, image.height - y0);
  const size_t stride8 = image.stride;
  const auto perm = xsimd::make_batch_constant<vuint, RowOrder>();  // its own inverse
  const int ys = first_row(y0);
  for (int py = 0; py < h; py += 2) {
    const uint32_t* row0 = py >= ys ? image.texels + size_t(y0 + py) * stride8 + x0 : nullptr;
    const uint32_t* row1 = py + 1 < h ? image.texels + size_t(y0 + py + 1) * stride8 + x0 : nullptr;
    for (int px = 0; px < w; px += 4) {
      uint32_t* dst = tb.colour8 + tile_index(px, py);
      if (row0 && row1 && px + 4 <= w) {  // a whole packet: two 16-byte rows
        alignas(32) uint32_t lanes[kLanes];
        std::memcpy(lanes, row0 + px, 16);
        std::memcpy(lanes + 4, row1 + px, 16);
        xsimd::swizzle(vuint::load_aligned(lanes), perm).store_aligned(dst);
        continue;
      }
      alignas(32) uint32_t lanes[kLanes];
      vuint::load_aligned(dst).store_aligned(lanes);  // what lies outside stays
      const int n = std::min(4, w - px);
      if (row0) std::memcpy(lanes, row0 + px, 4 * size_t(n));
      if (row1) std::memcpy(lanes + 4, row1 + px, 4 * size_t(n));
      xsimd::swizzle(vuint::load_aligned(lanes), perm).store_aligned(dst);
    }
  }
}

void copy_tile(const Rgba8Image& image, const RenderTarget& target, int x0, int y0) {
  const int w = std::min(kTileSize, target.width - x0);
  const int h = std::min(kTileSize, target.height - y0);
  for (int y = first_row(y0); y < h; ++y)
    std::memcpy(target.rgba8 + size_t(y0 + y) * size_t(target.rgba8_stride()) + x0,
                image.texels + size_t(y0 + y) * image.stride + x0, 4 * size_t(w));
}

void write_tile(const TileBuffers& tb, const RenderTarget& target, int x0, int y0) {
  const int w = std::min(kTileSize, target.width - x0);
  const int h = std::min(kTileSize, target.height - y0);
  const int ys = first_row(y0);
  if (target.rgba8) {
    const size_t stride8 = size_t(target.rgba8_stride());
    const auto perm = xsimd::make_batch_constant<vuint, RowOrder>();
    for (int py = 0; py < h; py += 2) {
      uint32_t* row0 = py >= ys ? target.rgba8 + size_t(y0 + py) * stride8 + x0 : nullptr;
      uint32_t* row1 = py + 1 < h ? target.rgba8 + size_t(y0 + py + 1) * stride8 + x0 : nullptr;
      for (int px = 0; px < w; px += 4) {
        alignas(32) uint32_t lanes[kLanes];
        xsimd::swizzle(vuint::load_aligned(tb.colour8 + tile_index(px, py)), perm).store_aligned(lanes);
        const int n = std::min(4, w - px);
        if (n == 4) {  // constant sizes: one 16-byte store per row
          if (row0) std::memcpy(row0 + px, lanes, 16);
          if (row1) std::memcpy(row1 + px, lanes + 4, 16);
        } else {
          if (row0) std::memcpy(row0 + px, lanes, 4 * size_t(n));
          if (row1) std::memcpy(row1 + px, lanes + 4, 4 * size_t(n));
        }
      }
    }
  }
#if defined(__AVX2__)
  if ((target.rgba32f || target.depth) && kLanes == 8) {
    // Packet by packet: the lanes permuted to row order (row 0 = x 0..3 in the low
    // half), then each row's four pixels transposed to RGBA and stored as 64 bytes.
    const __m256i perm = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
    for (int py = 0; py < h; py += 2) {
      for (int px = 0; px < w; px += 4) {
        const int idx = tile_index(px, py);
        const int n = std::min(4, w - px), rows = std::min(2, h - py);
        __m256 c[4] = {};
        if (target.rgba32f)
          for (int k = 0; k < 4; ++k) c[k] = _mm256_permutevar8x32_ps(_mm256_load_ps(tb.colourf[k] + idx), perm);
        const __m256 z = _mm256_permutevar8x32_ps(_mm256_load_ps(tb.depth + idx), perm);
        for (int row = 0; row < rows; ++row) {
          if (py + row < ys) continue;
          const size_t o = size_t(y0 + py + row) * target.width + x0 + px;
          if (target.rgba32f) {
            __m128 r = row ? _mm256_extractf128_ps(c[0], 1) : _mm256_castps256_ps128(c[0]);
            __m128 g = row ? _mm256_extractf128_ps(c[1], 1) : _mm256_castps256_ps128(c[1]);
            __m128 b = row ? _mm256_extractf128_ps(c[2], 1) : _mm256_castps256_ps128(c[2]);
            __m128 a = row ? _mm256_extractf128_ps(c[3], 1) : _mm256_castps256_ps128(c[3]);
            _MM_TRANSPOSE4_PS(r, g, b, a);  // now pixel 0..3, each RGBA
            alignas(16) float px4[16];
            _mm_store_ps(px4, r), _mm_store_ps(px4 + 4, g), _mm_store_ps(px4 + 8, b), _mm_store_ps(px4 + 12, a);
            std::memcpy(target.rgba32f + 4 * o, px4, sizeof(float) * 4 * size_t(n));
          }
          if (target.depth) {
            alignas(16) float d4[4];
            _mm_store_ps(d4, row ? _mm256_extractf128_ps(z, 1) : _mm256_castps256_ps128(z));
            std::memcpy(target.depth + o, d4, sizeof(float) * size_t(n));
          }
        }
      }
    }
    return;
  }
#endif
  if (target.rgba32f || target.depth) {
    // Packet by packet: lane l is pixel (px + kLaneX[l], py + kLaneY[l]).
    for (int py = 0; py < h; py += 2) {
      for (int px = 0; px < w; px += 4) {
        const int idx = tile_index(px, py);
        for (int l = 0; l < kLanes; ++l) {
          const int x = px + kLaneX[l], y = py + kLaneY[l];
          if (x >= w || y >= h || y < ys) continue;
          const size_t o = size_t(y0 + y) * target.width + x0 + x;
          if (target.rgba32f) {
            float* d = target.rgba32f + 4 * o;
            for (int c = 0; c < 4; ++c) d[c] = tb.colourf[c][idx + l];
          }
          if (target.depth) target.depth[o] = tb.depth[idx + l];
        }
      }
    }
  }
}

}  // namespace raster
