// Degenerate inputs of the bump and env programs: zero normals (vertex normal,
// normal-map texel), a zero tangent, zero light / eye / half vectors, NaN texture
// coordinates, and a grazing view. Every output must be finite, scalar and SIMD
// instances alike, with the intended value where one is defined:
//   - a zero normal or tangent has no orientation: the bump programs light it with
//     the ambient term only (tangent-space L = E = 0), Phong too (N = 0), and the
//     env sphere reflects the view ray unchanged (reflect(I, 0) = I) with lambert 0;
//   - a zero light, eye or half vector contributes nothing (its term is 0);
//   - NaN texture coordinates read texel 0 (the sampler's documented NaN rule);
//   - a grazing view keeps the colour in [0, 1] where the formula's weights allow it
//     (the env mix, the bump planes with the scene's brick textures); Phong's
//     unclamped sum can exceed 1 (ambient + lambert + specular, as the lab's GLSL),
//     and is checked against that bound.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <vector>

#include "shading/bump.h"
#include "shading/env.h"
#include "textures/procedural.h"

namespace {

using lanes::Rgba;
using lanes::vfloat;
using shading::MeshVertex;
using textures::pack_rgba8;
using textures::Texture2D;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int W = lanes::kLanes;

bool finite(const Rgba<float>& c) {
  return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a);
}

/// The program's fragment on one input through the scalar instance and through the
/// SIMD one (every lane the same input; with quad derivatives, every quad the input
/// at its upper-left pixel and its neighbours moved on by dx, dy, where the scalar
/// instance takes its differences): the scalar colour; the SIMD lanes must be finite
/// and within tol of it (their pow/log2 differ by ulps; the upper-left ones only
/// with quad derivatives).
template <class P>
Rgba<float> shade_both(const P& p, const float* v, const float* dx, const float* dy, float tol = 2e-5f) {
  constexpr int N = P::kVaryings, K = P::kDerivatives > 0 ? P::kDerivatives : 1;
  constexpr bool kQuads = requires { requires P::kQuadDerivatives; };
  const Rgba<float> s = p.template fragment<float>(v, dx, dy);
  vfloat vv[N], vx[K], vy[K];
  for (int i = 0; i < N; ++i) vv[i] = vfloat(v[i]);
  for (int i = 0; i < P::kDerivatives; ++i) vx[i] = vfloat(dx[i]), vy[i] = vfloat(dy[i]);
  if constexpr (kQuads) {
    alignas(64) float a[W];
    for (int i = 0; i < N; ++i) {
      // (NaN derivatives: the lanes all at v, the derivatives NaN only in the scalar instance)
      const float mx = std::isfinite(dx[i]) ? dx[i] : 0.f, my = std::isfinite(dy[i]) ? dy[i] : 0.f;
      for (int l = 0; l < W; ++l) a[l] = v[i] + (l % 2 ? mx : 0.f) + (l / 2 % 2 ? my : 0.f);
      vv[i] = vfloat::load_aligned(a);
    }
  }
  const Rgba<vfloat> c = p.template fragment<vfloat>(vv, vx, vy);
  for (int l = 0; l < W; ++l) {
    if (kQuads && l % 4 != 0) {
      const float got[4] = {c.r.get(l), c.g.get(l), c.b.get(l), c.a.get(l)};
      for (int k = 0; k < 4; ++k)
        EXPECT_TRUE(std::isfinite(got[k])) << "SIMD lane " << l << " channel " << k << " = " << got[k];
      continue;
    }
    const float got[4] = {c.r.get(l), c.g.get(l), c.b.get(l), c.a.get(l)}, want[4] = {s.r, s.g, s.b, s.a};
    for (int k = 0; k < 4; ++k) {
      EXPECT_TRUE(std::isfinite(got[k])) << "SIMD lane " << l << " channel " << k << " = " << got[k];
      if (std::isfinite(want[k])) {
        EXPECT_NEAR(got[k], want[k], tol) << "SIMD lane " << l << " channel " << k;
      }
    }
  }
  return s;
}

template <size_t N>
void expect_finite(const float (&v)[N], const char* what) {
  for (size_t i = 0; i < N; ++i) EXPECT_TRUE(std::isfinite(v[i])) << what << " varying " << i << " = " << v[i];
}

