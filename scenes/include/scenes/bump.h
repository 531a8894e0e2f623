// bump.h: the "bump" scene: texture mapping, normal mapping and parallax mapping on
// three planes, and each of the three alone on one plane filling the frame (the
// scenes "texture", "normal", "parallax"; docs/scenes.md).
#pragma once

#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "scenes/registry.h"
#include "scenes/scene.h"

namespace scenes {

/// Which planes the scene draws.
enum class BumpLayout {
  kThreePlanes,  ///< "bump": texture, normal and parallax mapping side by side at x = -20, 0, 20
  kTexture,      ///< "texture": one texture-mapped plane at the origin
  kNormal,       ///< "normal": one normal-mapped plane
  kParallax,     ///< "parallax": one parallax-mapped plane
};

struct BumpOptions : CommonOptions, TextureOptions {
  /// The layout's defaults: the camera at (0, 0, 40) for the three planes, (0, 0, 12)
  /// for one plane (it fills most of the frame).
  explicit BumpOptions(BumpLayout layout = BumpLayout::kThreePlanes);
  BumpLayout layout;
  std::string albedo;      ///< replaces the procedural albedo (any image file)
  std::string normal_map;  ///< replaces the procedural normal map
  std::string height_map;  ///< replaces the procedural height map
  // the material and light (shading::BumpUniforms; docs/scenes.md, Scene "bump")
  glm::vec3 light_position{10.f, 10.f, 20.f};
  float ambient = 0.2f;
  glm::vec3 diffuse{0.8f};
  glm::vec3 specular{0.5f};
  float shininess = 32.f;
  float parallax_scale = 0.04f, parallax_bias = -0.02f;
  /// "quad": parallax's dependent lookups at the quad derivatives of uv' (as a GPU);
  /// "analytic": at the derivatives of uv (faster on small triangles, a speed knob)
  std::string parallax_lod = "quad";
  void describe(ParamList& p);
  void validate() const;
};

/// The scene of options.layout. Throws std::runtime_error for an unreadable texture or
/// a texture size out of range.
std::unique_ptr<Scene> make_bump_scene(const BumpOptions& options = {});

/// albedo.png, normal.png and height.png, the textures the scene would use.
void bump_textures(const BumpOptions& options, std::vector<TextureImage>& out);

}  // namespace scenes
