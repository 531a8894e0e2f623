// sky_cache.h: the main view's sky box, rendered alone once and kept.
//
// The env scene's sky depends only on the camera's view-projection, the target's
// size and the frame's options (the sky and its sampler are the scene's). While
// those stay the same (a still camera, as the scene's), later frames take the kept
// image as their background (raster::FrameOptions::background) and draw no sky;
// the scene decides where that is the drawn image (EnvSkips::reuse_sky).
#pragma once

#include <cstdint>
#include <functional>
#include <glm/mat4x4.hpp>
#include <vector>

#include "raster/pipeline.h"

namespace scenes {

class SkyCache {
 public:
  /// Makes the cache hold the sky as draw(frame) records it for view-projection vp
  /// into a target of that size with these options (their derivative scale sets the
  /// LOD); rendered only when any of them changed. True when it was rendered. A
  /// frame recorded with the kept sky reads it when rendered: it must be rendered
  /// before the cache is updated with another key.
  bool update(raster::Renderer& r, const glm::mat4& vp, const raster::RenderTarget& target,
              const raster::FrameOptions& options, const raster::ClearValues& clear,
              const std::function<void(raster::Frame&)>& draw);
  /// The kept sky: width x height texels, rows packed.
  const uint32_t* texels() const { return texels_.data(); }

 private:
  bool valid_ = false;
  glm::mat4 vp_{0.f};
  int width_ = 0, height_ = 0;
  float derivative_scale_ = 0.f;
  raster::FrameOptions::Shading shading_{};
  std::vector<uint32_t> texels_;
  raster::Frame frame_;
};

}  // namespace scenes
