// The Scene interface's shared parts and the helper layer.
#include "scenes/scene.h"

#include <stdexcept>

#include "scenes/geometry.h"
#include "scenes/helpers.h"
#include "scenes/mesh_io.h"
#include "shading/basic.h"

namespace scenes {

void Scene::render(raster::Renderer& r, const raster::RenderTarget& target, double t) {
  record(r, frame_, target, t);
  frame_.render(r);
}

void Scene::record(raster::Renderer& r, raster::Frame& f, const raster::RenderTarget& target, double t) {
  draw_frame(r, f, target, t);
  counters_ = f.counters();  // final once the draws are recorded
}

glm::mat4 Scene::jittered(const glm::mat4& proj, const raster::RenderTarget& target) const {
  if (settings_.jitter_x == 0.f && settings_.jitter_y == 0.f) return proj;
  // Sampling at (i + 0.5 + jx, j + 0.5 + jy) = moving the image by (-jx, -jy) pixels:
  // NDC x by -2 jx / W, NDC y (up) by +2 jy / H, applied after the projection.
  glm::mat4 t(1.f);
  t[3][0] = -2.f * settings_.jitter_x / float(target.width);
  t[3][1] = 2.f * settings_.jitter_y / float(target.height);
  return t * proj;
}

raster::ClearValues clear_values() {
  raster::ClearValues cv;
  cv.colour[0] = cv.colour[1] = cv.colour[2] = float(0xEE) / 255.f;
  cv.colour[3] = 1.f;
  cv.depth = 1.f;
  return cv;
}

glm::dvec3 rotation_angles(const glm::vec3& speed, double t) {
  return {animation_angle(double(speed.x) * t), animation_angle(double(speed.y) * t),
          animation_angle(double(speed.z) * t)};
}

namespace {
void to_lines(const LineData& d, std::vector<shading::LineVertex>& v, std::vector<uint32_t>& idx) {
  for (size_t i = 0; i < d.positions.size(); ++i) {
    v.push_back({d.positions[i], d.colours[i]});
    idx.push_back(uint32_t(i));
  }
}
}  // namespace

HelperLayer::HelperLayer() {
  to_lines(grid_helper(100.f, 10, 0xFFC0CB, 0x8F8F8F), grid_, grid_idx_);
  to_lines(axes_helper(50.f), axes_, axes_idx_);
}

void HelperLayer::draw(raster::Renderer& r, raster::Frame& f, const glm::mat4& view_proj, bool smooth) const {
  shading::VertexColourProgram p;
  p.mvp = view_proj;
  raster::DrawState st;
  st.cull = raster::CullMode::kNone;
  st.smooth_lines = smooth;
  f.draw_lines(r, p, std::span(grid_), std::span(grid_idx_), st);
  f.draw_lines(r, p, std::span(axes_), std::span(axes_idx_), st);
}

MeshData object_mesh(const CommonOptions& o, MeshData built_in, const std::string& scene, MeshNeeds needs) {
  if (o.mesh.empty()) return built_in;
  MeshLoadInfo info;
  MeshData m = load_mesh(o.mesh, &info);
  if (needs.uvs) require_uvs(info, scene);
  if (needs.tangents && m.tangents.empty()) compute_tangents(m);
  if (o.mesh_fit) fit_mesh(m, bounding_sphere(built_in));
  return m;
}

std::vector<shading::MeshVertex> interleave(const MeshData& mesh) {
  std::vector<shading::MeshVertex> v(mesh.positions.size());
  for (size_t i = 0; i < v.size(); ++i) {
    v[i].position = mesh.positions[i];
    v[i].normal = i < mesh.normals.size() ? mesh.normals[i] : glm::vec3(0.f);
    v[i].uv = i < mesh.uvs.size() ? mesh.uvs[i] : glm::vec2(0.f);
  }
  return v;
}

}  // namespace scenes