// ---- bump ----------------------------------------------------------------------

Texture2D constant_texture(uint32_t texel, int n = 4) {
  return Texture2D::from_rgba8(n, n, std::vector<uint32_t>(size_t(n) * n, texel));
}
Texture2D float_texture(float r, float g, float b, int n = 4) {
  std::vector<float> t(size_t(4) * n * n);
  for (int i = 0; i < n * n; ++i) t[4 * i] = r, t[4 * i + 1] = g, t[4 * i + 2] = b, t[4 * i + 3] = 1.f;
  return Texture2D::from_rgba_float(n, n, t);
}

/// The bump scene's plane at x with the given textures.
template <class P>
P plane_program(float x, const Texture2D& albedo, const Texture2D& normal, const Texture2D& height) {
  P p;
  p.model = glm::translate(glm::mat4(1.f), glm::vec3(x, 0.f, 0.f));
  p.normal_matrix = glm::transpose(glm::inverse(glm::mat3(p.model)));
  p.view_proj = glm::perspective(glm::radians(75.f), 1.f, 0.1f, 1000.f) *
                glm::lookAt(glm::vec3(0, 0, 40), glm::vec3(0), glm::vec3(0, 1, 0));
  p.albedo = &albedo;
  p.normal_map = &normal;
  p.height_map = &height;
  return p;
}

// eight: ParallaxProgram differentiates all its varyings (kDerivatives = 8)
const float kD0[8] = {};
const float kDu[8] = {0.01f}, kDv[8] = {0.f, 0.01f};

// Albedo (200, 100, 50): ambient only is 0.2 * base, bit for bit the formula's
// first term (the others are exactly 0).
template <class P>
void expect_zero_normal_is_ambient_only(const P& p) {
  float clip[4], v[8];
  p.vertex(shading::TangentVertex{{1.f, 2.f, 0.f}, {0.f, 0.f, 0.f}, {0.3f, 0.6f}, {1.f, 0.f, 0.f, 1.f}}, clip, v);
  expect_finite(clip, "clip");
  expect_finite(v, "zero normal");
  EXPECT_EQ(v[0], 0.3f);
  EXPECT_EQ(v[1], 0.6f);
  const Rgba<float> c = shade_both(p, v, kD0, kD0);
  ASSERT_TRUE(finite(c));
  EXPECT_FLOAT_EQ(c.r, 0.2f * (200.f / 255.f));
  EXPECT_FLOAT_EQ(c.g, 0.2f * (100.f / 255.f));
  EXPECT_FLOAT_EQ(c.b, 0.2f * (50.f / 255.f));
  EXPECT_EQ(c.a, 1.f);
}

TEST(BumpDegenerate, ZeroVertexNormalGivesFiniteVaryingsAndAmbientOnly) {
  const Texture2D albedo = constant_texture(pack_rgba8(200, 100, 50));
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  expect_zero_normal_is_ambient_only(plane_program<shading::NormalMapProgram>(0.f, albedo, flat, flat));
  expect_zero_normal_is_ambient_only(plane_program<shading::ParallaxProgram>(20.f, albedo, flat, flat));
  auto fast = plane_program<shading::NormalMapProgram>(0.f, albedo, flat, flat);
  fast.fast_rsqrt = true;
  fast.specular_pow = shading::SpecularPow::kSquaring;
  expect_zero_normal_is_ambient_only(fast);
}

