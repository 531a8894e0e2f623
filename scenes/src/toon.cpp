// Scene "toon": a rotating torus with the four-band toon shader (docs/scenes.md, Scene "toon").
#include "scenes/toon.h"

#include <stdexcept>

#include "scenes/camera.h"
#include "scenes/geometry.h"
#include "scenes/registry.h"
#include "scenes/scene.h"
#include "scenes/validate.h"
#include "shading/toon.h"

namespace scenes {

namespace {

class ToonScene final : public Scene {
 public:
  explicit ToonScene(const ToonOptions& o)
      : helpers_(o.helpers),
        line_aa_(o.line_aa),
        fast_rsqrt_(o.fast_rsqrt),
        camera_(o.camera),
        clear_(o.clear_values()),
        rotation_speed_(o.rotation_speed) {
    const MeshData torus = object_mesh(o, torus_geometry(2.f, 0.5f, 16, 50), "toon", {});
    vertices_ = interleave(torus);
    indices_ = torus.indices;
    light_ = glm::normalize(o.light);
    bands_ = o.bands;
  }
  std::string name() const override { return "toon"; }
  const Camera& camera() const override { return camera_; }

 protected:
  void draw_frame(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double t) override {
    const glm::mat4 vp = jittered(camera_.proj(float(target.width) / float(target.height)), target) * camera_.view();
    // rotated by model.rotation_speed * t, (-t/2, t/2, 0) by default (docs/scenes.md); the
    // angles in double, reduced beyond a half turn, so that frames at large times stay distinct
    const glm::mat4 model = model_matrix(glm::vec3(0.f), rotation_angles(rotation_speed_, t));
    shading::ToonProgram prog;
    prog.fast_rsqrt = fast_rsqrt_;
    prog.light_direction = light_;
    prog.bands = bands_;
    prog.mvp = vp * model;
    prog.normal_matrix = normal_matrix(model);
    f.begin(target, clear_, settings_.frame);
    f.draw(r, prog, std::span(vertices_), std::span(indices_));
    if (helpers_) helper_layer_.draw(r, f, vp, line_aa_);
  }

 private:
  bool helpers_;
  bool line_aa_;
  bool fast_rsqrt_;
  Camera camera_;
  raster::ClearValues clear_;
  glm::vec3 rotation_speed_;
  glm::vec3 light_;
  shading::ToonBands bands_;
  std::vector<shading::MeshVertex> vertices_;
  std::vector<uint32_t> indices_;
  HelperLayer helper_layer_;
};

}  // namespace

ToonOptions::ToonOptions() {
  camera.position = {0.f, 0.f, 5.f};
  rotation_speed = {-0.5f, 0.5f, 0.f};
}

void ToonOptions::describe(ParamList& p) {
  CommonOptions::describe(p);
  p.key("toon.light", light, "Direction towards the light (normalized)");
  p.key("toon.thresholds", bands.thresholds, "Band bounds on N.L, three descending numbers");
  p.key("toon.colors", bands.colors, "Band colours, four RGBA in 0..1, brightest first");
}

void ToonOptions::validate() const {
  CommonOptions::validate();
  check_direction("toon.light", light);
  const glm::vec3& thresholds = bands.thresholds;
  if (!(thresholds[0] > thresholds[1] && thresholds[1] > thresholds[2]))
    throw std::runtime_error("toon.thresholds must be three descending numbers, not [" + number_text(thresholds[0]) +
                             ", " + number_text(thresholds[1]) + ", " + number_text(thresholds[2]) + "]");
  for (const glm::vec4& c : bands.colors)
    for (int k = 0; k < 4; ++k) check_unit("toon.colors", c[k]);
}

std::unique_ptr<Scene> make_toon_scene(const ToonOptions& o) { return std::make_unique<ToonScene>(o); }

SceneType toon_scene_type() {
  return {"toon", "a rotating torus in four toon bands, with the grid and axes helpers",
          [] { return std::make_unique<ConfigOf<ToonOptions>>(make_toon_scene); }};
}

}  // namespace scenes
