// Normal and tangent generation, bounding sphere and fit for meshes read from files
// (mesh_io.h). Everything is accumulated in double and stored as float, so the
// results do not depend on the triangle order beyond the last float rounding.
// Normals: each triangle adds cross(b - a, c - a) (its normal scaled by twice its
// area) times its angle at the vertex; the angle factor makes the result independent
// of how a flat face is split into triangles, the area factor lets large faces
// outweigh slivers. Tangents follow the per-triangle uv gradient method (Lengyel) the
// glTF specification refers to, with the same weights, then Gram-Schmidt against the
// vertex normal and the handedness from the dP/dv gradient.
#include "mesh_normals.h"

#include <cmath>
#include <glm/geometric.hpp>

#include "scenes/mesh_io.h"

namespace scenes {
namespace {

using D3 = glm::dvec3;

// the angle at a between the edges towards b and c (0 for a zero-length edge)
double corner_angle(const D3& a, const D3& b, const D3& c) {
  const D3 u = b - a, v = c - a;
  const double s = glm::length(glm::cross(u, v)), d = glm::dot(u, v);
  if (s == 0 && d == 0) return 0;
  return std::atan2(s, d);
}

// a unit vector perpendicular to n (n unit or zero): +X projected off n, or +Y when n
// is close to X; (1, 0, 0) for a zero n
glm::vec3 any_perpendicular(const D3& n) {
  const D3 axis = std::abs(n.x) < 0.9 ? D3(1, 0, 0) : D3(0, 1, 0);
  const D3 t = axis - n * glm::dot(n, axis);
  const double len = glm::length(t);
  return len > 0 ? glm::vec3(t / len) : glm::vec3(1, 0, 0);
}

// the area-times-angle weight of each corner of triangle (a, b, c) and its scaled normal
struct TriangleWeights {
  D3 cross;     // cross(b - a, c - a): the normal times twice the area
  double w[3];  // the corner angles (radians)
};

TriangleWeights triangle_weights(const D3& a, const D3& b, const D3& c) {
  return {glm::cross(b - a, c - a), {corner_angle(a, b, c), corner_angle(b, c, a), corner_angle(c, a, b)}};
}

}  // namespace

void compute_normals_grouped(MeshData& mesh, const std::vector<uint32_t>& group, std::size_t group_count) {
  const std::size_t n = mesh.positions.size();
  mesh.normals.resize(n);
  std::vector<D3> sum(group_count, D3(0));
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t idx[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
    if (idx[0] >= n || idx[1] >= n || idx[2] >= n) continue;
    const TriangleWeights tw =
        triangle_weights(D3(mesh.positions[idx[0]]), D3(mesh.positions[idx[1]]), D3(mesh.positions[idx[2]]));
    for (int k = 0; k < 3; ++k) {
      const uint32_t g = group[idx[k]];
      if (g != kNoGroup) sum[g] += tw.cross * tw.w[k];
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    const uint32_t g = group[v];
    if (g == kNoGroup) continue;
    const double len = glm::length(sum[g]);
    mesh.normals[v] = len > 0 && std::isfinite(len) ? glm::vec3(sum[g] / len) : glm::vec3(0, 0, 1);
  }
}

void compute_normals(MeshData& mesh) {
  std::vector<uint32_t> group(mesh.positions.size());
  for (std::size_t v = 0; v < group.size(); ++v) group[v] = uint32_t(v);
  compute_normals_grouped(mesh, group, group.size());
}

void compute_tangents(MeshData& mesh) {
  const std::size_t n = mesh.positions.size();
  const bool have_uvs = mesh.uvs.size() == n;
  std::vector<D3> sdir(n, D3(0)), tdir(n, D3(0));
  if (have_uvs) {
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
      if (i0 >= n || i1 >= n || i2 >= n) continue;
      const D3 p0(mesh.positions[i0]), p1(mesh.positions[i1]), p2(mesh.positions[i2]);
      const glm::dvec2 uv0(mesh.uvs[i0]), uv1(mesh.uvs[i1]), uv2(mesh.uvs[i2]);
      const D3 e1 = p1 - p0, e2 = p2 - p0;
      const glm::dvec2 d1 = uv1 - uv0, d2 = uv2 - uv0;
      const double r = d1.x * d2.y - d2.x * d1.y;
      if (r == 0 || !std::isfinite(r)) continue;  // no uv gradient
      // dP/du and dP/dv of the triangle's affine map from uv to position
      const D3 s = (e1 * d2.y - e2 * d1.y) / r, tv = (e2 * d1.x - e1 * d2.x) / r;
      const double ls = glm::length(s), lt = glm::length(tv);
      if (!(ls > 0) || !(lt > 0) || !std::isfinite(ls) || !std::isfinite(lt)) continue;
      const TriangleWeights tw = triangle_weights(p0, p1, p2);
      const double area2 = glm::length(tw.cross);
      const uint32_t idx[3] = {i0, i1, i2};
      for (int k = 0; k < 3; ++k) {
        sdir[idx[k]] += s / ls * (area2 * tw.w[k]);
        tdir[idx[k]] += tv / lt * (area2 * tw.w[k]);
      }
    }
  }
  mesh.tangents.assign(n, glm::vec4(1, 0, 0, 1));
  for (std::size_t v = 0; v < n; ++v) {
    D3 nrm = v < mesh.normals.size() ? D3(mesh.normals[v]) : D3(0, 0, 1);
    const double nl = glm::length(nrm);
    nrm = nl > 0 && std::isfinite(nl) ? nrm / nl : D3(0);
    // Gram-Schmidt: dP/du without its component along the normal
    const D3 t = sdir[v] - nrm * glm::dot(nrm, sdir[v]);
    const double tl = glm::length(t);
    // a gradient (nearly) along the normal has no usable tangent direction
    if (!(tl > 1e-12 * glm::length(sdir[v])) || !std::isfinite(tl)) {
      mesh.tangents[v] = glm::vec4(any_perpendicular(nrm), 1);
      continue;
    }
    const D3 tu = t / tl;
    const double w = glm::dot(glm::cross(nrm, tu), tdir[v]) < 0 ? -1 : 1;
    mesh.tangents[v] = glm::vec4(glm::vec3(tu), float(w));
  }
}

BoundingSphere bounding_sphere(const MeshData& mesh) {
  const std::size_t n = mesh.positions.size();
  std::vector<bool> used(n, mesh.indices.empty());
  for (uint32_t i : mesh.indices)
    if (i < n) used[i] = true;
  D3 lo(INFINITY), hi(-INFINITY);
  bool any = false;
  for (std::size_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    lo = glm::min(lo, D3(mesh.positions[v]));
    hi = glm::max(hi, D3(mesh.positions[v]));
    any = true;
  }
  if (!any) return {};
  const D3 c = (lo + hi) * 0.5;
  double r2 = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    const D3 d = D3(mesh.positions[v]) - c;
    r2 = std::max(r2, glm::dot(d, d));
  }
  return {glm::vec3(c), float(std::sqrt(r2))};
}

void fit_mesh(MeshData& mesh, const BoundingSphere& target) {
  const BoundingSphere src = bounding_sphere(mesh);
  if (src.radius == 0) return;
  if (src.radius == target.radius && src.centre == target.centre) return;  // keep the floats bit for bit
  const double s = double(target.radius) / double(src.radius);
  const D3 cs(src.centre), ct(target.centre);
  for (glm::vec3& p : mesh.positions) p = glm::vec3((D3(p) - cs) * s + ct);
}

}  // namespace scenes