// A zero vertex tangent (or one the model collapses): no tangent frame, the same
// ambient-only colour; a tangent along the normal (b = 0) stays finite.
TEST(BumpDegenerate, ZeroTangentGivesFiniteVaryingsAndAmbientOnly) {
  const Texture2D albedo = constant_texture(pack_rgba8(200, 100, 50));
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  auto p = plane_program<shading::NormalMapProgram>(0.f, albedo, flat, flat);
  float clip[4], v[8];
  p.vertex(shading::TangentVertex{{1.f, 2.f, 0.f}, {0.f, 0.f, 1.f}, {0.3f, 0.6f}, {0.f, 0.f, 0.f, 1.f}}, clip, v);
  expect_finite(v, "zero tangent");
  Rgba<float> c = shade_both(p, v, kD0, kD0);
  ASSERT_TRUE(finite(c));
  EXPECT_FLOAT_EQ(c.r, 0.2f * (200.f / 255.f));
  EXPECT_FLOAT_EQ(c.b, 0.2f * (50.f / 255.f));
  // the tangent along the normal: a degenerate but finite frame
  p.vertex(shading::TangentVertex{{1.f, 2.f, 0.f}, {0.f, 0.f, 1.f}, {0.3f, 0.6f}, {0.f, 0.f, 1.f, 1.f}}, clip, v);
  expect_finite(v, "tangent along the normal");
  c = shade_both(p, v, kD0, kD0);
  EXPECT_TRUE(finite(c));
  EXPECT_GE(c.r, 0.f);
}

// A normal-map texel that decodes to N = 0 (float map, 0.5 everywhere): ambient only.
TEST(BumpDegenerate, ZeroNormalMapTexelGivesAmbientOnly) {
  const Texture2D albedo = constant_texture(pack_rgba8(200, 100, 50));
  const Texture2D zero = float_texture(0.5f, 0.5f, 0.5f);
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  const auto p = plane_program<shading::NormalMapProgram>(0.f, albedo, zero, flat);
  const float v[8] = {0.3f, 0.6f, 3.f, -2.f, 6.f, -1.f, 4.f, 8.f};
  const Rgba<float> c = shade_both(p, v, kD0, kD0);
  ASSERT_TRUE(finite(c));
  EXPECT_FLOAT_EQ(c.r, 0.2f * (200.f / 255.f));
  EXPECT_FLOAT_EQ(c.g, 0.2f * (100.f / 255.f));
}

// Zero L (the light on the surface point), zero E (the eye on it), L = -E (zero
// half vector): the term that needs the missing direction is 0, the rest as usual.
TEST(BumpDegenerate, ZeroLightEyeOrHalfVectorDropsOnlyItsTerm) {
  std::vector<float> nrm(4 * 16);
  for (int i = 0; i < 16; ++i) nrm[4 * i] = 0.5f, nrm[4 * i + 1] = 0.5f, nrm[4 * i + 2] = 1.f, nrm[4 * i + 3] = 1.f;
  const Texture2D normal = Texture2D::from_rgba_float(4, 4, nrm);  // N = +Z exactly
  const Texture2D albedo = constant_texture(pack_rgba8(200, 100, 50));
  const auto p = plane_program<shading::NormalMapProgram>(0.f, albedo, normal, albedo);
  const float base = 200.f / 255.f;
  {  // L = 0: no diffuse; H = E
    const float v[8] = {0.3f, 0.6f, 0.f, 0.f, 0.f, 0.f, 3.f, 4.f};
    const Rgba<float> c = shade_both(p, v, kD0, kD0);
    EXPECT_NEAR(c.r, 0.2f * base + 0.5f * std::pow(0.8f, 32.f), 2e-6f);
  }
  {  // E = 0: H = L
    const float v[8] = {0.3f, 0.6f, 0.f, 3.f, 4.f, 0.f, 0.f, 0.f};
    const Rgba<float> c = shade_both(p, v, kD0, kD0);
    EXPECT_NEAR(c.r, 0.2f * base + 0.8f * 0.8f * base + 0.5f * std::pow(0.8f, 32.f), 2e-6f);
  }
  {  // L = -E: H = 0, no specular
    const float v[8] = {0.3f, 0.6f, 0.f, 3.f, 4.f, 0.f, -3.f, -4.f};
    const Rgba<float> c = shade_both(p, v, kD0, kD0);
    EXPECT_NEAR(c.r, 0.2f * base + 0.8f * 0.8f * base, 2e-6f);
    EXPECT_NEAR(c.g, (0.2f + 0.8f * 0.8f) * (100.f / 255.f), 2e-6f);
  }
  {  // parallax with E = 0: no offset (uv' = uv), finite
    const auto q = plane_program<shading::ParallaxProgram>(0.f, albedo, normal, albedo);
    const float v[8] = {0.3f, 0.6f, 0.f, 3.f, 4.f, 0.f, 0.f, 0.f};
    const lanes::Vec2<float> uv = q.parallax_uv<float>(v, kD0, kD0);
    EXPECT_EQ(uv.x, 0.3f);
    EXPECT_EQ(uv.y, 0.6f);
    EXPECT_TRUE(finite(shade_both(q, v, kD0, kD0)));
  }
}

