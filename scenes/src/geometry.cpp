// Geometry generators matching three.js's; see geometry.h for the layouts.
#include "scenes/geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace scenes {
namespace {

constexpr double kPi = std::numbers::pi;

// A double-precision vector for the intermediate maths, as JavaScript computes it.
struct D3 {
  double x = 0, y = 0, z = 0;
};
D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
// three.js Vector3.normalize: divide by the length, or by 1 when the length is 0.
D3 normalize(D3 a) {
  double len = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
  if (len == 0) len = 1;
  return {a.x / len, a.y / len, a.z / len};
}

glm::vec3 to_f(D3 a) { return {float(a.x), float(a.y), float(a.z)}; }
glm::vec3 to_f(double x, double y, double z) { return {float(x), float(y), float(z)}; }
glm::vec2 to_f(double u, double v) { return {float(u), float(v)}; }

void push_tri(MeshData& m, uint32_t a, uint32_t b, uint32_t c) {
  m.indices.push_back(a);
  m.indices.push_back(b);
  m.indices.push_back(c);
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

MeshData torus_geometry(float radius, float tube, int radial_segments, int tubular_segments) {
  MeshData m;
  const double R = radius, r = tube, arc = 2 * kPi;
  const int nr = std::max(radial_segments, 0), nt = std::max(tubular_segments, 0);
  if (nr == 0 || nt == 0) return m;
  m.positions.reserve(size_t(nr + 1) * (nt + 1));

  // vertices: j around the tube cross-section (major), i around the ring (minor)
  for (int j = 0; j <= nr; ++j) {
    const double v = double(j) / nr * 2 * kPi;
    for (int i = 0; i <= nt; ++i) {
      const double u = double(i) / nt * arc;
      const D3 p{(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)};
      const D3 centre{R * std::cos(u), R * std::sin(u), 0};
      m.positions.push_back(to_f(p));
      m.normals.push_back(to_f(normalize(p - centre)));
      m.uvs.push_back(to_f(double(i) / nt, double(j) / nr));
    }
  }

  // indices: two triangles per quad
  for (int j = 1; j <= nr; ++j) {
    for (int i = 1; i <= nt; ++i) {
      const uint32_t a = (nt + 1) * j + i - 1;
      const uint32_t b = (nt + 1) * (j - 1) + i - 1;
      const uint32_t c = (nt + 1) * (j - 1) + i;
      const uint32_t d = (nt + 1) * j + i;
      push_tri(m, a, b, d);
      push_tri(m, b, c, d);
    }
  }
  return m;
}

MeshData plane_geometry(float width, float height, int width_segments, int height_segments) {
  MeshData m;
  const int gx = std::max(width_segments, 1), gy = std::max(height_segments, 1);
  const int gx1 = gx + 1, gy1 = gy + 1;
  const double half_w = double(width) / 2, half_h = double(height) / 2;
  const double seg_w = double(width) / gx, seg_h = double(height) / gy;

  // vertices: rows from the top (y = +h/2) to the bottom
  for (int iy = 0; iy < gy1; ++iy) {
    const double y = iy * seg_h - half_h;
    for (int ix = 0; ix < gx1; ++ix) {
      const double x = ix * seg_w - half_w;
      m.positions.push_back(to_f(x, -y, 0));
      m.normals.emplace_back(0, 0, 1);
      m.uvs.push_back(to_f(double(ix) / gx, 1 - double(iy) / gy));
      m.tangents.emplace_back(1, 0, 0, 1);
    }
  }

  // indices
  for (int iy = 0; iy < gy; ++iy) {
    for (int ix = 0; ix < gx; ++ix) {
      const uint32_t a = ix + gx1 * iy;
      const uint32_t b = ix + gx1 * (iy + 1);
      const uint32_t c = (ix + 1) + gx1 * (iy + 1);
      const uint32_t d = (ix + 1) + gx1 * iy;
      push_tri(m, a, b, d);
      push_tri(m, b, c, d);
    }
  }
  return m;
}

MeshData sphere_geometry(float radius, int width_segments, int height_segments) {
  MeshData m;
  const int ws = std::max(3, width_segments), hs = std::max(2, height_segments);
  const double r = radius;
  const double phi_start = 0, phi_length = 2 * kPi, theta_start = 0, theta_length = kPi;
  const double theta_end = std::min(theta_start + theta_length, kPi);

  // vertices: rows from the north pole (theta = 0) to the south pole
  for (int iy = 0; iy <= hs; ++iy) {
    const double v = double(iy) / hs;
    // the pole rows shift u by half a segment so each pole triangle gets a centred uv
    double u_offset = 0;
    if (iy == 0 && theta_start == 0)
      u_offset = 0.5 / ws;
    else if (iy == hs && theta_end == kPi)
      u_offset = -0.5 / ws;
    for (int ix = 0; ix <= ws; ++ix) {
      const double u = double(ix) / ws;
      const double phi = phi_start + u * phi_length, theta = theta_start + v * theta_length;
      const D3 p{-r * std::cos(phi) * std::sin(theta), r * std::cos(theta), r * std::sin(phi) * std::sin(theta)};
      m.positions.push_back(to_f(p));
      m.normals.push_back(to_f(normalize(p)));
      m.uvs.push_back(to_f(u + u_offset, 1 - v));
    }
  }

  // indices: skip the degenerate half of each quad touching a pole
  auto grid = [ws](int iy, int ix) { return uint32_t(iy * (ws + 1) + ix); };
  for (int iy = 0; iy < hs; ++iy) {
    for (int ix = 0; ix < ws; ++ix) {
      const uint32_t a = grid(iy, ix + 1), b = grid(iy, ix), c = grid(iy + 1, ix), d = grid(iy + 1, ix + 1);
      if (iy != 0 || theta_start > 0) push_tri(m, a, b, d);
      if (iy != hs - 1 || theta_end < kPi) push_tri(m, b, c, d);
    }
  }
  return m;
}

MeshData torus_knot_geometry(float radius, float tube, int tubular_segments, int radial_segments, int p, int q) {
  MeshData m;
  const int nt = std::max(tubular_segments, 0), nr = std::max(radial_segments, 0);
  if (nt == 0 || nr == 0 || p == 0) return m;
  const double R = radius, r = tube;

  // the (p, q) torus-knot curve
  auto curve = [&](double u) {
    const double cu = std::cos(u), su = std::sin(u);
    const double qu_over_p = double(q) / p * u;
    const double cs = std::cos(qu_over_p);
    return D3{R * (2 + cs) * 0.5 * cu, R * (2 + cs) * su * 0.5, R * std::sin(qu_over_p) * 0.5};
  };

  // vertices: i along the curve (major), j around the tube (minor)
  for (int i = 0; i <= nt; ++i) {
    const double u = double(i) / nt * p * kPi * 2;
    // frame from the current point and one slightly ahead
    const D3 P1 = curve(u), P2 = curve(u + 0.01);
    const D3 T = P2 - P1;
    D3 N = P2 + P1;
    D3 B = cross(T, N);
    N = cross(B, T);
    B = normalize(B);
    N = normalize(N);
    for (int j = 0; j <= nr; ++j) {
      const double v = double(j) / nr * kPi * 2;
      const double cx = -r * std::cos(v), cy = r * std::sin(v);
      const D3 vert{P1.x + (cx * N.x + cy * B.x), P1.y + (cx * N.y + cy * B.y), P1.z + (cx * N.z + cy * B.z)};
      m.positions.push_back(to_f(vert));
      m.normals.push_back(to_f(normalize(vert - P1)));
      m.uvs.push_back(to_f(double(i) / nt, double(j) / nr));
    }
  }

  // indices
  for (int j = 1; j <= nt; ++j) {
    for (int i = 1; i <= nr; ++i) {
      const uint32_t a = (nr + 1) * (j - 1) + (i - 1);
      const uint32_t b = (nr + 1) * j + (i - 1);
      const uint32_t c = (nr + 1) * j + i;
      const uint32_t d = (nr + 1) * (j - 1) + i;
      push_tri(m, a, b, d);
      push_tri(m, b, c, d);
    }
  }
  return m;
}

MeshData cylinder_geometry(float radius_top, float radius_bottom, float height, int radial_segments,
                           int height_segments, bool open_ended) {
  MeshData m;
  const int rs = std::max(radial_segments, 0), hs = std::max(height_segments, 0);
  if (rs == 0 || hs == 0) return m;
  const double r_top = radius_top, r_bot = radius_bottom, h = height;
  const double half_h = h / 2, theta_start = 0, theta_length = 2 * kPi;
  uint32_t index = 0;

  // torso: rows from the top (v = 0) down, columns around Y starting at +Z
  {
    const double slope = (r_bot - r_top) / h;
    std::vector<std::vector<uint32_t>> rows;
    for (int y = 0; y <= hs; ++y) {
      std::vector<uint32_t> row;
      const double v = double(y) / hs;
      const double rad = v * (r_bot - r_top) + r_top;
      for (int x = 0; x <= rs; ++x) {
        const double u = double(x) / rs;
        const double theta = u * theta_length + theta_start;
        const double s = std::sin(theta), c = std::cos(theta);
        m.positions.push_back(to_f(rad * s, -v * h + half_h, rad * c));
        m.normals.push_back(to_f(normalize(D3{s, slope, c})));
        m.uvs.push_back(to_f(u, 1 - v));
        row.push_back(index++);
      }
      rows.push_back(std::move(row));
    }
    for (int x = 0; x < rs; ++x) {
      for (int y = 0; y < hs; ++y) {
        const uint32_t a = rows[y][x], b = rows[y + 1][x], c = rows[y + 1][x + 1], d = rows[y][x + 1];
        if (r_top > 0) push_tri(m, a, b, d);
        if (r_bot > 0) push_tri(m, b, c, d);
      }
    }
  }

  // caps: one centre vertex per segment (each with its own uv), then the rim
  auto cap = [&](bool top) {
    const uint32_t centre_start = index;
    const double rad = top ? r_top : r_bot;
    const double sign = top ? 1 : -1;
    for (int x = 1; x <= rs; ++x) {
      m.positions.push_back(to_f(0, half_h * sign, 0));
      m.normals.push_back(to_f(0, sign, 0));
      m.uvs.emplace_back(0.5f, 0.5f);
      ++index;
    }
    const uint32_t centre_end = index;
    for (int x = 0; x <= rs; ++x) {
      const double u = double(x) / rs;
      const double theta = u * theta_length + theta_start;
      const double c = std::cos(theta), s = std::sin(theta);
      m.positions.push_back(to_f(rad * s, half_h * sign, rad * c));
      m.normals.push_back(to_f(0, sign, 0));
      m.uvs.push_back(to_f(c * 0.5 + 0.5, s * 0.5 * sign + 0.5));
      ++index;
    }
    for (int x = 0; x < rs; ++x) {
      const uint32_t c = centre_start + x, i = centre_end + x;
      if (top)
        push_tri(m, i, i + 1, c);
      else
        push_tri(m, i + 1, i, c);
    }
  };
  if (!open_ended) {
    if (r_top > 0) cap(true);
    if (r_bot > 0) cap(false);
  }
  return m;
}

MeshData box_geometry(float width, float height, float depth) {
  MeshData m;
  // One face of the box as three.js's build_plane: axes u, v, w (0 = x, 1 = y, 2 = z),
  // directions udir / vdir, face size w x h at distance depth / 2 along w.
  auto build_plane = [&m](int u, int v, int w, double udir, double vdir, double fw, double fh, double fd) {
    const int gx = 1, gy = 1, gx1 = gx + 1, gy1 = gy + 1;
    const double seg_w = fw / gx, seg_h = fh / gy;
    const double half_w = fw / 2, half_h = fh / 2, half_d = fd / 2;
    const uint32_t base = uint32_t(m.positions.size());
    for (int iy = 0; iy < gy1; ++iy) {
      const double y = iy * seg_h - half_h;
      for (int ix = 0; ix < gx1; ++ix) {
        const double x = ix * seg_w - half_w;
        double pos[3], nrm[3];
        pos[u] = x * udir;
        pos[v] = y * vdir;
        pos[w] = half_d;
        nrm[u] = 0;
        nrm[v] = 0;
        nrm[w] = fd > 0 ? 1 : -1;
        m.positions.push_back(to_f(pos[0], pos[1], pos[2]));
        m.normals.push_back(to_f(nrm[0], nrm[1], nrm[2]));
        m.uvs.push_back(to_f(double(ix) / gx, 1 - double(iy) / gy));
      }
    }
    for (int iy = 0; iy < gy; ++iy) {
      for (int ix = 0; ix < gx; ++ix) {
        const uint32_t a = base + ix + gx1 * iy;
        const uint32_t b = base + ix + gx1 * (iy + 1);
        const uint32_t c = base + (ix + 1) + gx1 * (iy + 1);
        const uint32_t d = base + (ix + 1) + gx1 * iy;
        push_tri(m, a, b, d);
        push_tri(m, b, c, d);
      }
    }
  };
  const double W = width, H = height, D = depth;
  build_plane(2, 1, 0, -1, -1, D, H, W);   // +X
  build_plane(2, 1, 0, 1, -1, D, H, -W);   // -X
  build_plane(0, 2, 1, 1, 1, W, D, H);     // +Y
  build_plane(0, 2, 1, 1, -1, W, D, -H);   // -Y
  build_plane(0, 1, 2, 1, -1, W, H, D);    // +Z
  build_plane(0, 1, 2, -1, -1, W, H, -D);  // -Z
  return m;
}

MeshValidation validate_mesh(const MeshData& mesh) {
  MeshValidation r;
  const std::size_t n = mesh.positions.size();
  r.attribute_size_mismatch =
      mesh.normals.size() != n || mesh.uvs.size() != n || (!mesh.tangents.empty() && mesh.tangents.size() != n);
  r.index_count_not_multiple_of3 = mesh.indices.size() % 3 != 0;

  // per-vertex attributes
  std::vector<bool> bad_pos(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(mesh.positions[i])) {
      bad_pos[i] = true;
      ++r.non_finite_positions;
    }
  }
  for (const glm::vec3& nrm : mesh.normals)
    if (!finite(nrm)) ++r.non_finite_normals;

  // indices and whole triangles (a trailing partial triangle is ignored)
  for (uint32_t idx : mesh.indices)
    if (idx >= n) ++r.out_of_range_indices;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    bool bad = false;
    for (int k = 0; k < 3; ++k) {
      const uint32_t idx = mesh.indices[t + k];
      bad = bad || idx >= n || bad_pos[idx];
    }
    if (bad) ++r.bad_triangles;
  }
  return r;
}

}  // namespace scenes
