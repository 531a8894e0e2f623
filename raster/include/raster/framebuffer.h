// framebuffer.h: render targets, the per-tile buffers and the write-out.
//
// A frame renders into a RenderTarget: up to three caller-owned planes, row 0 on
// top. Each tile is rendered into small buffers that stay in cache (colour and
// depth, laid out packet by packet so that a packet is one vector load/store),
// cleared there, and copied to the target once when the tile is done. Depth is
// written out only when the target asks for it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "lanes/lanes.h"
#include "raster/check.h"
#include "raster/fixed_point.h"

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

/// byte = floor(clamp(v, 0, 1) * 255 + 0.5) in float, NaN -> 0 (docs/scenes.md, Clear colour and output); the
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
[[gnu::always_inline]] inline lanes::vint to_unorm8(const lanes::vfloat& v) {
  // max(v, 0) returns 0 for NaN (the second operand wins on x86 and in xsimd's
  // generic kernel), matching the scalar version.
  const lanes::vfloat c = xsimd::min(xsimd::max(v, lanes::vfloat(0.f)), lanes::vfloat(1.f));
  return xsimd::batch_cast<int32_t>(
      xsimd::fma(c, lanes::vfloat(255.f), lanes::vfloat(0.5f)));  // truncation = floor here
}
[[gnu::always_inline]] inline lanes::vint pack_rgba8(const lanes::vfloat& r, const lanes::vfloat& g,
                                                     const lanes::vfloat& b, const lanes::vfloat& a) {
  return to_unorm8(r) | (to_unorm8(g) << 8) | (to_unorm8(b) << 16) | (to_unorm8(a) << 24);
}

/// Packet layout, from the width: a packet of kLanes lanes is kPacketW x kPacketH
/// pixels, kLanes / 4 2x2 quads, quad q at (2 (q & 1), 2 (q >> 1)) and lane
/// 4 q + 2 dy + dx its pixel (dx, dy): 8 lanes are 4x2 pixels (two quads side by
/// side), 16 lanes 4x4 (two rows of two). The tile buffers hold the packets row-major
/// over the tile's kPacketW x kPacketH blocks, each packet's lanes in lane order.
inline constexpr int kPacketW = 4;
inline constexpr int kPacketH = lanes::kLanes / 4;
inline constexpr int kPacketShiftY = kPacketH == 4 ? 2 : 1;  // log2(kPacketH)
static_assert(kPacketH == 1 << kPacketShiftY && kTileSize % kPacketH == 0);

/// The lane of pixel (x, y) of a packet (x < kPacketW, y < kPacketH).
inline constexpr int packet_lane(int x, int y) { return ((x >> 1) + 2 * (y >> 1)) * 4 + (y & 1) * 2 + (x & 1); }

/// Index of pixel (x, y) of a tile in the packet-ordered tile buffers.
inline constexpr int tile_index(int x, int y) {
  RASTER_ASSERT(x >= 0 && x < kTileSize && y >= 0 && y < kTileSize);
  return ((y >> kPacketShiftY) * (kTileSize / 4) + (x >> 2)) * lanes::kLanes + packet_lane(x & 3, y & (kPacketH - 1));
}
/// tile_index() per lane.
inline lanes::vint tile_index(const lanes::vint& x, const lanes::vint& y) {
  using lanes::vint;
  vint i = ((y >> kPacketShiftY) * vint(kTileSize / 4) + (x >> 2)) * vint(lanes::kLanes) +
           ((x >> 1) & vint(1)) * vint(4) + (y & vint(1)) * vint(2) + (x & vint(1));
  if constexpr (kPacketH > 2) i = i + ((y >> 1) & vint(kPacketH / 2 - 1)) * vint(8);
  return i;
}

/// Pixel offsets of lane l within its packet, in the order tile_index() lays out.
inline constexpr auto kLaneX = [] {
  std::array<int, lanes::kLanes> a{};
  for (int l = 0; l < lanes::kLanes; ++l) a[size_t(l)] = 2 * ((l >> 2) & 1) + (l & 1);
  return a;
}();
inline constexpr auto kLaneY = [] {
  std::array<int, lanes::kLanes> a{};
  for (int l = 0; l < lanes::kLanes; ++l) a[size_t(l)] = 2 * (l >> 3) + ((l >> 1) & 1);
  return a;
}();

