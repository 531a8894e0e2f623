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

#include <functional>

#include "scenes/output.h"
#include "scenes/scene.h"

namespace scenes {

struct QualitySettings {
  int spp = 1;             ///< samples per pixel, a square: 1, 4, 9, 16, ...
  bool reference = false;  ///< double-precision scalar shading
  raster::FrameOptions::Shading shading = raster::FrameOptions::Shading::kAuto;
  /// Called after each batch of samples with (samples done, spp), if set.
  std::function<void(int, int)> progress;
};

/// Whether n is a perfect square >= 1 (valid spp).
bool valid_spp(int n);

/// Renders the scene at time t into out with the given quality: with spp > 1 the
/// samples are recorded as frames (up to 16 at a time) and averaged tile by tile in cache
/// (raster::Frame::render_samples); out's float planes, if any, receive the average.
/// Throws std::invalid_argument for an invalid spp.
void render_quality(Scene& scene, raster::Renderer& r, FrameImage& out, double t, const QualitySettings& q);

}  // namespace scenes
