// env.h: the "env" scene's extra controls: its work-saving skips (each can be turned
// off; every skip leaves the image byte-identical), per-frame statistics, and the cube
// pass as a reusable function (tests render their own worlds through it).
//
// The cube pass renders the world around the sphere's centre into the six faces of a
// CubeMap's level 0, one raster::Frame per face, all faces as one parallel job, then
// builds the mip chain. Faces use cubeFaceView/cubeFaceProj (scenes/camera.h): image
// row 0 = t = 0, which mirrors the image, so every draw's cull mode is swapped.
#pragma once

#include <array>
#include <functional>
#include <memory>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "raster/pipeline.h"
#include "scenes/scene.h"
#include "textures/cubemap.h"

namespace scenes {

/// Work the env scene may skip. (b) and (c) are off by default: in this scene every
/// view of the sphere shows its rim, where the LOD reaches the last level, so they
/// never find a face or level to skip and their feedback pass is pure overhead.
struct EnvSkips {
  /// (a) no cube pass while the sphere's bounding sphere is outside the view frustum.
  bool frustum = true;
  /// (b) render only the cube faces that the sphere's fragments can read (found by a
  /// feedback pass, shading/env.h EnvFeedbackProgram).
  bool faces = false;
  /// (c) build only the mip levels up to the highest one the fragments can read.
  bool mips = false;
  /// Test aid: fill the skipped faces and unbuilt levels with magenta, so that a read
  /// of skipped data cannot go unnoticed (it is stale data otherwise).
  bool poison = false;
  /// Not a skip but a fast path of the cube pass (on by default): the sky box face a
  /// cube face looks at, parallel to its image plane, is resampled into the face as a
  /// background (textures::resampleCubeFace: one level pair per face, rows filtered
  /// once) instead of drawn, where the background is proven to be what the drawn
  /// face would leave (the objects drawn before the sky lie inside the box, the
  /// camera too, and the face is within the far plane). Not byte-identical: the
  /// face coordinates are exact instead of interpolated per pixel, which moves 1/255
  /// on at most 0.04 % of the image's pixels (tests/scenes_env_test.cpp); the default
  /// env image differs from the drawn one, and from earlier versions, by that. Off
  /// draws every box face.
  bool resampleSky = true;
  /// (d) the main view's sky box, which depends only on the camera, the projection,
  /// the target's size and the frame's options (the sky and the sampler are the
  /// scene's), is rendered alone once and kept; while those stay the same (a still
  /// camera, as the scene's) later frames take it as their background
  /// (raster::FrameOptions::background) and draw no sky, where that is proven to be
  /// the drawn image (as for resampleSky) and the frame can have a background (8-bit
  /// colour, no sample offsets). The same bytes (tested).
  bool reuseSky = true;
};

/// What the env scene did in its last frame.
struct EnvFrameStats {
  bool cubePass = false;  ///< the cube pass ran
  int facesRendered = 0;  ///< cube faces rendered (0..6)
  int levelsBuilt = 0;    ///< mip levels built above level 0
  uint32_t faceMask = 0;  ///< bit f: face f rendered
  int cubeSize = 0;       ///< face size rendered (SceneOptions::cube_size unless adaptive_cube)
  bool skyFromCache = false;  ///< the main view's sky came from the kept one (EnvSkips::reuseSky)
  bool skyRendered = false;   ///< ... which this frame rendered (first frame, or settings changed)
  int facesResampled = 0;     ///< cube faces whose sky was resampled (EnvSkips::resampleSky)
};

/// The env scene; SceneOptions: helpers, sky_dir (loaded with textures::loadCubeMap;
/// otherwise the procedural desert sky of texture_size), cube_size.
/// Throws std::runtime_error for an unusable cube_size or sky directory.
std::unique_ptr<Scene> make_env_scene(const SceneOptions& options);

/// Sets the skips of an env scene. Throws std::invalid_argument for another scene.
void setEnvSkips(Scene& envScene, const EnvSkips& skips);
/// The statistics of an env scene's last frame. Throws std::invalid_argument for
/// another scene.
EnvFrameStats envFrameStats(const Scene& envScene);

/// One cube face being drawn: the face's view-projection, the eye (the cube camera's
/// position) and the face's frame to draw into.
struct CubeFacePass {
  int face;
  glm::mat4 viewProj;
  glm::vec3 eye;
  raster::Frame& frame;
};
/// Cull mode of a cube-face draw for a draw that uses `mainPass` in a normal view:
/// back and front swap (cubeFaceProj mirrors the image).
raster::CullMode cubePassCull(raster::CullMode mainPass);

/// The cube pass: for each face f with bit f of faceMask set, frames[f] targets level 0
/// of face f of cube, is cleared to clear_values(), drawn into by draw(pass) (the faces
/// in parallel: draw must be safe to call concurrently for different faces) and
/// rendered (with options; faceBackgrounds: each face starts from what its level 0
/// holds, filled by draw, as raster::FrameOptions::background), the faces as one parallel job; then mip levels
/// 1..lastLevel are built (lastLevel < 0: all), in the renderer's arena. alongside
/// (optional) runs concurrently with the faces' draws and rendering (the main view's
/// recording): it must touch neither the cube map nor the faces' frames.
void renderCubePass(raster::Renderer& r, textures::CubeMap& cube, std::array<raster::Frame, 6>& frames,
                    glm::vec3 centre, uint32_t faceMask, int lastLevel, const raster::FrameOptions& options,
                    bool faceBackgrounds, const std::function<void(const CubeFacePass&)>& draw,
                    const std::function<void()>& alongside = {});

/// Test helper: a cube map of size x size rendered by renderCubePass at the origin,
/// from six walls (quads facing the centre, 10 units away along each axis, colours in
/// face order) each with a marker quad (half the wall's colour) over the quadrant of
/// the wall towards +u, +v (from 1 unit off the axis, to keep the axis itself clear), where (u, v) are the wall's two other axes in x, y, z order
/// (+X wall: +y, +z; +Y wall: +x, +z; +Z wall: +x, +y). Level 0 only is meaningful.
textures::CubeMap renderWallCube(raster::Renderer& r, int size, const std::array<glm::vec3, 6>& colours);

}  // namespace scenes
