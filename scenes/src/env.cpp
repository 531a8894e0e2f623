// Scene "env": a reflective sphere orbiting between a red torus knot and a green
// cylinder under a desert sky box; its environment map is rendered every frame by a
// cube camera at the sphere's centre (docs/scenes.md, Scene "env").
//
// Frame order, when the sphere can be on screen: (1) only with the faces/mips skips
// on (EnvSkips, off by default), a feedback pass rasterizes the
// sphere alone with EnvFeedbackProgram into a target without planes and records which
// cube faces and mip levels its fragments read; (2) the cube pass renders those faces
// (knot, cylinder, sky box, helpers; not the sphere) and builds those levels; (3) the
// main pass draws sphere, knot, cylinder, sky box, grid, axes.
#include "scenes/env.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "scenes/camera.h"
#include "scenes/geometry.h"
#include "scenes/helpers.h"
#include "scenes/mesh_io.h"
#include "scenes/registry.h"
#include "scenes/textures_option.h"
#include "scenes/validate.h"
#include "shading/basic.h"
#include "shading/env.h"
#include "sky_cache.h"
#include "textures/image_io.h"
#include "textures/procedural.h"

namespace scenes {

namespace {
constexpr float kSkyHalf = 500.f;  // BoxGeometry(1000, 1000, 1000) at the origin
constexpr float kMaxOrbit = 1e4f;  // env.orbit_radius: far beyond the sky box, well within float
}  // namespace

namespace {

constexpr uint32_t kMagenta = 0xFFFF00FFu;
constexpr glm::vec3 kKnotOffset(15.f, 0.f, 0.f), kCylinderOffset(-15.f, -5.f, 0.f);

/// The sphere's centre at time t on its orbit of radius r (25 by default); the angle
/// in double, reduced beyond a half turn, so that frames at large times stay distinct.
glm::vec3 sphere_centre(double t, double r) {
  const double half = t / 2;
  const double a = half >= -std::numbers::pi && half <= std::numbers::pi ? half : reduce_angle(half);
  return {float(r * std::sin(a)), 5.f, float(r * std::cos(a))};
}

/// False only if the sphere (centre, radius) lies entirely outside one plane of the
/// view frustum of view_proj (planes from the rows of the matrix, normalized).
bool sphere_may_be_visible(const glm::mat4& vp, glm::vec3 c, float radius) {
  const auto row = [&](int i) { return glm::vec4(vp[0][i], vp[1][i], vp[2][i], vp[3][i]); };
  const glm::vec4 w = row(3);
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {1.f, -1.f}) {
      const glm::vec4 p = w + sign * row(axis);  // inside: p . (x, 1) >= 0
      const float len = glm::length(glm::vec3(p));
      if (glm::dot(glm::vec3(p), c) + p.w < -radius * len) return false;
    }
  return true;
}

/// Largest |coordinate| of a mesh's vertices moved by `offset`.
float max_abs_coordinate(const std::vector<shading::MeshVertex>& vertices, glm::vec3 offset) {
  float m = 0.f;
  for (const auto& v : vertices)
    for (int a = 0; a < 3; ++a) m = std::max(m, std::abs(v.position[a] + offset[a]));
  return m;
}

void fill_texels(textures::CubeMap& cube, int face, int level, uint32_t value) {
  // the whole bordered block of the face level, texel (-1, -1) onwards
  const int s = cube.row_stride(level);
  uint32_t* p = cube.face_texels(face, level) - s - 1;
  std::fill(p, p + size_t(s) * s, value);
}

class EnvScene final : public Scene {
 public:
  explicit EnvScene(const EnvOptions& o)
      : helpers_(o.helpers),
        line_aa_(o.line_aa),
        sampler_(textures::Sampler{parse_filter(o.filter)}),
        specular_pow_(o.fast_pow ? shading::SpecularPow::kSquaring : shading::SpecularPow::kExact),
        adaptive_(o.adaptive_cube),
        fast_rsqrt_(o.fast_rsqrt),
        skips_(o.skips),
        camera_(o.camera),
        clear_(o.clear_values()),
        rotation_speed_(o.rotation_speed),
        orbit_radius_(o.orbit_radius),
        light_direction_(glm::normalize(o.light_direction)),
        base_color_(o.base_color),
        mix_(o.mix) {
    sampler_.fast_log2 = o.fast_log2;
    if (o.cube_size < 1 || o.cube_size > textures::kMaxTextureSize)
      throw std::runtime_error("env: cube_size " + std::to_string(o.cube_size) + " is out of range (1.." +
                               std::to_string(textures::kMaxTextureSize) + ")");
    if (!o.sky_dir.empty()) {
      try {
        sky_ = textures::load_cube_map(o.sky_dir);
      } catch (const std::exception& e) {
        throw std::runtime_error(std::string("env: cannot load the sky cube map: ") + e.what());
      }
    } else {
      if (o.texture_size < 1 || o.texture_size > textures::kMaxTextureSize)
        throw std::runtime_error("env: texture_size " + std::to_string(o.texture_size) + " is out of range");
      sky_ = textures::make_desert_sky_cube(o.texture_size);
    }
    cube_ = textures::CubeMap(o.cube_size, true);
    const auto load = [](const MeshData& m, Mesh& out) {
      out.vertices = interleave(m);
      out.indices = m.indices;
    };
    // the mirror sphere, or the user's mesh in its place; the cube camera stays at the
    // object's origin, and the tests below take a ball around it that holds the object
    const MeshData object = object_mesh(o, sphere_geometry(5.f, 64, 64), "env", {});
    load(object, sphere_);
    if (!o.mesh.empty()) {
      const BoundingSphere b = bounding_sphere(object);
      object_radius_ = glm::length(b.centre) + b.radius;
    }
    load(torus_knot_geometry(10.f, 3.f, 100, 16), knot_);
    load(cylinder_geometry(5.f, 5.f, 20.f, 32), cylinder_);
    load(box_geometry(1000.f, 1000.f, 1000.f), box_);
    // the sky's per-face draws rely on BoxGeometry's order: faces +X, -X, +Y, -Y, +Z,
    // -Z (the cube-face order), two triangles each
    for (int face = 0; face < 6; ++face) {
      glm::vec3 axis(0.f);
      axis[face / 2] = (face & 1) ? -1.f : 1.f;
      if (box_.indices.size() != 36 || box_.vertices[box_.indices[size_t(6 * face)]].normal != axis)
        throw std::logic_error("env: BoxGeometry's face order is not the cube-face order");
    }
    objects_extent_ = std::max(max_abs_coordinate(knot_.vertices, kKnotOffset),
                               max_abs_coordinate(cylinder_.vertices, kCylinderOffset));
  }

