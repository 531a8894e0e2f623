// Scenes "bump", "texture", "normal", "parallax": texture mapping, normal mapping and
// parallax mapping of one brick wall, on three planes side by side or each alone
// (docs/scenes.md, Scene "bump").
#include "scenes/bump.h"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include "scenes/camera.h"
#include "scenes/geometry.h"
#include "scenes/registry.h"
#include "scenes/scene.h"
#include "scenes/textures_option.h"
#include "scenes/validate.h"
#include "shading/bump.h"
#include "textures/image_io.h"
#include "textures/procedural.h"

namespace scenes {

namespace {

// bounds of the material values: beyond them nothing useful is left to see, and the
// products stay far from float overflow
constexpr float kMaxFactor = 1e3f, kMaxShininess = 1e4f, kMaxParallax = 1e3f;

class BumpScene final : public Scene {
 public:
  explicit BumpScene(const BumpOptions& o)
      : layout_(o.layout),
        helpers_(o.helpers),
        line_aa_(o.line_aa),
        camera_(o.camera),
        clear_(o.clear_values()),
        rotation_speed_(o.rotation_speed),
        analytic_parallax_(o.parallax_lod == "analytic") {
    // Textures: procedural bricks, each replaceable by an image file.
    textures::BrickTextures bricks = textures::make_brick_textures(o.texture_size);
    albedo_ = o.albedo.empty() ? std::move(bricks.albedo) : textures::load_texture2d(o.albedo);
    normal_ = o.normal_map.empty() ? std::move(bricks.normal) : textures::load_texture2d(o.normal_map);
    height_ = o.height_map.empty() ? std::move(bricks.height) : textures::load_texture2d(o.height_map);
    uniforms_.sampler.filter = parse_filter(o.filter);
    uniforms_.sampler.wrap_s = uniforms_.sampler.wrap_t = textures::Wrap::kRepeat;
    uniforms_.specular_pow = o.fast_pow ? shading::SpecularPow::kSquaring : shading::SpecularPow::kExact;
    uniforms_.fast_rsqrt = o.fast_rsqrt;
    uniforms_.sampler.fast_log2 = o.fast_log2;
    uniforms_.albedo = &albedo_;
    uniforms_.normal_map = &normal_;
    uniforms_.height_map = &height_;
    uniforms_.light_position = o.light_position;
    uniforms_.ambient = o.ambient;
    uniforms_.diffuse = o.diffuse;
    uniforms_.specular = o.specular;
    uniforms_.shininess = o.shininess;
    uniforms_.parallax_scale = o.parallax_scale;
    uniforms_.parallax_bias = o.parallax_bias;

    const MeshData plane = object_mesh(o, plane_geometry(15.f, 15.f, 100, 100), name(),
                                       {.uvs = true, .tangents = o.layout != BumpLayout::kTexture});
    vertices_ = interleave(plane);
    // the lit programs' vertices: with the tangent frame per vertex (the plane's: (1, 0,
    // 0) with handedness +1, b = cross(n, t); a mesh's from its file or computed)
    if (!plane.tangents.empty())
      for (size_t i = 0; i < vertices_.size(); ++i) {
        const shading::MeshVertex& m = vertices_[i];
        tangent_vertices_.push_back({m.position, m.normal, m.uv, plane.tangents[i]});
      }
    indices_ = plane.indices;
    uniforms_.camera_position = camera_.position;
  }
  std::string name() const override {
    switch (layout_) {
      case BumpLayout::kTexture:
        return "texture";
      case BumpLayout::kNormal:
        return "normal";
      case BumpLayout::kParallax:
        return "parallax";
      default:
        return "bump";
    }
  }
  const Camera& camera() const override { return camera_; }

 protected:
  void draw_frame(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double t) override {
    const glm::mat4 vp = jittered(camera_.proj(float(target.width) / float(target.height)), target) * camera_.view();
    f.begin(target, clear_, settings_.frame);
    shading::BumpUniforms u = uniforms_;
    u.view_proj = vp;
    const glm::dvec3 angles = rotation_angles(rotation_speed_, t);
    const auto place = [&](float x) {
      u.model = model_matrix(glm::vec3(x, 0.f, 0.f), angles);
      u.normal_matrix = normal_matrix(u.model);
    };
    // the texture-mapping program reads positions, normals and uvs; the normal-mapping
    // ones also the tangent frame per vertex
    const auto draw = [&](const auto& program) {
      if constexpr (std::is_same_v<typename std::decay_t<decltype(program)>::Vertex, shading::TangentVertex>)
        f.draw(r, program, std::span(tangent_vertices_), std::span(indices_));
      else
        f.draw(r, program, std::span(vertices_), std::span(indices_));
    };
    const auto draw_parallax = [&](const shading::BumpUniforms& uniforms) {
      if (analytic_parallax_)
        draw(shading::ParallaxAnalyticProgram{uniforms});
      else
        draw(shading::ParallaxProgram{uniforms});
    };
    switch (layout_) {
      case BumpLayout::kThreePlanes:
        // left to right: texture mapping, normal mapping, parallax mapping
        place(-20.f);
        draw(shading::TextureMapProgram{u});
        place(0.f);
        draw(shading::NormalMapProgram{u});
        place(20.f);
        draw_parallax(u);
        break;
      case BumpLayout::kTexture:
        place(0.f);
        draw(shading::TextureMapProgram{u});
        break;
      case BumpLayout::kNormal:
        place(0.f);
        draw(shading::NormalMapProgram{u});
        break;
      case BumpLayout::kParallax:
        place(0.f);
        draw_parallax(u);
        break;
    }
    if (helpers_) helper_layer_.draw(r, f, vp, line_aa_);
  }

