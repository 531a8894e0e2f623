// Scene "bump": three planes side by side, texture mapping, normal mapping and
// parallax mapping of one brick wall (docs/scenes.md, Scene "bump").
#include "scenes/bump.h"

#include <algorithm>
#include <stdexcept>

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

class BumpScene final : public Scene {
 public:
  explicit BumpScene(const BumpOptions& o) : helpers_(o.helpers), line_aa_(o.line_aa) {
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

    const MeshData plane = plane_geometry(15.f, 15.f, 100, 100);
    vertices_ = interleave(plane);
    // the lit programs' vertices: the plane's tangents with handedness +1 (b = cross(n, t))
    for (size_t i = 0; i < vertices_.size(); ++i) {
      const shading::MeshVertex& m = vertices_[i];
      tangent_vertices_.push_back({m.position, m.normal, m.uv, glm::vec4(plane.tangents[i], 1.f)});
    }
    indices_ = plane.indices;
    camera_.position = {0.f, 0.f, 40.f};
    camera_.target = {0.f, 0.f, 0.f};
    uniforms_.camera_position = camera_.position;
  }
  std::string name() const override { return "bump"; }
  const Camera& camera() const override { return camera_; }

 protected:
  void draw_frame(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double) override {
    const glm::mat4 vp = jittered(camera_.proj(float(target.width) / float(target.height)), target) * camera_.view();
    f.begin(target, clear_values(), settings_.frame);
    // Left to right: texture mapping, normal mapping, parallax mapping (static scene).
    shading::BumpUniforms u = uniforms_;
    u.view_proj = vp;
    u.model = model_matrix(glm::vec3(-20.f, 0.f, 0.f), glm::vec3(0.f));
    u.normal_matrix = normal_matrix(u.model);
    f.draw(r, shading::TextureMapProgram{u}, std::span(vertices_), std::span(indices_));
    u.model = model_matrix(glm::vec3(0.f, 0.f, 0.f), glm::vec3(0.f));
    u.normal_matrix = normal_matrix(u.model);
    f.draw(r, shading::NormalMapProgram{u}, std::span(tangent_vertices_), std::span(indices_));
    u.model = model_matrix(glm::vec3(20.f, 0.f, 0.f), glm::vec3(0.f));
    u.normal_matrix = normal_matrix(u.model);
    f.draw(r, shading::ParallaxProgram{u}, std::span(tangent_vertices_), std::span(indices_));
    if (helpers_) helper_layer_.draw(r, f, vp, line_aa_);
  }

 private:
  bool helpers_;
  bool line_aa_;
  Camera camera_;
  textures::Texture2D albedo_, normal_, height_;
  shading::BumpUniforms uniforms_;
  std::vector<shading::MeshVertex> vertices_;
  std::vector<shading::TangentVertex> tangent_vertices_;
  std::vector<uint32_t> indices_;
  HelperLayer helper_layer_;
};

}  // namespace

std::unique_ptr<Scene> make_bump_scene(const BumpOptions& o) { return std::make_unique<BumpScene>(o); }

void BumpOptions::describe(ParamList& p) {
  CommonOptions::describe(p);
  TextureOptions::describe(p);
  p.value("albedo", albedo, "Albedo image file (replaces the procedural bricks)");
  p.value("normal-map", normal_map, "Tangent-space normal map image file");
  p.value("height-map", height_map, "Height map image file (grey)");
}

void BumpOptions::validate() const {
  TextureOptions::validate();
  check_input_file("--albedo", albedo);
  check_input_file("--normal-map", normal_map);
  check_input_file("--height-map", height_map);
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

SceneType bump_scene_type() {
  return {"bump", "texture, normal and parallax mapping of a brick wall on three planes",
          [] { return std::make_unique<ConfigOf<BumpOptions>>(make_bump_scene, bump_textures); }};
}

}  // namespace scenes