  std::string name() const override { return "env"; }
  const Camera& camera() const override { return camera_; }
  void set_skips(const EnvSkips& s) { skips_ = s; }
  const EnvFrameStats& stats() const { return stats_; }

 protected:
  void draw_frame(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double t) override {
    const glm::mat4 vp = jittered(camera_.proj(float(target.width) / float(target.height)), target) * camera_.view();
    const glm::vec3 centre = sphere_centre(t, orbit_radius_);
    // (a turning sphere shows no change; a user's mesh in its place does)
    const glm::mat4 sphere_model = rotation_speed_ == glm::vec3(0.f)
                                       ? glm::translate(glm::mat4(1.f), centre)
                                       : model_matrix(centre, rotation_angles(rotation_speed_, t));
    shading::EnvProgram env;
    env.model = sphere_model;
    env.normal_matrix = normal_matrix(sphere_model);
    env.view_proj = vp;
    env.camera_position = camera_.position;
    env.light_direction = light_direction_;
    env.base_color = base_color_;
    env.mix_ratio = mix_;
    env.env_map = &cube_;
    env.sampler = sampler_;

    // a later sample of a supersampled frame: the cube map of the first is still valid
    // (the cube pass does not depend on the main view's jitter), and so are stats_
    const bool reuse = settings_.same_frame && last_cube_ && last_cube_time_ == t;
    // The main pass, sphere first, then the world: recorded while the cube pass runs
    // when there is one (recording reads neither the cube map nor its frames; env's
    // cube map pointer is final before the pass)
    // (d) a still camera's sky: rendered once, then the main view's background (the
    // one caller that records several frames before rendering them, render_quality's
    // sample batches, records float colours, for which the sky is drawn)
    const bool sky_from_cache = reuse_sky_ok(target, centre);
    const bool sky_rendered =
        sky_from_cache && sky_cache_.update(r, vp, target, settings_.frame, clear_,
                                            [&](raster::Frame& sky) { draw_sky(r, sky, vp, false, 0x3F); });
    raster::FrameOptions main_options = settings_.frame;
    if (sky_from_cache) main_options.background = sky_cache_.texels();
    const auto main_view = [&] {
      f.begin(target, clear_, main_options);
      f.draw(r, env, std::span(sphere_.vertices), std::span(sphere_.indices));
      draw_world(r, f, vp, camera_.position, false, sky_from_cache ? 0u : 0x3Fu);
    };
    bool main_recorded = false;
    if (reuse) {
      env.env_map = last_cube_;
    } else if (!skips_.frustum || sphere_may_be_visible(vp, centre, object_radius_ * 1.001f)) {
      stats_ = {};
      // (a) the cube pass only when a sphere pixel can exist
      uint32_t face_mask = 0x3F;
      int last_level = cube_.levels() - 1;
      if (skips_.faces || skips_.mips || adaptive_) {
        feedback_pass(r, target, env);
        if (skips_.faces) face_mask = feedback_.faces.load();
        if (skips_.mips) last_level = std::min(last_level, int(feedback_.max_level.load()));
      }
      textures::CubeMap* cube = adaptive_ ? adaptive_cube(last_level) : &cube_;
      env.env_map = cube;
      // poison: skipped faces before the pass (their colour reaches the neighbours'
      // borders through build_mips), unbuilt levels after it
      if (skips_.poison)
        for (int f = 0; f < 6; ++f)
          if (!(face_mask >> f & 1u)) fill_texels(*cube, f, 0, kMagenta);
      raster::FrameOptions cube_options;  // not supersampled: only the shading mode carries over
      cube_options.reference = settings_.frame.reference;
      const bool resample = resample_sky_ok(centre);
      render_cube_pass(
          r, *cube, cube_frames_, centre, face_mask, last_level, clear_, cube_options, resample,
          [&](const CubeFacePass& p) {
            if (resample) resample_sky_face(*cube, p.face, centre);
            draw_world(r, p.frame, p.view_proj, p.eye, true, resample ? 0x3Fu & ~(1u << p.face) : 0x3Fu);
          },
          main_view);
      main_recorded = true;
      if (skips_.poison)
        for (int f = 0; f < 6; ++f)
          for (int l = (face_mask >> f & 1u) ? last_level + 1 : 1; l < cube->levels(); ++l)
            fill_texels(*cube, f, l, kMagenta);
      stats_.cube_pass = true;
      stats_.faces_resampled = resample ? std::popcount(face_mask) : 0;
      stats_.cube_size = cube->size(0);
      stats_.face_mask = face_mask;
      stats_.faces_rendered = std::popcount(face_mask);
      stats_.levels_built = std::max(0, last_level);
      last_cube_ = cube, last_cube_time_ = t;
    } else {
      stats_ = {};
      last_cube_ = nullptr;
    }

    if (!main_recorded) main_view();
    stats_.sky_from_cache = sky_from_cache;
    stats_.sky_rendered = sky_rendered;
  }