/// A tile-relative pixel.
struct TilePixel {
  int x, y;
};
/// The pixel of the first lane of the packet stored from index i0 (a multiple of
/// kLanes) on: the inverse of tile_index() for packets.
inline constexpr TilePixel packet_origin(int i0) {
  const int q = i0 / lanes::kLanes;  // packets are stored row-major over the tile's packet blocks
  return {q % (kTileSize / 4) * 4, q / (kTileSize / 4) * kPacketH};
}

/// The cache-resident buffers of one tile being rendered.
struct alignas(64) TileBuffers {
  uint32_t colour8[kTileSize * kTileSize];
  float depth[kTileSize * kTileSize];
  float colourf[4][kTileSize * kTileSize];  // used only for float colours (rgba32f or FrameOptions::float_colour)
  int32_t vis[kTileSize * kTileSize];       // deferred: visible triangle id, -1 none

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
      for (int i = i0; i < i0 + lanes::kLanes; ++i) {
        colour8[i] = c8;
        depth[i] = cv.depth;
        if (vis_too) vis[i] = -1;
      }
      if (float_colour)
        for (int c = 0; c < 4; ++c)
          for (int i = i0; i < i0 + lanes::kLanes; ++i) colourf[c][i] = cv.colour[c];
    }
  }
};

/// One bit per pixel of an image, kept tile by tile: kTileSize 64-bit words per
/// tile (word y: row y of the tile, bit x: its pixel x), tiles row by row, and a
/// flag per tile that is set when one of its bits is (update_tiles()). Bits outside
/// the image are 0. Adaptive supersampling's pixels to sample (SampleSums::refine):
/// a tile's mask is 512 bytes to read, and most tiles are skipped by their flag.
struct PixelMask {
  static_assert(kTileSize == 64, "one 64-bit word per tile row");
  int width = 0, height = 0, tiles_x = 0, tiles_y = 0;
  std::vector<uint64_t> rows;     ///< tiles_x * tiles_y * kTileSize words
  std::vector<uint8_t> tile_any;  ///< per tile: a bit of it is set

  /// An all-clear mask of an image of w x h pixels.
  void resize(int w, int h) {
    width = w, height = h;
    tiles_x = (w + kTileSize - 1) / kTileSize, tiles_y = (h + kTileSize - 1) / kTileSize;
    rows.assign(size_t(tiles_x) * tiles_y * kTileSize, 0);
    tile_any.assign(size_t(tiles_x) * tiles_y, 0);
  }
  /// The word of image row y in tile column tx.
  uint64_t& word(int tx, int y) { return rows[word_index(tx, y)]; }
  uint64_t word(int tx, int y) const { return rows[word_index(tx, y)]; }
  size_t word_index(int tx, int y) const { return (size_t(y / kTileSize) * tiles_x + tx) * kTileSize + y % kTileSize; }
  bool get(int x, int y) const { return word(x / kTileSize, y) >> (x % kTileSize) & 1u; }
  /// Sets the bit of pixel (x, y) (tile_any: update_tiles()); nothing outside the image.
  void set(int x, int y) {
    if (x >= 0 && x < width && y >= 0 && y < height) word(x / kTileSize, y) |= uint64_t(1) << (x % kTileSize);
  }
  /// Whether the planes have the sizes of a w x h image (resize(w, h)).
  bool fits(int w, int h) const {
    return width == w && height == h && tiles_x == (w + kTileSize - 1) / kTileSize &&
           tiles_y == (h + kTileSize - 1) / kTileSize && rows.size() == size_t(tiles_x) * tiles_y * kTileSize &&
           tile_any.size() == size_t(tiles_x) * tiles_y;
  }
  /// tile_any from the words.
  void update_tiles() {
    for (size_t t = 0; t < tile_any.size(); ++t) {
      uint64_t a = 0;
      for (int y = 0; y < kTileSize; ++y) a |= rows[t * kTileSize + size_t(y)];
      tile_any[t] = a != 0;
    }
  }
  /// From width*height bytes, nonzero = set.
  static PixelMask from_bytes(const uint8_t* bytes, int w, int h) {
    PixelMask m;
    m.resize(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (bytes[size_t(y) * w + x]) m.set(x, y);
    m.update_tiles();
    return m;
  }
};

namespace detail {
/// [n]: the eight lane bytes (0xFF / 0) of two rows of a packet (lanes 0..7: the
/// whole 4x2 packet of 8 lanes, or rows 0-1 and then 2-3 of a 4x4 one, whose lanes
/// 8..15 repeat the layout of 0..7 two rows down) whose upper row has the pixel bits
/// n & 15 and whose lower row n >> 4 (bit x: column x).
inline constexpr auto kPacketLanes = [] {
  struct Table {
    uint64_t v[256];
  } t{};
  for (int n = 0; n < 256; ++n)
    for (int l = 0; l < 8; ++l)
      if (n >> (kLaneY[size_t(l)] * 4 + kLaneX[size_t(l)]) & 1) t.v[n] |= uint64_t(0xFF) << (8 * l);
  return t;
}();
}  // namespace detail

/// The pixels of one tile that adaptive supersampling samples (TileContext::refine),
/// with the coarser views the rasterizer skips by.
struct RefineTile {
  alignas(64) uint8_t pixel[kTileSize * kTileSize];         ///< tile_index() order: 0xFF sampled, 0 not
  uint16_t packets[kTileSize * kTileSize / lanes::kLanes];  ///< first lanes of the packets with a sampled pixel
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

