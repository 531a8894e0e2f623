// options.h: what a caller sets: per draw (DrawState), per frame (FrameOptions),
// per tile when supersampling (TileSample, SampleSums), and what a frame counts.
#pragma once

#include <cstdint>

#include "raster/framebuffer.h"
#include "raster/setup.h"

namespace raster {

/// Depth/colour variants of the tile kernels (compile-time).
struct DepthOps {
  bool test = true;  // LESS-OR-EQUAL
  bool write = true;
};

/// Fixed state of one draw call.
struct DrawState {
  CullMode cull = CullMode::kBack;
  DepthOps depth{};
  /// Lines: box-filtered across their width, two pixels per step blended by
  /// coverage (see raster_line), instead of GL's aliased 1-pixel lines.
  bool smooth_lines = false;
};

/// Sums carried across Frame::render_samples calls, for more samples than are recorded
/// at once: each call adds its samples to the sums of the earlier ones.
struct SampleSums {
  float* rgba = nullptr;  ///< width*height*4 float sums, interleaved (needed unless one call)
  bool add = false;       ///< start from rgba's sums (an earlier call's samples)
  bool resolve = true;    ///< the last call: write the average of `count` to the target
  int count = 0;          ///< samples over all calls (0: this call's)
  /// Adaptive supersampling: the pixels to sample, a mask of the target's size (its
  /// tile_any up to date). Only these pixels are rasterized, shaded and, at the
  /// resolve, written (colour planes only); every other pixel of the target keeps
  /// what it holds (the 1-sample image), and tiles without such a pixel are not
  /// rendered at all. Null: every pixel. With sums carried across calls, rgba holds
  /// meaningful sums at these pixels only.
  const PixelMask* refine = nullptr;
};

/// Counters of a frame's input (summed over draws).
struct FrameCounters {
  int64_t triangles = 0;   ///< triangles submitted
  int64_t non_finite = 0;  ///< dropped: a vertex with NaN or Inf in clip space
  int64_t clipped = 0;     ///< triangles that needed clipping
  int64_t rasterized = 0;  ///< set-up triangles after clipping and culling
  int64_t lines = 0;       ///< line segments submitted
};

/// Frame-wide quality settings.
struct FrameOptions {
  /// Shade through the programs' double-precision scalar instance (where they have
  /// one), one fragment at a time: the reference renderer's mode.
  bool reference = false;
  /// Scale of the derivatives handed to fragment(): 1 / sqrt(samples per pixel)
  /// when supersampling, so that texture filters match the sample spacing (and
  /// smooth lines their footprint; values outside (0, 1] are taken as 1 there).
  float derivative_scale = 1.f;
  /// Shade into the tiles' float colour planes even when the target has no
  /// rgba32f: what Frame::render_samples averages.
  bool float_colour = false;
  /// Deferred shading: rasterize every triangle of a tile first, recording the
  /// visible triangle per pixel, then shade each visible pixel once, in full packets.
  /// The image is byte-identical to forward shading (tested); deferred is faster
  /// where triangles are small (forward shades whole 4x2 packets per triangle),
  /// forward where they are large (no visibility pass). kAuto picks per draw from
  /// the mean bounding-box area of its triangles.
  enum class Shading : uint8_t { kAuto, kForward, kDeferred };
  Shading shading = Shading::kAuto;
  /// Triangles binned with conservative boxes (setup_triangle): the frame can then
  /// also be rendered at samples away from the pixel centres (Frame::render_offsets).
  /// The image at the centres is the same; the larger boxes can tip kAuto shading
  /// from forward to deferred (the same bytes) and count triangles between pixel
  /// centres as rasterized.
  bool sample_offsets = false;
  /// A background: tiles start from this RGBA8 image of the target's size (rows
  /// background_stride texels apart, 0: the width) instead of the clear colour (the
  /// clear depth still applies), and tiles no draw touches are copied from it. It may
  /// be the target's own colour buffer, filled beforehand (nothing is copied then; the
  /// strides must agree). Only for frames of 8-bit colour without sample offsets,
  /// rendered with render() or render_frames(); begin() refuses it otherwise.
  const uint32_t* background = nullptr;
  int background_stride = 0;
  /// The target's rows run with GL's window y (row 0 the bottom, as in a pass whose
  /// projection mirrors y: the cube faces), not against it (row 0 the top of an image).
  /// GL's rules are stated in window coordinates: a line exactly between two rows then
  /// takes the smaller row instead of the larger (lines.h).
  bool rows_up = false;
};

/// How one tile is sampled (Frame::shade_tile): which pixels, and where in them.
struct TileSample {
  const RefineTile* refine = nullptr;  ///< TileContext::refine (null: every pixel)
  int32_t x = 0, y = 0;                ///< TileContext::sample_x, sample_y
  float derivative_scale = 0.f;        ///< 0: the frame's (FrameOptions)
  bool float_colour = false;           ///< shade float colours too (TileContext::float_colour)
};

/// FrameOptions::Shading::kAuto defers a draw whose triangles' bounding boxes
/// average less than this many pixels.
inline constexpr int kAutoDeferredArea = 256;

}  // namespace raster