 private:
  /// (b), (c), adaptive_cube: the sphere alone through EnvFeedbackProgram, into a
  /// target without planes: feedback_ records the cube faces and mip levels its
  /// fragments read.
  void feedback_pass(raster::Renderer& r, const raster::RenderTarget& target, const shading::EnvProgram& env) {
    feedback_.reset();
    shading::EnvFeedbackProgram fb;
    fb.env = env;
    fb.out = &feedback_;
    raster::FrameOptions fb_options = settings_.frame;
    fb_options.float_colour = false;  // it writes no colour
    feedback_frame_.begin(raster::RenderTarget{target.width, target.height, nullptr, nullptr, nullptr}, clear_values(),
                          fb_options);
    feedback_frame_.draw(r, fb, std::span(sphere_.vertices), std::span(sphere_.indices));
    feedback_frame_.render(r);
  }

  /// adaptive_cube, after feedback_pass: the cube map of faces cube_size >> L, L the
  /// finest level the sphere reads (the coarsest level when it reads none); the LOD
  /// of the smaller map is lambda - L. last_level becomes that map's last level to build.
  textures::CubeMap* adaptive_cube(int& last_level) {
    const int finest = feedback_.min_level.load();
    const int l =
        std::clamp(finest == shading::CubeFeedback::kNone ? cube_.levels() - 1 : finest, 0, cube_.levels() - 1);
    if (l == 0) return &cube_;
    if (adaptive_cubes_.size() < size_t(cube_.levels())) adaptive_cubes_.resize(size_t(cube_.levels()));
    if (adaptive_cubes_[size_t(l)].empty()) adaptive_cubes_[size_t(l)] = textures::CubeMap(cube_.size(l), true);
    textures::CubeMap* cube = &adaptive_cubes_[size_t(l)];
    last_level = skips_.mips ? std::max(0, last_level - l) : cube->levels() - 1;
    return cube;
  }

