// Vertex stages of the programs without their own tests (toon, Phong, the helper
// lines' per-vertex colour program, the flat colour program), checked against values
// computed independently in double precision with glm: the clip position is
// projection * view * model * p, the normal varying is the normal matrix
// (inverse transpose of mat3(model)) times n, unnormalized, and pass-through
// varyings are copied bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <vector>

#include "shading/basic.h"
#include "shading/env.h"
#include "shading/toon.h"

namespace {

using shading::MeshVertex;

/// An independent double-precision model of the transforms: a camera
/// (perspective, lookAt) and a model with rotation, non-uniform scale and
/// translation (so the normal matrix differs from mat3(model)).
struct Transforms {
  glm::dmat4 proj, view, model;
  glm::mat4 proj_f() const { return glm::mat4(proj); }
  glm::mat4 view_f() const { return glm::mat4(view); }
  glm::mat4 model_f() const { return glm::mat4(model); }
  /// The float uniforms the scenes pass, built from the float matrices.
  glm::mat4 mvp_f() const { return proj_f() * view_f() * model_f(); }
  glm::mat4 view_proj_f() const { return proj_f() * view_f(); }
  glm::mat3 normal_matrix_f() const { return glm::mat3(glm::transpose(glm::inverse(glm::mat3(model)))); }
  /// Reference clip position and world normal, in double from the float matrices'
  /// values (so only the programs' float arithmetic differs).
  glm::dvec4 clip(const glm::vec3& p) const {
    return glm::dmat4(proj_f()) * glm::dmat4(view_f()) * glm::dmat4(model_f()) * glm::dvec4(glm::dvec3(p), 1.0);
  }
  glm::dvec3 world(const glm::vec3& p) const {
    return glm::dvec3(glm::dmat4(model_f()) * glm::dvec4(glm::dvec3(p), 1.0));
  }
  glm::dvec3 normal(const glm::vec3& n) const {
    return glm::transpose(glm::inverse(glm::dmat3(glm::dmat4(model_f())))) * glm::dvec3(n);
  }
};

Transforms some_transforms() {
  Transforms t;
  t.proj = glm::perspective(glm::radians(75.0), 16.0 / 9.0, 0.1, 1000.0);
  t.view = glm::lookAt(glm::dvec3(3.0, 4.0, 40.0), glm::dvec3(0.0, 1.0, 0.0), glm::dvec3(0.0, 1.0, 0.0));
  t.model = glm::translate(glm::dmat4(1.0), glm::dvec3(2.5, -1.0, 3.0)) *
            glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1.0, 2.0, -0.5))) *
            glm::scale(glm::dmat4(1.0), glm::dvec3(2.0, 0.5, 3.0));
  return t;
}

std::vector<MeshVertex> some_vertices() {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-5.f, 5.f), n(-1.f, 1.f), t(0.f, 1.f);
  std::vector<MeshVertex> v;
  v.push_back({{0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, {0.f, 0.f}});
  v.push_back({{1.f, -2.f, 0.5f}, {0.f, 1.f, 0.f}, {1.f, 1.f}});
  for (int i = 0; i < 200; ++i) v.push_back({{u(rng), u(rng), u(rng)}, {n(rng), n(rng), n(rng)}, {t(rng), t(rng)}});
  return v;
}

// |a - b| <= tol * max(1, |b|) componentwise: the float evaluation of a product of
// 4x4 matrices and a point loses a few ulps of the largest term (|p| <= 9,
// matrix entries <= 3 here: terms up to ~1e2, a float ulp there ~1e-5).
constexpr double kRel = 2e-6;
template <int N>
void expect_near(const float* got, const glm::vec<N, double>& want, double scale, const char* what, size_t i) {
  for (int k = 0; k < N; ++k)
    EXPECT_NEAR(got[k], want[k], kRel * std::max(1.0, scale)) << what << " " << k << " of vertex " << i;
}

