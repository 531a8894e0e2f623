// toon.h: the "toon" scene: a rotating torus in four toon bands, with the grid
// and axes helpers (docs/scenes.md).
#pragma once

#include <glm/vec3.hpp>
#include <memory>

#include "scenes/scene.h"
#include "shading/toon.h"

namespace scenes {

struct ToonOptions : CommonOptions {
  ToonOptions();                   ///< camera at (0, 0, 5), the torus turning at (-0.5, 0.5, 0) rad/s
  glm::vec3 light{1.f, 1.f, 1.f};  ///< towards the light (normalized where used)
  shading::ToonBands bands;        ///< thresholds (descending) and colours of the four bands
  void describe(ParamList& p);
  void validate() const;
};

std::unique_ptr<Scene> make_toon_scene(const ToonOptions& options = {});

}  // namespace scenes
