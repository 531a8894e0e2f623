// Geometry generators against three.js's definitions (vertex order, indices,
// normals, uvs) and the mesh validator.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <numbers>

#include "scenes/geometry.h"
#include "scenes/helpers.h"

using namespace scenes;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kEps = 1e-5f;

void expect_vec3_near(glm::vec3 a, glm::vec3 b, float eps = kEps) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

void expect_unit_normals(const MeshData& m) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (std::size_t i = 0; i < m.normals.size(); ++i)
    ASSERT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-5f) << "vertex " << i;
}

// Every triangle faces outwards: its geometric normal agrees with the vertex normals.
// Degenerate triangles (zero area) are reported as failures too.
void expect_outward_counter_clockwise(const MeshData& m) {
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const uint32_t i0 = m.indices[t], i1 = m.indices[t + 1], i2 = m.indices[t + 2];
    const glm::vec3 n = glm::cross(m.positions[i1] - m.positions[i0], m.positions[i2] - m.positions[i0]);
    ASSERT_GT(glm::length(n), 0.0f) << "degenerate triangle " << t / 3;
    const glm::vec3 avg = m.normals[i0] + m.normals[i1] + m.normals[i2];
    ASSERT_GT(glm::dot(n, avg), 0.0f) << "triangle " << t / 3 << " faces inwards";
  }
}

}  // namespace

// ---- torus ------------------------------------------------------------------------

TEST(Torus, VertexAndIndexCounts) {
  const MeshData m = torus_geometry(2, 0.5f, 16, 50);
  EXPECT_EQ(m.positions.size(), 17u * 51u);
  EXPECT_EQ(m.uvs.size(), 17u * 51u);
  EXPECT_EQ(m.indices.size(), 6u * 16u * 50u);
  EXPECT_TRUE(validate_mesh(m).ok());
}

TEST(Torus, IndicesFollowThreeJsQuadOrder) {
  // radial 2, tubular 3: row stride 4; quad (j=1, i=1): a=4, b=0, c=1, d=5
  const MeshData m = torus_geometry(1, 0.4f, 2, 3);
  ASSERT_EQ(m.indices.size(), 36u);
  const uint32_t first[12] = {4, 0, 5, 0, 1, 5, 5, 1, 6, 1, 2, 6};
  for (int k = 0; k < 12; ++k) EXPECT_EQ(m.indices[k], first[k]) << k;
  // last quad (j=2, i=3): a=10, b=6, c=7, d=11
  const uint32_t last[6] = {10, 6, 11, 6, 7, 11};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(m.indices[30 + k], last[k]) << k;
}