  struct Mesh {
    std::vector<shading::MeshVertex> vertices;
    std::vector<uint32_t> indices;
  };

  /// Whether the cube faces' sky may be resampled (EnvSkips::resample_sky) for a cube
  /// camera at c. The resampled face is a background the frame loads; drawn, it would
  /// paint every pixel its triangles cover where the depth test passes, after the knot
  /// and the cylinder. The same image where (1) the sky box encloses the camera (the
  /// box's triangles then cover each pixel once: the face paints what no other box
  /// face covers, as the background), (2) the face's depth is within (near, far)
  /// (its depth test passes against the clear depth), (3) every knot and cylinder
  /// vertex is strictly inside the box (their fragments are nearer: the depth along
  /// the face's axis of a point inside is below the face's). Margins of 0.1 %.
  bool resample_sky_ok(glm::vec3 c) const {
    if (!skips_.resample_sky || settings_.frame.reference || sampler_.filter == textures::Filter::kNearest)
      return false;
    float max_c = 0.f;
    for (int a = 0; a < 3; ++a) max_c = std::max(max_c, std::abs(c[a]));
    return inside_sky_box(c, 0.f) && objects_inside_sky_box() && kSkyHalf + max_c < kCubeFar * 0.999f &&
           kSkyHalf - max_c > kCubeNear * 1.001f;
  }

  /// The ball of `radius` around p strictly inside the sky box, with a 0.1 % margin.
  static bool inside_sky_box(glm::vec3 p, float radius) {
    for (int a = 0; a < 3; ++a)
      if (!(std::abs(p[a]) + radius < kSkyHalf * 0.999f)) return false;
    return true;
  }
  /// Every knot and cylinder vertex strictly inside the sky box (margin 0.1 %).
  bool objects_inside_sky_box() const { return objects_extent_ < kSkyHalf * 0.999f; }

