// Tile write-out (see framebuffer.h).
#include "raster/framebuffer.h"

#include <algorithm>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace raster {

namespace {
// Packet lanes in image order (pixel (x, y) of the packet at y * 4 + x, row by row):
// image index j is lane packet_lane(j & 3, j >> 2), i.e. j with its bits 1 and 2
// swapped (8 lanes: row 0 is lanes 0 1 4 5, row 1 lanes 2 3 6 7; 16 lanes: rows 2
// and 3 the same plus 8), a permutation that is its own inverse.
struct RowOrder {
  static constexpr uint32_t get(uint32_t i, uint32_t) { return (i & 9) | ((i & 2) << 1) | ((i & 4) >> 1); }
};
static_assert([] {
  for (int j = 0; j < lanes::kLanes; ++j)
    if (int(RowOrder::get(uint32_t(j), 0)) != packet_lane(j & 3, j >> 2)) return false;
  return true;
}());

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
  const auto perm = xsimd::make_batch_constant<lanes::vuint, RowOrder>();  // its own inverse
  const int ys = first_row(y0);
  // image row y0 + y, x0 (y >= ys)
  const auto row = [&](int y) { return image.texels + size_t(y0 + y) * stride8 + x0; };
  for (int py = 0; py < h; py += kPacketH) {
    const int k0 = std::max(0, ys - py), rows = std::min(kPacketH, h - py);  // packet rows k0 .. rows - 1
    for (int px = 0; px < w; px += kPacketW) {
      uint32_t* dst = tb.colour8 + tile_index(px, py);
      alignas(64) uint32_t buf[lanes::kLanes];
      if (k0 == 0 && rows == kPacketH && px + 4 <= w) {  // a whole packet: 16-byte rows
        for (int k = 0; k < kPacketH; ++k) std::memcpy(buf + 4 * k, row(py + k) + px, 16);
        xsimd::swizzle(lanes::vuint::load_aligned(buf), perm).store_aligned(dst);
        continue;
      }
      lanes::vuint::load_aligned(dst).store_aligned(buf);  // what lies outside stays
      const int n = std::min(4, w - px);
      for (int k = k0; k < rows; ++k) std::memcpy(buf + 4 * k, row(py + k) + px, 4 * size_t(n));
      xsimd::swizzle(lanes::vuint::load_aligned(buf), perm).store_aligned(dst);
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
    const auto perm = xsimd::make_batch_constant<lanes::vuint, RowOrder>();
    // image row y0 + y, x0 (y >= ys)
    const auto row = [&](int y) { return target.rgba8 + size_t(y0 + y) * stride8 + x0; };
    for (int py = 0; py < h; py += kPacketH) {
      const int k0 = std::max(0, ys - py), rows = std::min(kPacketH, h - py);  // packet rows k0 .. rows - 1
      for (int px = 0; px < w; px += kPacketW) {
        alignas(64) uint32_t buf[lanes::kLanes];
        xsimd::swizzle(lanes::vuint::load_aligned(tb.colour8 + tile_index(px, py)), perm).store_aligned(buf);
        const int n = std::min(4, w - px);
        if (n == 4) {  // constant sizes: one 16-byte store per row
          for (int k = k0; k < rows; ++k) std::memcpy(row(py + k) + px, buf + 4 * k, 16);
        } else {
          for (int k = k0; k < rows; ++k) std::memcpy(row(py + k) + px, buf + 4 * k, 4 * size_t(n));
        }
      }
    }
  }
#if defined(__AVX2__)
  if ((target.rgba32f || target.depth) && kPacketH == 2) {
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
    for (int py = 0; py < h; py += kPacketH) {
      for (int px = 0; px < w; px += kPacketW) {
        const int idx = tile_index(px, py);
        for (int l = 0; l < lanes::kLanes; ++l) {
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
