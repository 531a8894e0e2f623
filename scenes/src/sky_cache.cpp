// The kept sky of the env scene's main view (see sky_cache.h).
#include "sky_cache.h"

#include "scenes/scene.h"

namespace scenes {

bool SkyCache::update(raster::Renderer& r, const glm::mat4& vp, const raster::RenderTarget& target,
                      const raster::FrameOptions& o, const raster::ClearValues& clear,
                      const std::function<void(raster::Frame&)>& draw) {
  // (the size twice: the frame reads width x height texels of it)
  if (valid_ && vp_ == vp && width_ == target.width && height_ == target.height &&
      texels_.size() == size_t(target.width) * size_t(target.height) && derivative_scale_ == o.derivative_scale &&
      shading_ == o.shading)
    return false;
  valid_ = false;
  texels_.assign(size_t(target.width) * size_t(target.height), 0u);
  frame_.begin(raster::RenderTarget{target.width, target.height, texels_.data(), nullptr, nullptr}, clear, o);
  draw(frame_);
  frame_.render(r);
  vp_ = vp, width_ = target.width, height_ = target.height;
  derivative_scale_ = o.derivative_scale, shading_ = o.shading;
  valid_ = true;
  return true;
}

}  // namespace scenes
