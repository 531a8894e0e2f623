// tile.h: the tile being rendered and the packets it is walked in.
//
// Every stage after binning works on one kTileSize x kTileSize tile held in cache
// (framebuffer.h: TileBuffers, tile_index): a TileContext says where the tile is,
// how its pixels are sampled (the sample offset and derivative scale of
// supersampling, the pixels adaptive supersampling refines) and where deferred
// shading keeps its state. Packets are lanes::kLanes pixels of 2x2 quads, 4x2 or
// 4x4 (framebuffer.h: kPacketH, kLaneX/kLaneY); the lane offsets below are that
// layout as lane vectors.
#pragma once

#include <algorithm>
#include <cstdint>

#include "lanes/lanes.h"
#include "raster/framebuffer.h"
#include "raster/setup.h"

namespace raster {

struct DeferredTile;

/// The tile being rendered.
struct TileContext {
  TileBuffers* tb;
  int x0, y0;                    // tile origin in the image
  int x1, y1;                    // last pixel of the tile inside the image (inclusive)
  float derivative_scale = 1.f;  // multiplies the derivatives given to fragment()
  DeferredTile* deferred = nullptr;
  /// When set, only these pixels are rasterized (adaptive supersampling), as if the
  /// others were outside every primitive; blocks without one are skipped whole.
  const RefineTile* refine = nullptr;
  /// Where each pixel is sampled, in sub-pixel steps (1/256 pixel) from its centre,
  /// each in [-128, 127]: the samples of supersampling from one recorded frame
  /// (Frame::render_offsets; its triangles set up with conservative boxes).
  int32_t sample_x = 0, sample_y = 0;
  /// Shade float colours too, whatever the draw's target (the samples that
  /// Frame::render_offsets sums).
  bool float_colour = false;
  /// The sample point's offset within the pixel in pixels: 0.5 at the centre.
  float cx() const { return 0.5f + float(sample_x) * (1.f / kSubPixel); }
  float cy() const { return 0.5f + float(sample_y) * (1.f / kSubPixel); }
};

/// A primitive's bounding box cut to the tile, tile-relative, inclusive.
struct TileRegion {
  int x0, y0, x1, y1;
  /// Whether it holds a pixel that is drawn (every pixel unless TileContext::refine).
  bool drawn(const TileContext& tc) const {
    return x0 <= x1 && y0 <= y1 && (!tc.refine || tc.refine->any(x0, y0, x1, y1));
  }
};
inline TileRegion tile_region(const EdgeSetup& e, const TileContext& tc) {
  return {std::max(e.minx, tc.x0) - tc.x0, std::max(e.miny, tc.y0) - tc.y0, std::min(e.maxx, tc.x1) - tc.x0,
          std::min(e.maxy, tc.y1) - tc.y0};
}

namespace detail {

[[gnu::always_inline]] inline const lanes::vfloat& lane_dx() {
  static const lanes::vfloat v = [] {
    alignas(64) float a[lanes::kLanes];
    for (int i = 0; i < lanes::kLanes; ++i) a[i] = float(kLaneX[i]);
    return lanes::vfloat::load_aligned(a);
  }();
  return v;
}
[[gnu::always_inline]] inline const lanes::vfloat& lane_dy() {
  static const lanes::vfloat v = [] {
    alignas(64) float a[lanes::kLanes];
    for (int i = 0; i < lanes::kLanes; ++i) a[i] = float(kLaneY[i]);
    return lanes::vfloat::load_aligned(a);
  }();
  return v;
}
[[gnu::always_inline]] inline const lanes::vint& lane_index() {  // 0, 1, ..., lanes::kLanes - 1
  static const lanes::vint v = [] {
    alignas(64) int32_t a[lanes::kLanes];
    for (int i = 0; i < lanes::kLanes; ++i) a[i] = i;
    return lanes::vint::load_aligned(a);
  }();
  return v;
}
[[gnu::always_inline]] inline const lanes::vint& lane_dxi() {
  static const lanes::vint v = [] {
    alignas(64) int32_t a[lanes::kLanes];
    for (int i = 0; i < lanes::kLanes; ++i) a[i] = int32_t(kLaneX[i]);
    return lanes::vint::load_aligned(a);
  }();
  return v;
}
[[gnu::always_inline]] inline const lanes::vint& lane_dyi() {
  static const lanes::vint v = [] {
    alignas(64) int32_t a[lanes::kLanes];
    for (int i = 0; i < lanes::kLanes; ++i) a[i] = int32_t(kLaneY[i]);
    return lanes::vint::load_aligned(a);
  }();
  return v;
}

}  // namespace detail

}  // namespace raster