double max_abs(const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

TEST(ToonVertex, ClipIsProjectionViewModelTimesPositionAndNormalIsNormalMatrixTimesN) {
  const Transforms tr = some_transforms();
  shading::ToonProgram p;
  p.mvp = tr.mvp_f();
  p.normal_matrix = tr.normal_matrix_f();
  const auto verts = some_vertices();
  for (size_t i = 0; i < verts.size(); ++i) {
    float clip[4], var[3];
    p.vertex(verts[i], clip, var);
    // exactly the uniform's product (the same float operation)
    const glm::vec4 same = p.mvp * glm::vec4(verts[i].position, 1.f);
    EXPECT_EQ(std::memcmp(clip, &same[0], sizeof clip), 0) << "vertex " << i;
    // and projection * view * model * p in double, independently
    const glm::dvec4 c = tr.clip(verts[i].position);
    // the terms of the sums reach |entries| * |p| ~ 1e2 while the result may be small
    expect_near<4>(clip, c, 100.0, "clip", i);
    // the world normal: normal matrix times n, not normalized (the fragment does)
    const glm::dvec3 n = tr.normal(verts[i].normal);
    expect_near<3>(var, n, max_abs(n) * 10.0, "normal", i);
  }
}

// The property the normal matrix exists for: under non-uniform scale the
// transformed normal stays perpendicular to the transformed surface. mat3(model)
// times n would fail this (the scale is 2, 0.5, 3).
TEST(ToonVertex, NormalStaysPerpendicularToTheTransformedSurface) {
  const Transforms tr = some_transforms();
  shading::ToonProgram p;
  p.mvp = tr.mvp_f();
  p.normal_matrix = tr.normal_matrix_f();
  const glm::vec3 n = glm::normalize(glm::vec3(1.f, 1.f, 1.f));
  const glm::vec3 t1 = glm::normalize(glm::vec3(1.f, -1.f, 0.f)), t2 = glm::cross(n, t1);  // tangents of the plane
  float clip[4], var[3];
  p.vertex(MeshVertex{{0.f, 0.f, 0.f}, n, {0.f, 0.f}}, clip, var);
  const glm::vec3 wn(var[0], var[1], var[2]);
  const glm::mat3 m(tr.model_f());
  EXPECT_NEAR(glm::dot(glm::normalize(wn), glm::normalize(m * t1)), 0.f, 1e-6f);
  EXPECT_NEAR(glm::dot(glm::normalize(wn), glm::normalize(m * t2)), 0.f, 1e-6f);
  // (the naive transform is not perpendicular: the test can tell them apart)
  EXPECT_GT(std::abs(glm::dot(glm::normalize(m * n), glm::normalize(m * t1))), 0.05f);
}

TEST(PhongVertex, ClipNormalAndWorldPositionAgainstDoubleReference) {
  const Transforms tr = some_transforms();
  shading::PhongProgram p;
  p.model = tr.model_f();
  p.view_proj = tr.view_proj_f();
  p.normal_matrix = tr.normal_matrix_f();
  const auto verts = some_vertices();
  for (size_t i = 0; i < verts.size(); ++i) {
    float clip[4], var[6];
    p.vertex(verts[i], clip, var);
    // clip = view_proj * (model * p): exactly that float product
    const glm::vec4 same = p.view_proj * (p.model * glm::vec4(verts[i].position, 1.f));
    EXPECT_EQ(std::memcmp(clip, &same[0], sizeof clip), 0) << "vertex " << i;
    expect_near<4>(clip, tr.clip(verts[i].position), 100.0, "clip", i);
    // varyings 0..2: normal matrix times n, unnormalized
    const glm::dvec3 n = tr.normal(verts[i].normal);
    expect_near<3>(var, n, max_abs(n) * 10.0, "normal", i);
    // varyings 3..5: the world position model * p
    const glm::dvec3 w = tr.world(verts[i].position);
    expect_near<3>(var + 3, w, 30.0, "world", i);
  }
}

TEST(PhongVertex, NormalIsNotNormalizedInTheVertexStage) {
  shading::PhongProgram p;  // identity matrices
  float clip[4], var[6];
  p.vertex(MeshVertex{{1.f, 2.f, 3.f}, {0.f, 4.f, 0.f}, {0.f, 0.f}}, clip, var);
  EXPECT_EQ(var[0], 0.f);
  EXPECT_EQ(var[1], 4.f);
  EXPECT_EQ(var[2], 0.f);
  EXPECT_EQ(var[3], 1.f);
  EXPECT_EQ(var[4], 2.f);
  EXPECT_EQ(var[5], 3.f);
  EXPECT_EQ(clip[0], 1.f);
  EXPECT_EQ(clip[1], 2.f);
  EXPECT_EQ(clip[2], 3.f);
  EXPECT_EQ(clip[3], 1.f);
}

// The helper lines' program (grid, axes): clip = mvp * p, the vertex colour copied
// bit for bit into varyings 0..2, and the fragment returning them with alpha 1.
TEST(LineProgram, VertexColourPassesThroughExactlyAndClipIsMvpTimesP) {
  const Transforms tr = some_transforms();
  shading::VertexColourProgram p;
  p.mvp = tr.mvp_f();
  static_assert(shading::VertexColourProgram::kVaryings == 3 && shading::VertexColourProgram::kDerivatives == 0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-500.f, 500.f), c(0.f, 1.f);
  const float odd[] = {0.f, 1.f, 0.2666667f, 1e-30f, 0x1p-149f, 0.53333336f};  // incl. a denormal
  for (int i = 0; i < 100; ++i) {
    shading::LineVertex in{{u(rng), 0.f, u(rng)}, {c(rng), odd[i % 6], c(rng)}};
    float clip[4], var[3];
    p.vertex(in, clip, var);
    EXPECT_EQ(std::memcmp(var, &in.colour[0], sizeof var), 0) << "vertex " << i;
    const glm::dvec4 want = tr.clip(in.position);
    expect_near<4>(clip, want, 1000.0 * 10.0, "clip", size_t(i));
    const glm::vec4 same = p.mvp * glm::vec4(in.position, 1.f);
    EXPECT_EQ(std::memcmp(clip, &same[0], sizeof clip), 0);
    // fragment: the interpolated colour itself, alpha 1 (scalar and SIMD)
    const auto f = p.fragment<float>(var, nullptr, nullptr);
    EXPECT_EQ(f.r, var[0]);
    EXPECT_EQ(f.g, var[1]);
    EXPECT_EQ(f.b, var[2]);
    EXPECT_EQ(f.a, 1.f);
    const lanes::vfloat vv[3] = {lanes::vfloat(var[0]), lanes::vfloat(var[1]), lanes::vfloat(var[2])};
    const auto s = p.fragment<lanes::vfloat>(vv, nullptr, nullptr);
    for (int l = 0; l < lanes::kLanes; ++l) {
      EXPECT_EQ(s.r.get(l), var[0]);
      EXPECT_EQ(s.g.get(l), var[1]);
      EXPECT_EQ(s.b.get(l), var[2]);
      EXPECT_EQ(s.a.get(l), 1.f);
    }
  }
}

// The axes helper's end points: with the identity mvp the clip position is (p, 1).
TEST(LineProgram, IdentityMvpGivesThePositionWithWOne) {
  shading::VertexColourProgram p;
  float clip[4], var[3];
  p.vertex(shading::LineVertex{{0.25f, -0.5f, 0.75f}, {1.f, 0.f, 0.f}}, clip, var);
  EXPECT_EQ(clip[0], 0.25f);
  EXPECT_EQ(clip[1], -0.5f);
  EXPECT_EQ(clip[2], 0.75f);
  EXPECT_EQ(clip[3], 1.f);
}

TEST(FlatProgram, ClipIsMvpTimesPAndColourIsTheUniform) {
  const Transforms tr = some_transforms();
  shading::FlatProgram p;
  p.mvp = tr.mvp_f();
  p.colour = {0.1f, 0.7f, 0.33f, 0.5f};
  static_assert(shading::FlatProgram::kVaryings == 0);
  for (const MeshVertex& v : some_vertices()) {
    float clip[4];
    p.vertex(shading::FlatProgram::Vertex{v.position}, clip, nullptr);
    const glm::dvec4 want = tr.clip(v.position);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(clip[k], want[k], kRel * 100.0);
  }
  const auto f = p.fragment<float>(nullptr, nullptr, nullptr);
  EXPECT_EQ(f.r, 0.1f);
  EXPECT_EQ(f.g, 0.7f);
  EXPECT_EQ(f.b, 0.33f);
  EXPECT_EQ(f.a, 0.5f);  // alpha is the uniform's too, not 1
  const auto s = p.fragment<lanes::vfloat>(nullptr, nullptr, nullptr);
  for (int l = 0; l < lanes::kLanes; ++l) {
    EXPECT_EQ(s.r.get(l), 0.1f);
    EXPECT_EQ(s.g.get(l), 0.7f);
    EXPECT_EQ(s.b.get(l), 0.33f);
    EXPECT_EQ(s.a.get(l), 0.5f);
  }
}

}  // namespace
