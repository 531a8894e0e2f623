// scene.h: the scenes behind one interface, for the command-line renderer, the
// benchmarks and the tests. Each scene has its own options struct and header
// (toon.h, bump.h, env.h); registry.h lists them by name.
#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "raster/pipeline.h"
#include "scenes/camera.h"
#include "scenes/params.h"
#include "shading/basic.h"
#include "shading/vertex.h"

namespace scenes {

/// Options every scene has.
struct CommonOptions {
  Camera camera;  ///< the main view (each scene's options set its own default)
  /// the background, RGBA in 0..1: 0xEEEEEE, alpha 1 (clear_values())
  glm::vec4 clear_color{float(0xEE) / 255.f, float(0xEE) / 255.f, float(0xEE) / 255.f, 1.f};
  bool helpers = true;   ///< draw the grid and axes helpers
  std::string mesh;      ///< a mesh file replacing the scene's object; empty: the built-in object
  bool mesh_fit = true;  ///< the mesh scaled and centred onto the replaced object's bounding sphere
  /// Euler XYZ angles of the scene's object = rotation_speed * t (radians per second)
  glm::vec3 rotation_speed{0.f};
  /// box-filtered helper lines in the main view (raster::DrawState::smooth_lines): what
  /// supersampled aliased lines converge to, at the cost of one sample (a quality knob)
  bool line_aa = false;
  bool fast_rsqrt = false;  ///< normalizations by lanes::rsqrt_fast
  void describe(ParamList& p);
  /// Throws std::runtime_error naming the key, what is allowed and what was given.
  void validate() const;
  /// The frame's clear values: clear_color, depth 1.
  raster::ClearValues clear_values() const;
};

/// Options of the scenes that sample textures (bump, env).
struct TextureOptions {
  int texture_size = 512;            ///< procedural texture size
  std::string filter = "trilinear";  ///< texture filter: nearest, bilinear, trilinear
  bool fast_pow = false;             ///< specular powers by repeated squaring instead of pow
  bool fast_log2 = false;            ///< texture LODs by lanes::log2_fast
  void describe(ParamList& p);
  void validate() const;
};

/// Per-frame quality settings, set by the supersampling/reference driver.
struct RenderSettings {
  float jitter_x = 0.f, jitter_y = 0.f;  ///< sample offset from the pixel centre, in pixels
  /// Set by the supersampling driver for every sample of a frame after the first:
  /// only the jitter changed since the last record() (same t, same target), so work
  /// that does not depend on the main view (the env cube pass) may be reused.
  bool same_frame = false;
  raster::FrameOptions frame;  ///< reference shading, derivative scale
};

/// A renderable scene. render() does everything a frame needs: animation at time
/// t, geometry, binning, clears and shading, into the target.
class Scene {
 public:
  virtual ~Scene() = default;
  virtual std::string name() const = 0;
  /// The main view's camera: its near and far planes say what the frame's window
  /// depths measure (EXR output turns them into view distances, output.h).
  virtual const Camera& camera() const = 0;
  /// record() into the scene's own frame, then renders its tiles.
  void render(raster::Renderer& r, const raster::RenderTarget& target, double t);
  /// Begins f on target and records the main view's draws at time t, leaving the
  /// tiles to f.render() or raster::Frame::render_samples(); work the view needs
  /// first (the env cube pass) is done here.
  void record(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double t);
  /// Counters of the last frame recorded (main view).
  raster::FrameCounters counters() const { return counters_; }

  /// Settings for the following frames (sample offset, reference shading).
  void set_render_settings(const RenderSettings& s) { settings_ = s; }
  const RenderSettings& render_settings() const { return settings_; }

 protected:
  /// The scene's part of record(): f.begin(target, ...) and the draws.
  virtual void draw_frame(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double t) = 0;
  /// proj moved so that pixel centres sample at the jittered offset.
  glm::mat4 jittered(const glm::mat4& proj, const raster::RenderTarget& target) const;
  RenderSettings settings_;

 private:
  raster::Frame frame_;
  raster::FrameCounters counters_;  ///< of the last record()
};

/// The default clear colour of the scenes, 0xEEEEEE with alpha 1 (CommonOptions::clear_color).
raster::ClearValues clear_values();

/// Euler angles at time t of an object turning at `speed` radians per second: each
/// speed * t in double, as animation_angle (scenes/camera.h) takes it: the float angle
/// within a half turn, beyond it reduced in double, so that large times stay exact.
glm::dvec3 rotation_angles(const glm::vec3& speed, double t);

/// The axes and grid helpers, drawn as 1-pixel lines with depth test (grid first).
class HelperLayer {
 public:
  HelperLayer();
  /// smooth: box-filtered lines (raster::DrawState::smooth_lines), not GL's aliased ones.
  void draw(raster::Renderer& r, raster::Frame& f, const glm::mat4& view_proj, bool smooth = false) const;

 private:
  std::vector<shading::LineVertex> grid_, axes_;
  std::vector<uint32_t> grid_idx_, axes_idx_;
};

/// Interleaves a generated mesh's positions, normals and uvs.
struct MeshData;
std::vector<shading::MeshVertex> interleave(const MeshData& mesh);

/// What a scene's shaders need of its object's mesh.
struct MeshNeeds {
  bool uvs = false;       ///< the programs sample textures
  bool tangents = false;  ///< the programs map normals (computed where the file has none)
};

/// A scene's object: `built_in`, or where options.mesh names a file the mesh read from
/// it (scenes/mesh_io.h), fitted onto built_in's bounding sphere when options.mesh_fit.
/// Throws std::runtime_error (one line naming the file) for a file that cannot be
/// used, or one without the uvs `needs` asks for.
MeshData object_mesh(const CommonOptions& options, MeshData built_in, const std::string& scene, MeshNeeds needs);

}  // namespace scenes