  /// Face `face` of the sky box, seen by the cube camera at c, resampled into level 0
  /// of that face of `cube`. Pixel (x, y) of the face looks along d =
  /// cube_face_direction(face, s, t), s = (x + 0.5) / n (t likewise), with d's major
  /// component +-1; it meets the box face at p = c + lambda d, lambda = h - sign c_a
  /// (a the face's axis, h the box's half size), and the sky reads
  /// normalize(p) on the same face at s' = (sc(p) / h + 1) / 2, sc linear:
  /// s' = 1/2 + (sc(c) + lambda (2 s - 1)) / (2 h), affine in x (t' likewise).
  void resample_sky_face(textures::CubeMap& cube, int face, glm::vec3 c) const {
    const int n = cube.size(0);
    const int a = face / 2;
    const double sign = (face & 1) ? -1.0 : 1.0, h = kSkyHalf;
    const double lambda = h - sign * double(c[a]);
    glm::vec3 v = c;
    v[a] = float(sign);  // |ma| = 1: cube_face_st gives (sc(c) + 1) / 2
    const glm::vec2 st = textures::cube_face_st(face, v);
    const double sc_c = 2.0 * st.x - 1.0, tc_c = 2.0 * st.y - 1.0;
    const double d = lambda / (h * n);
    const double s0 = 0.5 + (sc_c + lambda * (1.0 / n - 1.0)) / (2.0 * h);
    const double t0 = 0.5 + (tc_c + lambda * (1.0 / n - 1.0)) / (2.0 * h);
    textures::resample_cube_face(sky_, sampler_, face, float(s0), float(d), float(t0), float(d),
                                 cube.face_texels(face, 0), n, n, size_t(cube.row_stride(0)),
                                 true);  // alpha 1, as SkyFaceProgram
  }

  /// Knot, cylinder, sky box and helpers into f; cube = a cube-face pass (cull swapped);
  /// bit f of sky_faces clear: box face f is not drawn (it is in the frame's background).
  void draw_world(raster::Renderer& r, raster::Frame& f, const glm::mat4& vp, glm::vec3 eye, bool cube,
                  uint32_t sky_faces = 0x3F) const {
    const auto cull = [&](raster::CullMode m) { return cube ? cube_pass_cull(m) : m; };
    raster::DrawState solid;
    solid.cull = cull(raster::CullMode::kBack);
    shading::PhongProgram phong;
    phong.view_proj = vp;
    phong.eye = eye;
    phong.light_direction = light_direction_;
    phong.model = glm::translate(glm::mat4(1.f), kKnotOffset);
    phong.normal_matrix = normal_matrix(phong.model);
    phong.colour = colour_from_hex(0xFF0000);
    phong.specular_pow = specular_pow_;
    phong.fast_rsqrt = fast_rsqrt_;
    f.draw(r, phong, std::span(knot_.vertices), std::span(knot_.indices), solid);
    phong.model = glm::translate(glm::mat4(1.f), kCylinderOffset);
    phong.normal_matrix = normal_matrix(phong.model);
    phong.colour = colour_from_hex(0x00FF00);
    f.draw(r, phong, std::span(cylinder_.vertices), std::span(cylinder_.indices), solid);
    draw_sky(r, f, vp, cube, sky_faces);
    // the cube faces keep aliased lines: the reference's cube pass has one sample
    if (helpers_) helper_layer_.draw(r, f, vp, line_aa_ && !cube);
  }

