// The env scene's programs: reflection and Lambert in the sphere's vertex stage, the
// environment mix, Blinn-Phong on hand inputs, the sky box direction, and the scalar
// and SIMD instances agreeing on random inputs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "shading/env.h"
#include "textures/procedural.h"

namespace {

using shading::EnvProgram;
using shading::MeshVertex;
using shading::PhongProgram;
using shading::SkyboxProgram;
using shading::SkyFaceProgram;

constexpr float kGrey = 17.f / 255.f;  // 0x11

/// A cube map of one colour on every face, every level.
textures::CubeMap uniform_cube(uint32_t rgba, int size = 8) {
  std::vector<uint32_t> face(size_t(size) * size, rgba);
  std::array<const uint32_t*, 6> faces;
  faces.fill(face.data());
  return textures::CubeMap::from_faces(faces, size);
}

TEST(Env, VertexReflectsTheViewVectorAboutTheUnitNormal) {
  EnvProgram p;
  p.camera_position = {0.f, 2.f, 0.f};
  // N given with length 3 is normalized first: N = (0, 1, 0); I = (1, -2, 0)
  float clip[4], v[4];
  p.vertex(MeshVertex{{1.f, 0.f, 0.f}, {0.f, 3.f, 0.f}, {0.f, 0.f}}, clip, v);
  EXPECT_FLOAT_EQ(v[0], 1.f);
  EXPECT_FLOAT_EQ(v[1], 2.f);
  EXPECT_FLOAT_EQ(v[2], 0.f);
  // An oblique normal: I - 2 (N.I) N by hand with N = (1, 1, 0) / sqrt 2, I = (0, -1, -3)
  p.camera_position = {0.f, 1.f, 3.f};
  p.vertex(MeshVertex{{0.f, 0.f, 0.f}, {1.f, 1.f, 0.f}, {0.f, 0.f}}, clip, v);
  // N.I = -1 / sqrt 2; I - 2 (N.I) N = (0, -1, -3) + (1, 1, 0) = (1, 0, -3)
  EXPECT_NEAR(v[0], 1.f, 1e-6f);
  EXPECT_NEAR(v[1], 0.f, 1e-6f);
  EXPECT_NEAR(v[2], -3.f, 1e-6f);
  // and the library reflect agrees with the formula
  const lanes::Vec3<float> r =
      lanes::reflect(lanes::Vec3<float>(0.f, -1.f, -3.f), lanes::normalize(lanes::Vec3<float>(1.f, 1.f, 0.f)));
  EXPECT_NEAR(r.x, 1.f, 1e-6f);
  EXPECT_NEAR(r.y, 0.f, 1e-6f);
  EXPECT_NEAR(r.z, -3.f, 1e-6f);
}

TEST(Env, VertexReflectionUsesTheModelAndNormalMatrix) {
  EnvProgram p;
  p.model = glm::mat4(1.f);
  p.model[3] = glm::vec4(0.f, 0.f, 5.f, 1.f);  // translate (0, 0, 5)
  p.camera_position = {0.f, 0.f, 10.f};
  float clip[4], v[4];
  p.vertex(MeshVertex{{0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, {0.f, 0.f}}, clip, v);
  // I = (0, 0, -5), N = +Z: straight back
  EXPECT_FLOAT_EQ(v[0], 0.f);
  EXPECT_FLOAT_EQ(v[1], 0.f);
  EXPECT_FLOAT_EQ(v[2], 5.f);
}

TEST(Env, LambertIsClampedAtZero) {
  EnvProgram p;  // L = normalize(1, -0.5, 1) = (2, -1, 2) / 3
  float clip[4], v[4];
  p.vertex(MeshVertex{{0.f, 0.f, 0.f}, {0.f, -1.f, 0.f}, {0.f, 0.f}}, clip, v);
  EXPECT_NEAR(v[3], 1.f / 3.f, 1e-6f);
  p.vertex(MeshVertex{{0.f, 0.f, 0.f}, {0.f, 1.f, 0.f}, {0.f, 0.f}}, clip, v);
  EXPECT_EQ(v[3], 0.f);  // dot = -1/3
  p.vertex(MeshVertex{{0.f, 0.f, 0.f}, {2.f, -1.f, 2.f}, {0.f, 0.f}}, clip, v);
  EXPECT_NEAR(v[3], 1.f, 1e-6f);
}

TEST(Env, MixAtRatiosZeroTenthAndOne) {
  EnvProgram p;
  const lanes::Rgba<float> env{0.2f, 0.4f, 0.6f, 1.f};
  const float lambert = 0.8f;  // base = 0.5 * 0.8 = 0.4
  p.mix_ratio = 0.f;
  auto c = p.shade(env, lambert);
  EXPECT_EQ(c.r, 0.2f);
  EXPECT_EQ(c.g, 0.4f);
  EXPECT_EQ(c.b, 0.6f);
  EXPECT_EQ(c.a, 1.f);
  p.mix_ratio = 1.f;
  c = p.shade(env, lambert);
  EXPECT_FLOAT_EQ(c.r, 0.4f);
  EXPECT_FLOAT_EQ(c.g, 0.4f);
  EXPECT_FLOAT_EQ(c.b, 0.4f);
  p.mix_ratio = 0.1f;  // the scene's value: 90 % reflection
  c = p.shade(env, lambert);
  EXPECT_NEAR(c.r, 0.9f * 0.2f + 0.1f * 0.4f, 1e-6f);
  EXPECT_NEAR(c.g, 0.9f * 0.4f + 0.1f * 0.4f, 1e-6f);
  EXPECT_NEAR(c.b, 0.9f * 0.6f + 0.1f * 0.4f, 1e-6f);
}

TEST(Env, FragmentMixesTheCubeLookup) {
  const textures::CubeMap cube = uniform_cube(0xFF996633u);  // (0x33, 0x66, 0x99) = (0.2, 0.4, 0.6)
  EnvProgram p;
  p.env_map = &cube;
  const float v[4] = {0.3f, -2.f, 0.7f, 0.5f}, dx[3] = {0.01f, 0.f, 0.f}, dy[3] = {0.f, 0.02f, 0.f};
  const auto c = p.fragment<float>(v, dx, dy);
  EXPECT_NEAR(c.r, 0.9f * 0.2f + 0.1f * 0.25f, 1e-6f);
  EXPECT_NEAR(c.g, 0.9f * 0.4f + 0.1f * 0.25f, 1e-6f);
  EXPECT_NEAR(c.b, 0.9f * 0.6f + 0.1f * 0.25f, 1e-6f);
  EXPECT_EQ(c.a, 1.f);
}

// Blinn-Phong by hand: N = +Z at the origin, eye on +Z.
TEST(Phong, ExactValuesOnHandInputs) {
  PhongProgram p;
  p.colour = {1.f, 0.f, 0.f};
  p.eye = {0.f, 0.f, 5.f};
  const float v[6] = {0.f, 0.f, 2.f, 0.f, 0.f, 0.f};  // unnormalized normal
  const auto c = p.fragment<float>(v, nullptr, nullptr);
  // N.L = 2/3; H = normalize((2, -1, 2)/3 + (0, 0, 1)) = (2, -1, 5) / sqrt 30
  const double nh = 5.0 / std::sqrt(30.0), spec = std::pow(nh, 30.0);
  EXPECT_NEAR(c.r, kGrey + 2.0 / 3.0 + kGrey * spec, 2e-6);
  EXPECT_NEAR(c.g, kGrey * spec, 1e-7);
  EXPECT_NEAR(c.b, kGrey * spec, 1e-7);
  EXPECT_EQ(c.a, 1.f);
}

TEST(Phong, SpecularIsNotGatedByLambert) {
  PhongProgram p;
  p.colour = {1.f, 0.f, 0.f};
  p.eye = {0.f, 10.f, 0.f};
  // N = +Y faces away from the light (N.L = -1/3): no diffuse, but E = +Y gives
  // H = normalize((2, -1, 2)/3 + (0, 1, 0)) = (1, 1, 1) / sqrt 3, N.H = 1 / sqrt 3
  const float v[6] = {0.f, 1.f, 0.f, 0.f, 0.f, 0.f};
  const auto c = p.fragment<float>(v, nullptr, nullptr);
  const double spec = std::pow(1.0 / std::sqrt(3.0), 30.0);
  EXPECT_NEAR(c.r, kGrey + kGrey * spec, 1e-7);
  EXPECT_NEAR(c.g / (kGrey * spec), 1.0, 1e-4);
  // N.H < 0: no specular at all
  const float down[6] = {0.f, -1.f, 0.f, 0.f, 0.f, 0.f};
  const auto d = p.fragment<float>(down, nullptr, nullptr);
  EXPECT_NEAR(d.r, kGrey + 1.f / 3.f, 1e-6f);
  EXPECT_EQ(d.g, 0.f);
}

TEST(Phong, EyeIsThePassCamera) {
  PhongProgram p;
  p.colour = {0.f, 1.f, 0.f};
  const float v[6] = {0.f, 0.f, 1.f, 0.f, 0.f, 0.f};
  p.eye = {0.f, 0.f, 5.f};
  const float a = p.fragment<float>(v, nullptr, nullptr).r;
  p.eye = {-5.f, 0.f, 0.1f};
  const float b = p.fragment<float>(v, nullptr, nullptr).r;
  EXPECT_NE(a, b);  // only the specular term, which follows the eye, differs
}

TEST(Skybox, SamplesTheNormalizedDirectionWithItsDerivatives) {
  const textures::CubeMap sky = textures::make_desert_sky_cube(64);
  SkyboxProgram p;
  p.sky = &sky;
  // Scaling the position (and its derivatives) does not change the lookup.
  const float v[3] = {0.3f, 0.5f, -0.8f}, dx[3] = {0.01f, 0.f, 0.002f}, dy[3] = {0.f, -0.013f, 0.f};
  const float v2[3] = {300.f, 500.f, -800.f}, dx2[3] = {10.f, 0.f, 2.f}, dy2[3] = {0.f, -13.f, 0.f};
  const auto a = p.fragment<float>(v, dx, dy), b = p.fragment<float>(v2, dx2, dy2);
  EXPECT_NEAR(a.r, b.r, 1e-5f);
  EXPECT_NEAR(a.g, b.g, 1e-5f);
  EXPECT_NEAR(a.b, b.b, 1e-5f);
  EXPECT_EQ(a.a, 1.f);
  // and equals the cube lookup of the unit direction with the projected derivatives
  const lanes::Vec3<float> d = lanes::normalize(lanes::Vec3<float>(v[0], v[1], v[2]));
  const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const auto proj = [&](const float* q) {
    const float k = d.x * q[0] + d.y * q[1] + d.z * q[2];
    return lanes::Vec3<float>((q[0] - d.x * k) / len, (q[1] - d.y * k) / len, (q[2] - d.z * k) / len);
  };
  const auto c = textures::sample_cube(sky, textures::Sampler{}, d, proj(dx), proj(dy));
  EXPECT_NEAR(a.r, c.r, 1e-6f);
  EXPECT_NEAR(a.g, c.g, 1e-6f);
  EXPECT_NEAR(a.b, c.b, 1e-6f);
}

// The sky box's fast path: a box face drawn with SkyFaceProgram reads what
// SkyboxProgram reads for the same point, with the LOD from the same derivatives.
TEST(SkyFace, EqualsTheSkyboxOnEachBoxFace) {
  const textures::CubeMap sky = textures::make_desert_sky_cube(64);
  SkyboxProgram box;
  box.sky = &sky;
  SkyFaceProgram face;
  face.sky = &sky;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-499.f, 499.f), d(-3.f, 3.f);
  float worst = 0.f;
  for (int f = 0; f < 6; ++f) {
    face.face = f;
    const int axis = f / 2;
    const float sign = (f & 1) ? -1.f : 1.f;
    for (int n = 0; n < 500; ++n) {
      glm::vec3 p(u(rng), u(rng), u(rng)), dx(d(rng), d(rng), d(rng)), dy(d(rng), d(rng), d(rng));
      p[axis] = 500.f * sign, dx[axis] = 0.f, dy[axis] = 0.f;  // on the face's plane
      const float v[3] = {p.x, p.y, p.z}, vx[3] = {dx.x, dx.y, dx.z}, vy[3] = {dy.x, dy.y, dy.z};
      const auto a = box.fragment<float>(v, vx, vy);
      // (s, t) are affine on the plane: their derivatives are exact differences
      const glm::vec2 st = textures::cube_face_st(f, p);
      const glm::vec2 sx = textures::cube_face_st(f, p + dx) - st, sy = textures::cube_face_st(f, p + dy) - st;
      const float fv[2] = {st.x, st.y}, fx[2] = {sx.x, sx.y}, fy[2] = {sy.x, sy.y};
      const auto b = face.fragment<float>(fv, fx, fy);
      worst = std::max({worst, std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
      EXPECT_EQ(b.a, 1.f);
    }
  }
  // rounding of (s, t) and of the LOD only: well below an 8-bit step
  EXPECT_LT(worst, 5e-4f);
}

// ---- scalar against SIMD -------------------------------------------------------
constexpr int W = lanes::kLanes;

template <class P>
float max_lane_difference(const P& p, std::mt19937& rng, float scale, float dscale, int packets) {
  constexpr int N = P::kVaryings, K = P::kDerivatives > 0 ? P::kDerivatives : 1;
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  float worst = 0.f;
  for (int n = 0; n < packets; ++n) {
    alignas(64) float v[N][W], dx[K][W], dy[K][W];
    for (int c = 0; c < N; ++c)
      for (int l = 0; l < W; ++l) v[c][l] = scale * u(rng);
    for (int c = 0; c < K; ++c)
      for (int l = 0; l < W; ++l) dx[c][l] = dscale * u(rng), dy[c][l] = dscale * u(rng);
    lanes::vfloat vv[N], vx[K], vy[K];
    for (int c = 0; c < N; ++c) vv[c] = lanes::vfloat::load_aligned(v[c]);
    for (int c = 0; c < K; ++c) vx[c] = lanes::vfloat::load_aligned(dx[c]), vy[c] = lanes::vfloat::load_aligned(dy[c]);
    const auto simd = p.template fragment<lanes::vfloat>(vv, vx, vy);
    alignas(64) float r[4][W];
    simd.r.store_aligned(r[0]), simd.g.store_aligned(r[1]), simd.b.store_aligned(r[2]), simd.a.store_aligned(r[3]);
    for (int l = 0; l < W; ++l) {
      float sv[N], sx[K], sy[K];
      for (int c = 0; c < N; ++c) sv[c] = v[c][l];
      for (int c = 0; c < K; ++c) sx[c] = dx[c][l], sy[c] = dy[c][l];
      const auto s = p.template fragment<float>(sv, sx, sy);
      worst = std::max(
          {worst, std::abs(s.r - r[0][l]), std::abs(s.g - r[1][l]), std::abs(s.b - r[2][l]), std::abs(s.a - r[3][l])});
    }
  }
  return worst;
}

// Tolerance: the lookups are the same float arithmetic in both instances except
// log2 in the LOD (std::log2 vs xsimd::log2, an ulp or two), which moves the
// trilinear blend by ~1e-6; Phong differs by pow (std::pow vs xsimd::pow).
// 1e-5 absolute is 1/400 of an 8-bit step.
TEST(EnvPrograms, ScalarAndSimdInstancesAgree) {
  std::mt19937 rng(1234);
  const textures::CubeMap sky = textures::make_desert_sky_cube(64);
  EnvProgram env;
  env.env_map = &sky;
  EXPECT_LE(max_lane_difference(env, rng, 1.f, 0.05f, 2000), 1e-5f);
  SkyboxProgram box;
  box.sky = &sky;
  EXPECT_LE(max_lane_difference(box, rng, 500.f, 5.f, 2000), 1e-5f);
  SkyFaceProgram face;
  face.sky = &sky;
  for (int f = 0; f < 6; ++f) {
    face.face = f;
    EXPECT_LE(max_lane_difference(face, rng, 1.f, 0.05f, 500), 1e-5f);
  }
  PhongProgram phong;
  phong.colour = {1.f, 0.f, 0.f};
  phong.eye = {-10.f, 20.f, 30.f};
  EXPECT_LE(max_lane_difference(phong, rng, 20.f, 0.f, 2000), 1e-5f);
  phong.specular_pow = shading::SpecularPow::kSquaring;
  EXPECT_LE(max_lane_difference(phong, rng, 20.f, 0.f, 2000), 1e-5f);
  phong.fast_rsqrt = true;  // the scalar instance stays exact: the knob's error
  EXPECT_LE(max_lane_difference(phong, rng, 20.f, 0.f, 2000), 1e-5f);
  env.sampler.fast_log2 = true;
  EXPECT_LE(max_lane_difference(env, rng, 1.f, 0.05f, 2000), 1e-4f);
}

// Largest relative error of pow30(x) (8 lanes at a time) against the double
// x^30 over (0, 1] in steps of 2^-16.
template <class Pow>
double max_relative_error_of_pow30(Pow pow30) {
  double worst = 0.0;
  for (int i = 0; i < (1 << 16); i += W) {
    alignas(64) float x[W], y[W];
    for (int l = 0; l < W; ++l) x[l] = float(i + l + 1) / float(1 << 16);
    pow30(lanes::vfloat::load_aligned(x)).store_aligned(y);
    for (int l = 0; l < W; ++l) {
      const double ref = std::pow(double(x[l]), 30.0);
      if (ref > 1e-30) worst = std::max(worst, std::abs(y[l] - ref) / ref);
    }
  }
  return worst;
}

// The exact specular power of the SIMD instances, lanes::pow_non_negative, is
// xsimd::pow bit for bit on its domain x >= 0: 0, denormals, 1, random values in
// (0, 1] and above, for the scenes' exponents and others.
TEST(Phong, ExactPowIsXsimdPowOnNonNegativeBases) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.f, 1.f), big(1.f, 100.f);
  std::vector<float> xs = {0.f, 1e-40f, 1e-30f, 0.5f, 1.f, 1.0001f, 2.f};
  for (int i = 0; i < 4000; ++i) xs.push_back(i % 4 ? u(rng) : big(rng));
  int compared = 0;
  for (float e : {30.f, 32.f, 1.f, 0.5f, 7.3f, 0.f}) {
    for (size_t i = 0; i + lanes::kLanes <= xs.size(); i += lanes::kLanes) {
      const lanes::vfloat x = lanes::vfloat::load_unaligned(xs.data() + i);
      alignas(64) float a[lanes::kLanes], b[lanes::kLanes];
      shading::specular_power(x, e, shading::SpecularPow::kExact).store_aligned(a);
      xsimd::pow(x, lanes::vfloat(e)).store_aligned(b);
      for (int l = 0; l < lanes::kLanes; ++l, ++compared)
        ASSERT_EQ(std::memcmp(&a[l], &b[l], 4), 0) << xs[i + size_t(l)] << "^" << e << ": " << a[l] << " vs " << b[l];
    }
  }
  EXPECT_GT(compared, 20000);
}

// Repeated squaring for the exponent 30 (--fast-pow) against the double pow, in the
// SIMD instance: measured 1.4e-6 relative at most (4 squarings and 3 products), well
// below xsimd::pow's 7.5e-6 (next test).
TEST(Phong, SquaringPowRelativeErrorIsSmall) {
  const double worst = max_relative_error_of_pow30(
      [](lanes::vfloat x) { return shading::specular_power(x, 30.f, shading::SpecularPow::kSquaring); });
  std::printf("max relative error of x^30 by squaring on (0, 1]: %.3g\n", worst);
  EXPECT_LT(worst, 2e-6);
}

// The SIMD pow of the specular term against std::pow, over the whole input range:
// the largest relative error (measured: 7.5e-6, about 60 float ulps, from exp(30 log x))
// stays below 1e-5; times the specular weight 0x11/255 that is < 7e-7 absolute.
TEST(Phong, SimdPowRelativeErrorIsSmall) {
  const double worst = max_relative_error_of_pow30([](lanes::vfloat x) { return xsimd::pow(x, lanes::vfloat(30.f)); });
  std::printf("max relative error of xsimd::pow(x, 30) on (0, 1]: %.3g\n", worst);
  EXPECT_LT(worst, 1e-5);
}

TEST(EnvFeedback, RecordsTheFaceOfAnInteriorLookupOnly) {
  const textures::CubeMap cube = uniform_cube(0xFFFFFFFFu, 64);
  shading::CubeFeedback fb;
  shading::EnvFeedbackProgram p;
  p.env.env_map = &cube;
  p.out = &fb;
  // straight at the centre of +X, small derivatives: face 0, level 0 and 1
  const float v[4] = {1.f, 0.f, 0.f, 0.f}, d0[3] = {0.f, 0.001f, 0.f}, d1[3] = {0.f, 0.f, 0.001f};
  p.fragment<float>(v, d0, d1, true);
  EXPECT_EQ(fb.faces.load(), 1u);
  EXPECT_EQ(fb.max_level.load(), 1);
  EXPECT_EQ(fb.min_level.load(), 0);
  // near the +X / +Y edge: the four neighbours of +X are marked, not -X
  fb.reset();
  const float e[4] = {1.f, 0.99f, 0.f, 0.f};
  p.fragment<float>(e, d0, d1, true);
  EXPECT_EQ(fb.faces.load(), 0x3Fu & ~2u);
  // a huge LOD reaches the last level; NaN marks everything
  fb.reset();
  const float big[3] = {0.f, 100.f, 0.f};
  p.fragment<float>(v, big, d1, true);
  EXPECT_EQ(fb.max_level.load(), cube.levels() - 1);
  EXPECT_GE(fb.min_level.load(), cube.levels() - 2);
  fb.reset();
  const float nan[4] = {std::nanf(""), 0.f, 0.f, 0.f};
  p.fragment<float>(nan, d0, d1, true);
  EXPECT_EQ(fb.faces.load(), 0x3Fu);
  EXPECT_EQ(fb.min_level.load(), 0);
  // a helper lane (not live) records nothing, even a NaN
  fb.reset();
  p.fragment<float>(nan, d0, d1, false);
  EXPECT_EQ(fb.faces.load(), 0u);
  EXPECT_EQ(fb.min_level.load(), shading::CubeFeedback::kNone);
  // in a packet, only the live lanes count
  if constexpr (W == 8) {
    alignas(64) float pv[4][W], pd0[3][W], pd1[3][W], live[W];
    for (int l = 0; l < W; ++l) {
      const bool helper = l >= 4;  // helpers look straight at -Y with a tiny LOD
      pv[0][l] = helper ? 0.f : 1.f, pv[1][l] = helper ? -1.f : 0.f, pv[2][l] = 0.f, pv[3][l] = 0.f;
      for (int c = 0; c < 3; ++c) pd0[c][l] = 0.001f * float(c == 1), pd1[c][l] = 0.001f * float(c == 2);
      live[l] = helper ? 0.f : 1.f;
    }
    lanes::vfloat vv[4], vx[3], vy[3];
    for (int c = 0; c < 4; ++c) vv[c] = lanes::vfloat::load_aligned(pv[c]);
    for (int c = 0; c < 3; ++c)
      vx[c] = lanes::vfloat::load_aligned(pd0[c]), vy[c] = lanes::vfloat::load_aligned(pd1[c]);
    fb.reset();
    p.fragment<lanes::vfloat>(vv, vx, vy, lanes::vfloat::load_aligned(live) > lanes::vfloat(0.f));
    EXPECT_EQ(fb.faces.load(), 1u) << "the helper lanes' face -Y was recorded";
    EXPECT_EQ(fb.min_level.load(), 0);
    // the same packet with every lane live records -Y too
    fb.reset();
    p.fragment<lanes::vfloat>(vv, vx, vy, lanes::vfloat(0.f) == lanes::vfloat(0.f));
    EXPECT_EQ(fb.faces.load(), 1u | (1u << 3));
  }
}

}  // namespace
