// cube_pass.h: rendering the world around a point into the six faces of a cube map.
//
// The cube pass renders the world around a centre into the six faces of a CubeMap's
// level 0, one raster::Frame per face, all faces as one parallel job, then builds
// the mip chain. Faces use cube_face_view/cube_face_proj (scenes/camera.h): image row
// 0 = t = 0, which mirrors the image, so every draw's cull mode is swapped. The env
// scene renders its reflections through it; tests render their own worlds.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "raster/pipeline.h"
#include "textures/cubemap.h"

namespace scenes {

/// Near and far planes of the cube faces' projection.
inline constexpr float kCubeNear = 0.1f, kCubeFar = 1000.f;

/// One cube face being drawn: the face's view-projection, the eye (the cube camera's
/// position) and the face's frame to draw into.
struct CubeFacePass {
  int face;
  glm::mat4 view_proj;
  glm::vec3 eye;
  raster::Frame& frame;
};
/// Cull mode of a cube-face draw for a draw that uses `main_pass` in a normal view:
/// back and front swap (cube_face_proj mirrors the image).
raster::CullMode cube_pass_cull(raster::CullMode main_pass);

/// The cube pass: for each face f with bit f of face_mask set, frames[f] targets level 0
/// of face f of cube, is cleared to clear, drawn into by draw(pass) (the faces
/// in parallel: draw must be safe to call concurrently for different faces) and
/// rendered (with options; face_backgrounds: each face starts from what its level 0
/// holds, filled by draw, as raster::FrameOptions::background), the faces as one parallel job; then mip levels
/// 1..last_level are built (last_level < 0: all), in the renderer's arena. alongside
/// (optional) runs concurrently with the faces' draws and rendering (the main view's
/// recording): it must touch neither the cube map nor the faces' frames.
void render_cube_pass(raster::Renderer& r, textures::CubeMap& cube, std::array<raster::Frame, 6>& frames,
                      glm::vec3 centre, uint32_t face_mask, int last_level, const raster::ClearValues& clear,
                      const raster::FrameOptions& options, bool face_backgrounds,
                      const std::function<void(const CubeFacePass&)>& draw,
                      const std::function<void()>& alongside = {});

}  // namespace scenes