  /// From tile `tile` of the mask; false when no pixel of the tile is sampled (pixel[]
  /// then left as it was: such a tile is not rendered). Bits outside the image, if
  /// any, are not taken.
  bool build(const PixelMask& m, int tile) {
    npackets = 0;
    std::memset(rows4, 0, sizeof rows4);
    if (!m.tile_any[size_t(tile)]) return false;
    const uint64_t* r = m.rows.data() + size_t(tile) * kTileSize;
    const int w = std::min(kTileSize, m.width - tile % m.tiles_x * kTileSize);
    const int h = std::min(kTileSize, m.height - tile / m.tiles_x * kTileSize);
    const uint64_t inside = w >= kTileSize ? ~uint64_t(0) : (uint64_t(1) << w) - 1;
    std::memset(pixel, 0, sizeof pixel);
    for (int y = 0; y < h; y += kPacketH) {
      uint64_t row[kPacketH], any = 0;  // the packet's rows
      for (int k = 0; k < kPacketH; ++k) any |= row[k] = y + k < h ? r[y + k] & inside : 0;
      while (any) {  // the 4-pixel groups with a set bit, left to right
        const int x = __builtin_ctzll(any) & ~3;
        any &= ~(uint64_t(0xF) << x);
        const int i = tile_index(x, y);
        for (int k = 0; k < kPacketH; k += 2) {  // two rows = 8 lanes at a time
          const uint64_t bytes = detail::kPacketLanes.v[(row[k] >> x & 0xFu) | (row[k + 1] >> x & 0xFu) << 4];
          std::memcpy(pixel + i + 4 * k, &bytes, 8);
        }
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

/// Writes the clear values into the part of the tile at (x0, y0) inside the target
/// (the depth only, when colour is false).
void fill_tile(const RenderTarget& target, const ClearValues& cv, int x0, int y0, bool colour = true);

/// An RGBA8 image (rows stride texels apart) of a target's size.
struct Rgba8Image {
  const uint32_t* texels;
  int width, height;
  size_t stride;
};

/// Reads the colours of the tile at (x0, y0) of an image into tb.colour8 (the inverse
/// of write_tile's colour copy); pixels outside the image are left as they are.
void load_tile(TileBuffers& tb, const Rgba8Image& image, int x0, int y0);

/// Copies the tile at (x0, y0) of an image into the target's RGBA8 colours (the part
/// inside the target).
void copy_tile(const Rgba8Image& image, const RenderTarget& target, int x0, int y0);

/// Copies the part of a finished tile at (x0, y0) that lies inside the target.
void write_tile(const TileBuffers& tb, const RenderTarget& target, int x0, int y0);

}  // namespace raster