// NaN texture coordinates (and NaN derivatives) read texel 0: finite colours equal
// to the colour at the texel-0 coordinates, for every bump program and filter.
TEST(BumpDegenerate, NaNUvReadsTexelZeroAndStaysFinite) {
  const textures::BrickTextures bricks = textures::make_brick_textures(64);
  const auto tm = plane_program<shading::TextureMapProgram>(-20.f, bricks.albedo, bricks.normal, bricks.height);
  auto nm = plane_program<shading::NormalMapProgram>(0.f, bricks.albedo, bricks.normal, bricks.height);
  auto px = plane_program<shading::ParallaxProgram>(20.f, bricks.albedo, bricks.normal, bricks.height);
  const float dnan[8] = {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  for (auto filter : {textures::Filter::kNearest, textures::Filter::kBilinear, textures::Filter::kTrilinear}) {
    auto tmf = tm;
    tmf.sampler.filter = filter, nm.sampler.filter = filter, px.sampler.filter = filter;
    for (const float* d : {kD0, dnan}) {
      const float uv_na_n[2] = {kNaN, kNaN};
      const Rgba<float> c = shade_both(tmf, uv_na_n, d, d);
      ASSERT_TRUE(finite(c)) << int(filter);
      EXPECT_GE(c.r, 0.f);
      EXPECT_LE(c.r, 1.f);
      const float v[8] = {kNaN, kNaN, 3.f, -2.f, 6.f, -1.f, 4.f, 8.f};
      const Rgba<float> a = shade_both(nm, v, d, d), b = shade_both(px, v, d, d);
      EXPECT_TRUE(finite(a)) << int(filter);
      EXPECT_TRUE(finite(b)) << int(filter);
      const float vu[8] = {0.3f, kNaN, 3.f, -2.f, 6.f, -1.f, 4.f, 8.f};  // one coordinate only
      EXPECT_TRUE(finite(shade_both(nm, vu, d, d)));
      EXPECT_TRUE(finite(shade_both(px, vu, d, d)));
    }
  }
  // the NaN rule: texel 0 of level 0 (nearest: the texel whose centre is nearest
  // to (0, 0), i.e. texel 0)
  auto tmn = tm;
  tmn.sampler.filter = textures::Filter::kNearest;
  const float uv_na_n[2] = {kNaN, kNaN}, uv0[2] = {0.25f / 64.f, 0.25f / 64.f};
  const Rgba<float> a = tmn.fragment<float>(uv_na_n, kD0, kD0), b = tmn.fragment<float>(uv0, kD0, kD0);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.g, b.g);
  EXPECT_EQ(a.b, b.b);
}

// A grazing view (E in the surface's tangent plane, E.z = 0) with the scene's brick
// textures, over light directions in a half circle above the plane: finite, in [0, 1].
TEST(BumpDegenerate, GrazingViewGivesColourInUnitRange) {
  const textures::BrickTextures bricks = textures::make_brick_textures(64);
  const auto nm = plane_program<shading::NormalMapProgram>(0.f, bricks.albedo, bricks.normal, bricks.height);
  const auto px = plane_program<shading::ParallaxProgram>(20.f, bricks.albedo, bricks.normal, bricks.height);
  float worst = 0.f;
  for (int i = 0; i <= 32; ++i) {
    const float a = 3.14159265f * float(i) / 32.f;
    for (int j = 0; j < 16; ++j) {
      const float e = 6.2831853f * float(j) / 16.f;
      const float u = 0.05f + 0.9f * float((i * 7 + j * 3) % 17) / 17.f,
                  t = 0.05f + 0.9f * float((i + j * 5) % 13) / 13.f;
      const float v[8] = {u,  t, 20.f * std::cos(a), 3.f, 20.f * std::sin(a), 40.f * std::cos(e), 40.f * std::sin(e),
                          0.f};
      for (const Rgba<float>& c : {shade_both(nm, v, kDu, kDv), shade_both(px, v, kDu, kDv)}) {
        ASSERT_TRUE(finite(c));
        for (float ch : {c.r, c.g, c.b}) {
          EXPECT_GE(ch, 0.f);
          EXPECT_LE(ch, 1.f);
          worst = std::max(worst, ch);
        }
      }
    }
  }
  std::printf("largest grazing-view bump channel: %g\n", worst);
}