TEST(Torus, PositionsNormalsUvsMatchDefinition) {
  const int radial = 4, tubular = 6;
  const double R = 2, r = 0.5;
  const MeshData m = torus_geometry(float(R), float(r), radial, tubular);
  for (int j = 0; j <= radial; ++j) {
    for (int i = 0; i <= tubular; ++i) {
      const std::size_t k = std::size_t(j) * (tubular + 1) + i;
      const double u = double(i) / tubular * 2 * kPi, v = double(j) / radial * 2 * kPi;
      const glm::vec3 p((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
      expect_vec3_near(m.positions[k], p);
      expect_vec3_near(m.normals[k], glm::normalize(p - glm::vec3(R * std::cos(u), R * std::sin(u), 0)));
      EXPECT_FLOAT_EQ(m.uvs[k].x, float(double(i) / tubular));
      EXPECT_FLOAT_EQ(m.uvs[k].y, float(double(j) / radial));
    }
  }
  // spot value: vertex 0 is the outer equator at u = 0, normal +X
  expect_vec3_near(m.positions[0], {2.5f, 0, 0});
  expect_vec3_near(m.normals[0], {1, 0, 0});
}

TEST(Torus, NormalsAreUnitAndTrianglesFaceOutwards) {
  const MeshData m = torus_geometry(2, 0.5f, 16, 50);
  expect_unit_normals(m);
  expect_outward_counter_clockwise(m);
}

// ---- plane ------------------------------------------------------------------------

TEST(Plane, CountsIndicesAndLayout) {
  const MeshData m = plane_geometry(15, 15, 100, 100);
  EXPECT_EQ(m.positions.size(), 101u * 101u);
  EXPECT_EQ(m.indices.size(), 6u * 100u * 100u);
  EXPECT_EQ(m.tangents.size(), m.positions.size());
  EXPECT_TRUE(validate_mesh(m).ok());

  const MeshData s = plane_geometry(2, 4, 2, 1);
  // rows from the top: vertex 0 = top-left (-1, +2), vertex 5 = bottom-right (1, -2)
  expect_vec3_near(s.positions[0], {-1, 2, 0});
  expect_vec3_near(s.positions[2], {1, 2, 0});
  expect_vec3_near(s.positions[3], {-1, -2, 0});
  expect_vec3_near(s.positions[5], {1, -2, 0});
  EXPECT_EQ(s.uvs[0], glm::vec2(0, 1));
  EXPECT_EQ(s.uvs[4], glm::vec2(0.5f, 0));
  // quad 0: a=0, b=3, c=4, d=1 -> (0,3,1), (3,4,1)
  const uint32_t idx[12] = {0, 3, 1, 3, 4, 1, 1, 4, 2, 4, 5, 2};
  for (int k = 0; k < 12; ++k) EXPECT_EQ(s.indices[k], idx[k]) << k;
  for (std::size_t k = 0; k < s.positions.size(); ++k) {
    EXPECT_EQ(s.normals[k], glm::vec3(0, 0, 1));
    EXPECT_EQ(s.tangents[k], glm::vec4(1, 0, 0, 1));
  }
  expect_outward_counter_clockwise(s);
}

TEST(Plane, UvTangentIsPlusX) {
  // u grows along +X and v along +Y, so the tangent +X and bitangent +Y are consistent
  const MeshData s = plane_geometry(4, 4, 4, 4);
  EXPECT_GT(s.uvs[1].x, s.uvs[0].x);
  EXPECT_GT(s.positions[1].x, s.positions[0].x);
  EXPECT_LT(s.uvs[5].y, s.uvs[0].y);
  EXPECT_LT(s.positions[5].y, s.positions[0].y);
}

// ---- sphere -----------------------------------------------------------------------

TEST(Sphere, CountsSkipPoleTriangles) {
  const MeshData m = sphere_geometry(5, 64, 64);
  EXPECT_EQ(m.positions.size(), 65u * 65u);
  // 2 * 64 * 64 quads' triangles minus 64 at each pole
  EXPECT_EQ(m.indices.size(), 3u * (2u * 64u * 64u - 2u * 64u));
  EXPECT_EQ(m.indices.size(), 24192u);
  EXPECT_TRUE(validate_mesh(m).ok());
  expect_unit_normals(m);
  expect_outward_counter_clockwise(m);  // fails if a degenerate pole triangle is kept
}

TEST(Sphere, SegmentsClampedAsThreeJs) {
  const MeshData m = sphere_geometry(1, 1, 1);  // becomes (3, 2)
  EXPECT_EQ(m.positions.size(), 4u * 3u);
  EXPECT_EQ(m.indices.size(), 3u * 2u * 3u);
}

TEST(Sphere, SpotValuesAndPoleUvs) {
  const int w = 4, h = 3;
  const double r = 2;
  const MeshData m = sphere_geometry(float(r), w, h);
  for (int iy = 0; iy <= h; ++iy) {
    for (int ix = 0; ix <= w; ++ix) {
      const std::size_t k = std::size_t(iy) * (w + 1) + ix;
      const double u = double(ix) / w, v = double(iy) / h;
      const double phi = u * 2 * kPi, theta = v * kPi;
      const glm::vec3 p(-r * std::cos(phi) * std::sin(theta), r * std::cos(theta), r * std::sin(phi) * std::sin(theta));
      expect_vec3_near(m.positions[k], p);
      const double off = iy == 0 ? 0.5 / w : iy == h ? -0.5 / w : 0.0;
      EXPECT_FLOAT_EQ(m.uvs[k].x, float(u + off)) << k;
      EXPECT_FLOAT_EQ(m.uvs[k].y, float(1 - v)) << k;
    }
  }
  expect_vec3_near(m.positions[0], {0, 2, 0});
  expect_vec3_near(m.normals[0], {0, 1, 0});
  // first triangles: top row (iy = 0) only (b, c, d) = (0, 5, 6); row 1 starts with
  // (a, b, d) = (6, 5, 11), (b, c, d) = (5, 10, 11)
  EXPECT_EQ(m.indices[0], 0u);
  EXPECT_EQ(m.indices[1], 5u);
  EXPECT_EQ(m.indices[2], 6u);
  const std::size_t row1 = 3 * w;
  EXPECT_EQ(m.indices[row1 + 0], 6u);
  EXPECT_EQ(m.indices[row1 + 1], 5u);
  EXPECT_EQ(m.indices[row1 + 2], 11u);
  EXPECT_EQ(m.indices[row1 + 3], 5u);
  EXPECT_EQ(m.indices[row1 + 4], 10u);
  EXPECT_EQ(m.indices[row1 + 5], 11u);
  // last row (iy = h-1) only (a, b, d): last triangle = (a, b, d) of ix = 3
  const std::size_t n = m.indices.size();
  EXPECT_EQ(m.indices[n - 3], uint32_t(2 * 5 + 4));
  EXPECT_EQ(m.indices[n - 2], uint32_t(2 * 5 + 3));
  EXPECT_EQ(m.indices[n - 1], uint32_t(3 * 5 + 4));
}

// ---- torus knot -------------------------------------------------------------------

TEST(TorusKnot, CountsAndIndexOrder) {
  const MeshData m = torus_knot_geometry(10, 3, 100, 16);
  EXPECT_EQ(m.positions.size(), 101u * 17u);
  EXPECT_EQ(m.indices.size(), 6u * 100u * 16u);
  EXPECT_TRUE(validate_mesh(m).ok());
  // quad (j=1, i=1), stride 17: a=0, b=17, c=18, d=1
  const uint32_t first[6] = {0, 17, 1, 17, 18, 1};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(m.indices[k], first[k]) << k;
  expect_unit_normals(m);
  expect_outward_counter_clockwise(m);
}

TEST(TorusKnot, SpotValues) {
  const double R = 10, r = 3;
  const MeshData m = torus_knot_geometry(float(R), float(r), 100, 16);
  // the curve at u = 0 is (1.5 R, 0, 0); every ring-0 vertex lies tube away from it
  const glm::vec3 P1(float(R * 1.5), 0, 0);
  for (int j = 0; j <= 16; ++j) {
    EXPECT_NEAR(glm::distance(m.positions[j], P1), float(r), 1e-4f) << j;
    expect_vec3_near(m.normals[j], glm::normalize(m.positions[j] - P1), 1e-4f);
    EXPECT_FLOAT_EQ(m.uvs[j].x, 0.0f);
    EXPECT_FLOAT_EQ(m.uvs[j].y, float(j / 16.0));
  }
  // at u = 0 the frame's N = (B x T) points along +X, and vertex 0 = P1 - tube * N
  // (cx = -tube), the point of the ring nearest the knot's axis
  EXPECT_NEAR(m.positions[0].x, float(R * 1.5 - r), 1e-2f);
  // the seam ring repeats the first (p full turns of u)
  expect_vec3_near(m.positions[100 * 17], m.positions[0], 1e-3f);
}

// ---- cylinder ---------------------------------------------------------------------

TEST(Cylinder, CountsWithBothCaps) {
  const MeshData m = cylinder_geometry(5, 5, 20, 32);
  // torso 33 * 2, each cap 32 centres + 33 rim
  EXPECT_EQ(m.positions.size(), 33u * 2u + 2u * (32u + 33u));
  EXPECT_EQ(m.indices.size(), 6u * 32u + 2u * 3u * 32u);
  EXPECT_TRUE(validate_mesh(m).ok());
  expect_unit_normals(m);
  expect_outward_counter_clockwise(m);

  const MeshData open = cylinder_geometry(5, 5, 20, 32, 1, true);
  EXPECT_EQ(open.positions.size(), 66u);
  EXPECT_EQ(open.indices.size(), 6u * 32u);
  const MeshData cone = cylinder_geometry(0, 5, 20, 8);  // no top cap, no top triangles
  EXPECT_EQ(cone.positions.size(), 9u * 2u + 8u + 9u);
  EXPECT_EQ(cone.indices.size(), 3u * 8u + 3u * 8u);
}

TEST(Cylinder, SpotValuesAndBlockOrder) {
  const MeshData m = cylinder_geometry(1, 2, 4, 4);
  // torso vertex 0: theta 0 at +Z, top row; vertex 5: bottom row start
  expect_vec3_near(m.positions[0], {0, 2, 1});
  expect_vec3_near(m.positions[1], {1, 2, 0});
  expect_vec3_near(m.positions[5], {0, -2, 2});
  expect_vec3_near(m.normals[0], glm::normalize(glm::vec3(0, 0.25f, 1)));
  EXPECT_EQ(m.uvs[0], glm::vec2(0, 1));
  EXPECT_EQ(m.uvs[5], glm::vec2(0, 0));
  // torso quad x=0: a=0, b=5, c=6, d=1
  const uint32_t torso[6] = {0, 5, 1, 5, 6, 1};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(m.indices[k], torso[k]);
  // top cap: centres 10..13, rim 14..18; first triangle (14, 15, 10)
  expect_vec3_near(m.positions[10], {0, 2, 0});
  EXPECT_EQ(m.normals[10], glm::vec3(0, 1, 0));
  expect_vec3_near(m.positions[14], {0, 2, 1});
  EXPECT_NEAR(m.uvs[14].x, 1.0f, kEps);
  EXPECT_NEAR(m.uvs[14].y, 0.5f, kEps);
  EXPECT_EQ(m.indices[24], 14u);
  EXPECT_EQ(m.indices[25], 15u);
  EXPECT_EQ(m.indices[26], 10u);
  // bottom cap: centres 19..22, rim 23..27; first triangle (24, 23, 19)
  expect_vec3_near(m.positions[19], {0, -2, 0});
  EXPECT_EQ(m.normals[19], glm::vec3(0, -1, 0));
  expect_vec3_near(m.positions[24], {2, -2, 0});
  EXPECT_NEAR(m.uvs[24].y, 0.0f, kEps);  // sin * 0.5 * (-1) + 0.5
  EXPECT_EQ(m.indices[36], 24u);
  EXPECT_EQ(m.indices[37], 23u);
  EXPECT_EQ(m.indices[38], 19u);
  EXPECT_EQ(m.positions.size(), 28u);
}

// ---- box --------------------------------------------------------------------------

TEST(Box, CountsFaceOrderAndSpotValues) {
  const MeshData m = box_geometry(2, 4, 6);
  ASSERT_EQ(m.positions.size(), 24u);
  ASSERT_EQ(m.indices.size(), 36u);
  EXPECT_TRUE(validate_mesh(m).ok());
  const glm::vec3 face_normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int f = 0; f < 6; ++f)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(m.normals[f * 4 + k], face_normals[f]) << f;
  // +X face (u = z with udir -1, v = y with vdir -1): vertex 0 = (1, 2, 3)
  expect_vec3_near(m.positions[0], {1, 2, 3});
  expect_vec3_near(m.positions[1], {1, 2, -3});
  expect_vec3_near(m.positions[2], {1, -2, 3});
  expect_vec3_near(m.positions[3], {1, -2, -3});
  // +Y face: vertex 8 = (-1, 2, -3); -Z face vertex 20 = (1, 2, -3)
  expect_vec3_near(m.positions[8], {-1, 2, -3});
  expect_vec3_near(m.positions[20], {1, 2, -3});
  EXPECT_EQ(m.uvs[0], glm::vec2(0, 1));
  EXPECT_EQ(m.uvs[3], glm::vec2(1, 0));
  // face 1 indices: base 4 -> (4, 6, 5), (6, 7, 5)
  const uint32_t f1[6] = {4, 6, 5, 6, 7, 5};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(m.indices[6 + k], f1[k]);
  expect_outward_counter_clockwise(m);
}

// ---- validation -------------------------------------------------------------------

TEST(ValidateMesh, CountsNonFiniteAndOutOfRange) {
  MeshData m = plane_geometry(1, 1, 2, 2);
  EXPECT_TRUE(validate_mesh(m).ok());
  m.positions[4].x = std::numeric_limits<float>::quiet_NaN();  // centre vertex, in 6 triangles
  m.normals[0].y = std::numeric_limits<float>::infinity();
  m.indices.push_back(9);
  m.indices.push_back(100);
  m.indices.push_back(0);
  const MeshValidation v = validate_mesh(m);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.non_finite_positions, 1u);
  EXPECT_EQ(v.non_finite_normals, 1u);
  EXPECT_EQ(v.out_of_range_indices, 2u);
  EXPECT_EQ(v.bad_triangles, 6u + 1u);
}