  /// The sky box: seen from inside (docs/scenes.md, Scene "env": front faces culled), depth-tested
  /// against what is there, never written; the box faces with their bit in `faces`.
  void draw_sky(raster::Renderer& r, raster::Frame& f, const glm::mat4& vp, bool cube, uint32_t faces) const {
    raster::DrawState box;
    box.cull = cube ? cube_pass_cull(raster::CullMode::kFront) : raster::CullMode::kFront;
    box.depth.test = true;
    box.depth.write = false;
    if (settings_.frame.reference) {
      // the formula as written: normalize(world_position), face selection per sample
      shading::SkyboxProgram sky;
      sky.view_proj = vp;
      sky.sky = &sky_;
      sky.sampler = sampler_;
      if (faces == 0x3F) {
        f.draw(r, sky, std::span(box_.vertices), std::span(box_.indices), box);
        return;
      }
      for (int face = 0; face < 6; ++face)
        if (faces >> face & 1u)
          f.draw(r, sky, std::span(box_.vertices), std::span(box_.indices).subspan(size_t(6 * face), 6), box);
      return;
    }
    // one draw per box face, each on its known cube face (SkyFaceProgram)
    shading::SkyFaceProgram sky;
    sky.view_proj = vp;
    sky.sky = &sky_;
    sky.sampler = sampler_;
    for (int face = 0; face < 6; ++face) {
      if (!(faces >> face & 1u)) continue;
      sky.face = face;
      f.draw(r, sky, std::span(box_.vertices), std::span(box_.indices).subspan(size_t(6 * face), 6), box);
    }
  }

  /// Whether the main view may take its sky from sky_cache_ (EnvSkips::reuse_sky): as
  /// for the cube faces (resample_sky_ok), a background gives the drawn image where the
  /// camera and everything drawn before the sky (sphere at sphere_centre, knot,
  /// cylinder) lie inside the box and all of the box within the far plane (depth of
  /// its corners); and only for frames a background can serve (8-bit colour, no
  /// sample offsets) in the shading mode that draws SkyFaceProgram.
  bool reuse_sky_ok(const raster::RenderTarget& target, glm::vec3 sphere_centre) const {
    const raster::FrameOptions& o = settings_.frame;
    if (!skips_.reuse_sky || o.reference || o.float_colour || o.sample_offsets || !target.rgba8 || target.rgba32f)
      return false;
    if (!inside_sky_box(camera_.position, 0.f) || !inside_sky_box(sphere_centre, object_radius_) ||
        !objects_inside_sky_box())
      return false;
    const glm::mat4 view = camera_.view();
    for (int k = 0; k < 8; ++k) {
      const glm::vec4 corner((k & 1) ? kSkyHalf : -kSkyHalf, (k & 2) ? kSkyHalf : -kSkyHalf,
                             (k & 4) ? kSkyHalf : -kSkyHalf, 1.f);
      if (-(view * corner).z >= camera_.far * 0.999f) return false;
    }
    return true;
  }

  bool helpers_;
  bool line_aa_;                 ///< CommonOptions::line_aa (main view only)
  textures::Sampler sampler_{};  ///< filter and LOD options of every lookup (trilinear, seamless)
  shading::SpecularPow specular_pow_ = shading::SpecularPow::kExact;
  bool adaptive_ = false;  ///< EnvOptions::adaptive_cube
  bool fast_rsqrt_ = false;
  EnvSkips skips_{};
  EnvFrameStats stats_{};
  Camera camera_;
  raster::ClearValues clear_;
  glm::vec3 rotation_speed_;  ///< of the sphere (CommonOptions::rotation_speed)
  double orbit_radius_;
  glm::vec3 light_direction_, base_color_;
  float mix_;
  Mesh sphere_, knot_, cylinder_, box_;
  float object_radius_ = 5.f;   ///< a ball about the sphere's centre holding the sphere (or the mesh in its place)
  float objects_extent_ = 0.f;  ///< largest |coordinate| of the knot's and cylinder's vertices (world)
  HelperLayer helper_layer_;
  textures::CubeMap sky_, cube_;
  std::vector<textures::CubeMap> adaptive_cubes_;  ///< [L]: faces cube_size >> L (adaptive_)
  // the last cube pass (RenderSettings::same_frame reuses it)
  textures::CubeMap* last_cube_ = nullptr;
  double last_cube_time_ = 0.0;
  shading::CubeFeedback feedback_;
  raster::Frame feedback_frame_;
  std::array<raster::Frame, 6> cube_frames_;
  SkyCache sky_cache_;  ///< the main view's sky alone (EnvSkips::reuse_sky)
};

EnvScene& as_env(Scene& s) {
  auto* e = dynamic_cast<EnvScene*>(&s);
  if (!e) throw std::invalid_argument("scene '" + s.name() + "' is not the env scene");
  return *e;
}

}  // namespace

