// quality.h: supersampling and the reference renderer, around any scene.
//
// A frame with N = n*n samples per pixel is n*n renders of the scene, each with
// the sample positions moved by a stratified offset (one jittered point per cell
// of an n x n grid over the pixel, the same offsets for every pixel, from a fixed
// seed), whose float colours are averaged: a box filter over the pixel. Texture
// derivatives are scaled by 1/n so filters match the sample spacing. The
// reference quality shades every sample through the programs' double-precision
// scalar instance (exact powers and normalizations, per-sample filtering).
#pragma once

#include <cstdint>
#include <functional>

#include "scenes/output.h"
#include "scenes/scene.h"

namespace scenes {

struct QualitySettings {
  int spp = 1;             ///< samples per pixel, a square: 1, 4, 9, 16, ...
  bool reference = false;  ///< double-precision scalar shading
  raster::FrameOptions::Shading shading = raster::FrameOptions::Shading::kAuto;
  /// Adaptive supersampling (with spp > 1): the 1-sample image first, then spp samples
  /// only in the pixels that image shows contrast at (refine_mask with
  /// adaptive_threshold); every other pixel keeps its centre sample.
  bool adaptive = false;
  int adaptive_threshold = 4;  ///< in 1/255 steps (0..510), see refine_mask
  /// Called after each batch of samples with (samples done, spp), if set.
  std::function<void(int, int)> progress;
};

/// The pixels adaptive supersampling samples: out[y * width + x] = 1 when the
/// RGBA8 image (rows `stride` pixels apart) bends at (x, y) by more than `threshold`:
/// |a + b - 2 c| > threshold for the pixel's value c in R, G or B and its two
/// neighbours a, b along the row, the column or a diagonal (edge pixels repeated at
/// the image's border); else 0. The box filter of a pixel equals its centre sample
/// where the image is linear across it (a ramp, a magnified bilinear texture) and
/// differs where it bends or jumps: edges, lines, band boundaries, minified detail.
void refine_mask(const uint32_t* rgba8, int width, int height, int stride, int threshold, uint8_t* out);

/// Whether n is a perfect square >= 1 (valid spp).
bool valid_spp(int n);

/// Renders the scene at time t into out with the given quality: with spp > 1 the
/// samples are recorded as frames (up to 16 at a time) and averaged tile by tile in cache
/// (raster::Frame::render_samples); out's float planes, if any, receive the average.
/// Throws std::invalid_argument for an invalid spp.
void render_quality(Scene& scene, raster::Renderer& r, FrameImage& out, double t, const QualitySettings& q);

}  // namespace scenes
