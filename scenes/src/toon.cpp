// Scene "toon": a rotating torus with the four-band toon shader (docs/scenes.md, Scene "toon").
#include "scenes/toon.h"

#include "scenes/camera.h"
#include "scenes/geometry.h"
#include "scenes/registry.h"
#include "scenes/scene.h"
#include "shading/toon.h"

namespace scenes {

namespace {

class ToonScene final : public Scene {
 public:
  explicit ToonScene(const ToonOptions& o) : helpers_(o.helpers), line_aa_(o.line_aa), fast_rsqrt_(o.fast_rsqrt) {
    const MeshData torus = torus_geometry(2.f, 0.5f, 16, 50);
    vertices_ = interleave(torus);
    indices_ = torus.indices;
    camera_.position = {0.f, 0.f, 5.f};
    camera_.target = {0.f, 0.f, 0.f};
  }
  std::string name() const override { return "toon"; }
  const Camera& camera() const override { return camera_; }

 protected:
  void draw_frame(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double t) override {
    const glm::mat4 vp = jittered(camera_.proj(float(target.width) / float(target.height)), target) * camera_.view();
    // rotated by (-t/2, t/2, 0) (docs/scenes.md); the angle in double, reduced beyond a
    // half turn (animation_angle), so that frames at large times stay distinct
    const double a = animation_angle(0.5 * t);
    const glm::mat4 model = model_matrix(glm::vec3(0.f), glm::dvec3(-a, a, 0.0));
    shading::ToonProgram prog;
    prog.fast_rsqrt = fast_rsqrt_;
    prog.mvp = vp * model;
    prog.normal_matrix = normal_matrix(model);
    f.begin(target, clear_values(), settings_.frame);
    f.draw(r, prog, std::span(vertices_), std::span(indices_));
    if (helpers_) helper_layer_.draw(r, f, vp, line_aa_);
  }

 private:
  bool helpers_;
  bool line_aa_;
  bool fast_rsqrt_;
  Camera camera_;
  std::vector<shading::MeshVertex> vertices_;
  std::vector<uint32_t> indices_;
  HelperLayer helper_layer_;
};

}  // namespace

std::unique_ptr<Scene> make_toon_scene(const ToonOptions& o) { return std::make_unique<ToonScene>(o); }

SceneType toon_scene_type() {
  return {"toon", "a rotating torus in four toon bands, with the grid and axes helpers",
          [] { return std::make_unique<ConfigOf<ToonOptions>>(make_toon_scene); }};
}

}  // namespace scenes