// ---- env -----------------------------------------------------------------------

textures::CubeMap uniform_cube(uint32_t rgba, int size = 8) {
  std::vector<uint32_t> face(size_t(size) * size, rgba);
  std::array<const uint32_t*, 6> faces;
  faces.fill(face.data());
  return textures::CubeMap::from_faces(faces, size);
}

// The sphere's vertex with a zero normal: reflect(I, 0) = I, lambert 0 (finite
// varyings; before, normalize(0) made the reflection NaN and with it every pixel of
// the triangles sharing the vertex); the colour is 0.9 env(I).
TEST(EnvDegenerate, ZeroNormalReflectsTheViewRayUnchanged) {
  const textures::CubeMap cube = uniform_cube(0xFF996633u);  // (0.2, 0.4, 0.6)
  shading::EnvProgram p;
  p.env_map = &cube;
  p.camera_position = {0.f, 0.f, 10.f};
  float clip[4], v[4];
  p.vertex(MeshVertex{{1.f, 2.f, 3.f}, {0.f, 0.f, 0.f}, {0.f, 0.f}}, clip, v);
  expect_finite(v, "zero normal");
  EXPECT_EQ(v[0], 1.f);
  EXPECT_EQ(v[1], 2.f);
  EXPECT_EQ(v[2], -7.f);
  EXPECT_EQ(v[3], 0.f);
  const float d[3] = {0.01f, 0.f, 0.f};
  const Rgba<float> c = shade_both(p, v, d, d);
  ASSERT_TRUE(finite(c));
  EXPECT_NEAR(c.r, 0.9f * 0.2f, 1e-6f);
  EXPECT_NEAR(c.g, 0.9f * 0.4f, 1e-6f);
  EXPECT_NEAR(c.b, 0.9f * 0.6f, 1e-6f);
}

// Grazing view on the sphere: I perpendicular to N reflects to I itself; with the
// desert sky over many grazing rays the colour stays finite and in [0, 1]. The
// camera on the vertex (I = 0, a zero reflection vector) stays finite too.
TEST(EnvDegenerate, GrazingViewGivesColourInUnitRange) {
  const textures::CubeMap sky = textures::make_desert_sky_cube(64);
  shading::EnvProgram p;
  p.env_map = &sky;
  p.camera_position = {0.f, 0.f, 0.f};
  for (int i = 0; i < 64; ++i) {
    const float a = 6.2831853f * float(i) / 64.f;
    const glm::vec3 pos(10.f * std::cos(a), 3.f, 10.f * std::sin(a));                  // I = pos
    const glm::vec3 n = glm::normalize(glm::cross(pos, glm::vec3(0.3f, 1.f, -0.2f)));  // N perpendicular to I
    float clip[4], v[4];
    p.vertex(MeshVertex{pos, n, {0.f, 0.f}}, clip, v);
    expect_finite(v, "grazing");
    EXPECT_NEAR(v[0], pos.x, 1e-5f);  // r = I - 2 (N.I) N = I
    EXPECT_NEAR(v[1], pos.y, 1e-5f);
    EXPECT_NEAR(v[2], pos.z, 1e-5f);
    const float d[3] = {0.01f, 0.01f, 0.f};
    const Rgba<float> c = shade_both(p, v, d, d);
    ASSERT_TRUE(finite(c));
    for (float ch : {c.r, c.g, c.b}) {
      EXPECT_GE(ch, 0.f);
      EXPECT_LE(ch, 1.f);
    }
  }
  float clip[4], v[4];
  p.vertex(MeshVertex{{0.f, 0.f, 0.f}, {0.f, 1.f, 0.f}, {0.f, 0.f}}, clip, v);  // the camera on the vertex
  expect_finite(v, "I = 0");
  const Rgba<float> c = shade_both(p, v, kD0, kD0);
  EXPECT_TRUE(finite(c));
}