TEST(ValidateMesh, SurvivesMalformedMeshes) {
  MeshData m;
  m.positions = {{0, 0, 0}, {1, 0, 0}};
  m.indices = {0, 1};  // not a whole triangle, no normals or uvs
  const MeshValidation v = validate_mesh(m);
  EXPECT_TRUE(v.attribute_size_mismatch);
  EXPECT_TRUE(v.index_count_not_multiple_of3);
  EXPECT_EQ(v.bad_triangles, 0u);
  EXPECT_TRUE(validate_mesh(MeshData{}).ok());
}

// ---- helpers ----------------------------------------------------------------------

TEST(GridHelper, LayoutAndColours) {
  const LineData g = grid_helper(100, 10, 0xFFC0CB, 0x8F8F8F);
  ASSERT_EQ(g.positions.size(), 44u);
  ASSERT_EQ(g.colours.size(), 44u);
  // i = 0: (-50,0,-50)-(50,0,-50) then (-50,0,-50)-(-50,0,50)
  expect_vec3_near(g.positions[0], {-50, 0, -50});
  expect_vec3_near(g.positions[1], {50, 0, -50});
  expect_vec3_near(g.positions[2], {-50, 0, -50});
  expect_vec3_near(g.positions[3], {-50, 0, 50});
  // i = 5 is the centre: lines through the origin in pink
  expect_vec3_near(g.positions[20], {-50, 0, 0}, 1e-4f);
  expect_vec3_near(g.positions[23], {0, 0, 50}, 1e-4f);
  const glm::vec3 pink(1.0f, 192 / 255.0f, 203 / 255.0f), grey(143 / 255.0f);
  for (int k = 0; k < 44; ++k) expect_vec3_near(g.colours[k], k / 4 == 5 ? pink : grey);
}

TEST(AxesHelper, SegmentsAndColourGradients) {
  const LineData a = axes_helper(50);
  ASSERT_EQ(a.positions.size(), 6u);
  EXPECT_EQ(a.positions[1], glm::vec3(50, 0, 0));
  EXPECT_EQ(a.positions[3], glm::vec3(0, 50, 0));
  EXPECT_EQ(a.positions[5], glm::vec3(0, 0, 50));
  for (int k = 0; k < 6; k += 2) EXPECT_EQ(a.positions[k], glm::vec3(0));
  expect_vec3_near(a.colours[0], {1, 0, 0});
  expect_vec3_near(a.colours[1], {1, 0.6f, 0});
  expect_vec3_near(a.colours[2], {0, 1, 0});
  expect_vec3_near(a.colours[3], {0.6f, 1, 0});
  expect_vec3_near(a.colours[4], {0, 0, 1});
  expect_vec3_near(a.colours[5], {0, 0.6f, 1});
}