std::unique_ptr<Scene> make_env_scene(const EnvOptions& o) { return std::make_unique<EnvScene>(o); }

void set_env_skips(Scene& s, const EnvSkips& skips) { as_env(s).set_skips(skips); }

EnvFrameStats env_frame_stats(const Scene& s) { return as_env(const_cast<Scene&>(s)).stats(); }

void EnvOptions::describe(ParamList& p) {
  CommonOptions::describe(p);
  TextureOptions::describe(p);
  p.key("env.mix", mix, "Mix ratio: colour = mix(reflection, base_color * lambert, mix), in 0..1");
  p.key("env.base_color", base_color, "Base RGB of the sphere, in 0..1");
  p.key("env.light_direction", light_direction, "Direction towards the light (normalized)");
  p.key("env.orbit_radius", orbit_radius,
        "Radius of the sphere's orbit about the y axis, 0.." + number_text(kMaxOrbit));
  p.key("env.cube_size", cube_size, "Size of the reflection cube map faces (1.." + std::to_string(kMaxCubeSize) + ")")
      .option("cube-size");
  p.key("env.sky", sky_dir, "Directory with six sky faces px, nx, py, ny, pz, nz (any format)").option("sky");
  p.flag("adaptive-cube", adaptive_cube,
         "Render the cube faces at cube-size >> L, L the finest mip level the visible sphere samples (a feedback "
         "pass per frame); changes the image (quality knob)");
  p.flag("no-sky-resample", skips.resample_sky,
         "Draw the sky box face each cube face looks at instead of resampling it (the same image up to 1/255 on "
         "0.04 % of pixels; slower)",
         false);
  p.flag("no-sky-reuse", skips.reuse_sky,
         "Draw the main view's sky every frame instead of once per camera, size and options (the same bytes; "
         "slower)",
         false);
}

EnvOptions::EnvOptions() { camera.position = {-10.f, 20.f, 30.f}; }

void EnvOptions::validate() const {
  CommonOptions::validate();
  TextureOptions::validate();
  check_unit("env.mix", mix);
  for (int c = 0; c < 3; ++c) check_unit("env.base_color", base_color[c]);
  check_direction("env.light_direction", light_direction);
  check_closed_range("env.orbit_radius", orbit_radius, 0.f, kMaxOrbit);
  check_range("env.cube_size (--cube-size)", cube_size, 1, kMaxCubeSize);
  check_input_dir("env.sky (--sky)", sky_dir);
}

void env_textures(const EnvOptions& o, std::vector<TextureImage>& out) {
  const textures::CubeMap sky =
      o.sky_dir.empty() ? textures::make_desert_sky_cube(o.texture_size) : textures::load_cube_map(o.sky_dir);
  const int n = sky.size(0);
  for (int f = 0; f < 6; ++f) {  // rows not flipped (as save_cube_map)
    TextureImage img{std::string(textures::kCubeFaceNames[f]) + ".png", n, n, std::vector<uint32_t>(size_t(n) * n)};
    for (int j = 0; j < n; ++j)
      std::copy_n(sky.face_texels(f, 0) + size_t(j) * sky.row_stride(0), n, &img.texels[size_t(j) * n]);
    out.push_back(std::move(img));
  }
}

SceneType env_scene_type() {
  return {"env",
          "a reflective sphere orbiting a torus knot and a cylinder under a desert sky, its cube map "
          "re-rendered every frame",
          [] { return std::make_unique<ConfigOf<EnvOptions>>(make_env_scene, env_textures); }};
}

}  // namespace scenes