 private:
  BumpLayout layout_;
  bool helpers_;
  bool line_aa_;
  Camera camera_;
  raster::ClearValues clear_;
  glm::vec3 rotation_speed_;
  bool analytic_parallax_;
  textures::Texture2D albedo_, normal_, height_;
  shading::BumpUniforms uniforms_;
  std::vector<shading::MeshVertex> vertices_;
  std::vector<shading::TangentVertex> tangent_vertices_;
  std::vector<uint32_t> indices_;
  HelperLayer helper_layer_;
};

}  // namespace

std::unique_ptr<Scene> make_bump_scene(const BumpOptions& o) { return std::make_unique<BumpScene>(o); }

BumpOptions::BumpOptions(BumpLayout l) : layout(l) {
  camera.position = {0.f, 0.f, l == BumpLayout::kThreePlanes ? 40.f : 12.f};
}

void BumpOptions::describe(ParamList& p) {
  CommonOptions::describe(p);
  TextureOptions::describe(p);
  p.key("bump.light_position", light_position, "Point light position (world)");
  p.key("bump.ambient", ambient, "Ambient factor, >= 0");
  p.key("bump.diffuse", diffuse, "Diffuse RGB, each >= 0");
  p.key("bump.specular", specular, "Specular RGB, each >= 0");
  p.key("bump.shininess", shininess, "Specular exponent, > 0");
  p.key("bump.parallax_scale", parallax_scale, "Parallax: uv' = uv + (h * scale + bias) * E.xy");
  p.key("bump.parallax_bias", parallax_bias, "Parallax bias (see bump.parallax_scale)");
  p.value("parallax-lod", parallax_lod,
          "Parallax's albedo and normal-map LOD: quad (uv''s 2x2 quad differences, as a GPU) or analytic (uv's "
          "derivatives: faster on small triangles, off from a GPU at brick edges; a speed knob)");
  p.key("bump.albedo", albedo, "Albedo image file (replaces the procedural bricks)").option("albedo");
  p.key("bump.normal_map", normal_map, "Tangent-space normal map image file").option("normal-map");
  p.key("bump.height_map", height_map, "Height map image file (grey)").option("height-map");
}

void BumpOptions::validate() const {
  CommonOptions::validate();
  TextureOptions::validate();
  check_finite_vec("bump.light_position", light_position);
  check_closed_range("bump.ambient", ambient, 0.f, kMaxFactor);
  for (int c = 0; c < 3; ++c) check_closed_range("bump.diffuse", diffuse[c], 0.f, kMaxFactor);
  for (int c = 0; c < 3; ++c) check_closed_range("bump.specular", specular[c], 0.f, kMaxFactor);
  check_open_range("bump.shininess", shininess, 0.f, kMaxShininess);
  check_closed_range("bump.parallax_scale", parallax_scale, -kMaxParallax, kMaxParallax);
  check_closed_range("bump.parallax_bias", parallax_bias, -kMaxParallax, kMaxParallax);
  if (parallax_lod != "quad" && parallax_lod != "analytic")
    throw std::runtime_error("--parallax-lod must be quad or analytic, not '" + parallax_lod + "'");
  check_input_file("bump.albedo (--albedo)", albedo);
  check_input_file("bump.normal_map (--normal-map)", normal_map);
  check_input_file("bump.height_map (--height-map)", height_map);
}

void bump_textures(const BumpOptions& o, std::vector<TextureImage>& out) {
  const auto add = [&](const char* name, const textures::Texture2D& t) {
    // level 0 flipped back so that the file's top row is v = 1 (as save_texture_level)
    const int w = t.width(0), h = t.height(0);
    const std::vector<uint32_t> texels = t.level_rgba8(0);
    TextureImage img{name, w, h, std::vector<uint32_t>(texels.size())};
    for (int y = 0; y < h; ++y) std::copy_n(&texels[size_t(y) * w], w, &img.texels[size_t(h - 1 - y) * w]);
    out.push_back(std::move(img));
  };
  textures::BrickTextures b = textures::make_brick_textures(o.texture_size);
  add("albedo.png", o.albedo.empty() ? b.albedo : textures::load_texture2d(o.albedo));
  add("normal.png", o.normal_map.empty() ? b.normal : textures::load_texture2d(o.normal_map));
  add("height.png", o.height_map.empty() ? b.height : textures::load_texture2d(o.height_map));
}

namespace {
SceneType bump_type(const char* name, const char* description, BumpLayout layout) {
  return {name, description, [layout] {
            auto c = std::make_unique<ConfigOf<BumpOptions>>(make_bump_scene, bump_textures);
            c->options = BumpOptions(layout);
            return c;
          }};
}
}  // namespace

SceneType bump_scene_type() {
  return bump_type("bump", "texture, normal and parallax mapping of a brick wall on three planes",
                   BumpLayout::kThreePlanes);
}
SceneType texture_scene_type() {
  return bump_type("texture", "texture mapping of the brick wall, one plane filling the frame", BumpLayout::kTexture);
}
SceneType normal_scene_type() {
  return bump_type("normal", "normal mapping (tangent-space, Blinn-Phong) of the brick wall, one plane",
                   BumpLayout::kNormal);
}
SceneType parallax_scene_type() {
  return bump_type("parallax", "parallax mapping of the brick wall, one plane", BumpLayout::kParallax);
}

}  // namespace scenes