// Phong with a zero normal (varyings 0..2 all 0): ambient only, for every knob.
TEST(PhongDegenerate, ZeroNormalGivesAmbientOnly) {
  shading::PhongProgram p;
  p.colour = {1.f, 0.5f, 0.f};
  p.eye = {0.f, 0.f, 5.f};
  const float v[6] = {0.f, 0.f, 0.f, 1.f, 2.f, 0.f};
  for (int knob = 0; knob < 3; ++knob) {
    p.specular_pow = knob == 1 ? shading::SpecularPow::kSquaring : shading::SpecularPow::kExact;
    p.fast_rsqrt = knob == 2;
    const Rgba<float> c = shade_both(p, v, nullptr, nullptr);
    ASSERT_TRUE(finite(c)) << knob;
    EXPECT_EQ(c.r, p.ambient.x * 1.f);
    EXPECT_EQ(c.g, p.ambient.y * 0.5f);
    EXPECT_EQ(c.b, 0.f);
    EXPECT_EQ(c.a, 1.f);
  }
}

// The eye on the shaded point (E = 0) and the eye exactly opposite the light
// (L + E = 0 exactly: L = +Z, E = -Z): no specular term, diffuse as usual, finite.
TEST(PhongDegenerate, ZeroEyeOrHalfVectorDropsTheSpecular) {
  shading::PhongProgram p;
  p.colour = {1.f, 0.f, 0.f};
  p.light_direction = {0.f, 0.f, 1.f};
  const float v[6] = {0.f, 0.f, 2.f, 1.f, 2.f, 3.f};  // N = L: lambert 1
  p.eye = {1.f, 2.f, 3.f};                            // E = 0
  Rgba<float> c = shade_both(p, v, nullptr, nullptr);
  ASSERT_TRUE(finite(c));
  EXPECT_EQ(c.r, p.ambient.x + 1.f);
  EXPECT_EQ(c.g, 0.f);
  p.eye = {1.f, 2.f, -2.f};  // E = -L
  c = shade_both(p, v, nullptr, nullptr);
  ASSERT_TRUE(finite(c));
  EXPECT_EQ(c.r, p.ambient.x + 1.f);
  EXPECT_EQ(c.g, 0.f);
}

// Grazing view (E perpendicular to N) over light directions around N, for the
// scene's colours (pure red, pure green): finite, >= 0, and at most the formula's
// bound ambient + 1 + specular (it is not clamped: with N = L a red channel reaches
// 1 + 0x11/255, as in the lab's GLSL; the 8-bit target clamps it).
TEST(PhongDegenerate, GrazingViewIsFiniteAndWithinTheFormulasBound) {
  shading::PhongProgram p;
  const glm::vec3 L = shading::env_light_direction();
  for (glm::vec3 colour : {glm::vec3(1.f, 0.f, 0.f), glm::vec3(0.f, 1.f, 0.f)}) {
    p.colour = colour;
    for (int i = 0; i < 64; ++i) {
      const float a = 6.2831853f * float(i) / 64.f;
      // N rotated about an axis perpendicular to L; E perpendicular to N
      const glm::vec3 ax = glm::normalize(glm::cross(L, glm::vec3(0.f, 1.f, 0.f)));
      const glm::vec3 n = std::cos(a) * L + std::sin(a) * glm::cross(ax, L);
      const glm::vec3 e = glm::normalize(glm::cross(n, glm::vec3(0.2f, 0.9f, 0.4f)));
      p.eye = 10.f * e;
      const float v[6] = {n.x, n.y, n.z, 0.f, 0.f, 0.f};
      const Rgba<float> c = shade_both(p, v, nullptr, nullptr);
      ASSERT_TRUE(finite(c));
      const float bound = p.ambient.x + 1.f + p.specular.x + 1e-6f;
      for (float ch : {c.r, c.g, c.b}) {
        EXPECT_GE(ch, 0.f);
        EXPECT_LE(ch, bound);
      }
      // the unlit channel: specular only, in [0, 0x11/255]
      EXPECT_LE(colour.x > 0.f ? c.b : c.r, p.specular.x + 1e-6f);
    }
  }
}

}  // namespace
