// env.h: the "env" scene's extra controls: its work-saving skips (each can be turned
// off; every skip leaves the image byte-identical) and per-frame statistics. The cube
// pass it renders its reflections with is scenes/cube_pass.h; the main view's kept sky
// is src/sky_cache.h.
#pragma once

#include <array>
#include <functional>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <string>

#include "raster/pipeline.h"
#include "scenes/cube_pass.h"
#include "scenes/registry.h"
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
  /// background (textures::resample_cube_face: one level pair per face, rows filtered
  /// once) instead of drawn, where the background is proven to be what the drawn
  /// face would leave (the objects drawn before the sky lie inside the box, the
  /// camera too, and the face is within the far plane). Not byte-identical: the
  /// face coordinates are exact instead of interpolated per pixel, which moves 1/255
  /// on at most 0.04 % of the image's pixels (tests/scenes_env_test.cpp); the default
  /// env image differs from the drawn one, and from earlier versions, by that. Off
  /// draws every box face.
  bool resample_sky = true;
  /// (d) the main view's sky box, which depends only on the camera, the projection,
  /// the target's size and the frame's options (the sky and the sampler are the
  /// scene's), is rendered alone once and kept; while those stay the same (a still
  /// camera, as the scene's) later frames take it as their background
  /// (raster::FrameOptions::background) and draw no sky, where that is proven to be
  /// the drawn image (as for resample_sky) and the frame can have a background (8-bit
  /// colour, no sample offsets). The same bytes (tested).
  bool reuse_sky = true;
};

/// What the env scene did in its last frame.
struct EnvFrameStats {
  bool cube_pass = false;       ///< the cube pass ran
  int faces_rendered = 0;       ///< cube faces rendered (0..6)
  int levels_built = 0;         ///< mip levels built above level 0
  uint32_t face_mask = 0;       ///< bit f: face f rendered
  int cube_size = 0;            ///< face size rendered (EnvOptions::cube_size unless adaptive_cube)
  bool sky_from_cache = false;  ///< the main view's sky came from the kept one (EnvSkips::reuse_sky)
  bool sky_rendered = false;    ///< ... which this frame rendered (first frame, or settings changed)
  int faces_resampled = 0;      ///< cube faces whose sky was resampled (EnvSkips::resample_sky)
};

struct EnvOptions : CommonOptions, TextureOptions {
  EnvOptions();                                ///< camera at (-10, 20, 30)
  float mix = 0.1f;                            ///< colour = mix(env, base_color * lambert, mix)
  glm::vec3 base_color{0.5f};                  ///< of the sphere
  glm::vec3 light_direction{1.f, -0.5f, 1.f};  ///< towards the light (normalized where used)
  float orbit_radius = 25.f;                   ///< the sphere's orbit about the y axis
  std::string sky_dir;  ///< directory with px, nx, py, ny, pz, nz images (default: the procedural desert sky)
  int cube_size = 512;  ///< cube-map face size
  /// render the cube faces at cube_size >> L, L the finest mip level the visible
  /// sphere fragments sample (found by a feedback pass each frame); a quality knob:
  /// the image changes (a smaller map rendered, not the box-filtered larger one)
  bool adaptive_cube = false;
  EnvSkips skips;
  void describe(ParamList& p);
  void validate() const;
};

/// The env scene; the sky from options.sky_dir (textures::load_cube_map) or the
/// procedural desert sky of texture_size. Throws std::runtime_error for an unusable
/// cube_size or sky directory.
std::unique_ptr<Scene> make_env_scene(const EnvOptions& options = {});

/// px.png ... nz.png, the sky faces the scene would use.
void env_textures(const EnvOptions& options, std::vector<TextureImage>& out);

/// Sets the skips of an env scene. Throws std::invalid_argument for another scene.
void set_env_skips(Scene& env_scene, const EnvSkips& skips);
/// The statistics of an env scene's last frame. Throws std::invalid_argument for
/// another scene.
EnvFrameStats env_frame_stats(const Scene& env_scene);

}  // namespace scenes
