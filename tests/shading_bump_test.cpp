// Tests of the bump-scene programs: TBN, Blinn-Phong, parallax, scalar vs SIMD.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "shading/bump.h"
#include "textures/procedural.h"

using namespace shading;
using lanes::Rgba;
using lanes::vfloat;
using textures::pack_rgba8;
using textures::Texture2D;

namespace {

Texture2D constant_texture(uint32_t texel, int n = 4) {
  return Texture2D::from_rgba8(n, n, std::vector<uint32_t>(size_t(n) * n, texel));
}

/// The uniforms of the plane at x (as the bump scene places them).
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

/// Runs a program's vertex stage on one vertex: the varyings.
template <class P>
std::array<float, P::kVaryings> varyings_of(const P& p, glm::vec3 pos, glm::vec2 uv) {
  std::array<float, P::kVaryings> v{};
  float clip[4];
  if constexpr (std::is_same_v<typename P::Vertex, TangentVertex>)
    p.vertex(TangentVertex{pos, {0, 0, 1}, uv, {1, 0, 0, 1}}, clip, v.data());
  else
    p.vertex(MeshVertex{pos, {0, 0, 1}, uv}, clip, v.data());
  return v;
}

template <class P>
constexpr bool raster_quads = requires {
  requires P::kQuadDerivatives;
};

const float kZeroD[8] = {};  // ParallaxProgram differentiates all eight varyings

}  // namespace

TEST(Bump, TangentFrameOfPlanesIsOrthonormalAndAxisAligned) {
  BumpUniforms u;
  for (float x : {-20.f, 0.f, 20.f}) {
    u.model = glm::translate(glm::mat4(1.f), glm::vec3(x, 0, 0));
    u.normal_matrix = glm::transpose(glm::inverse(glm::mat3(u.model)));
    const TangentFrame f = tangent_frame(u, {0, 0, 1}, {1, 0, 0, 1});
    EXPECT_NEAR(glm::length(f.t), 1.f, 1e-6f);
    EXPECT_NEAR(glm::length(f.b), 1.f, 1e-6f);
    EXPECT_NEAR(glm::length(f.n), 1.f, 1e-6f);
    EXPECT_NEAR(glm::dot(f.t, f.b), 0.f, 1e-6f);
    EXPECT_NEAR(glm::dot(f.t, f.n), 0.f, 1e-6f);
    EXPECT_NEAR(glm::dot(f.b, f.n), 0.f, 1e-6f);
    // TBN maps tangent-space axes to world +X, +Y, +Z
    const glm::mat3 tbn(f.t, f.b, f.n);
    const glm::vec3 ex = tbn * glm::vec3(1, 0, 0), ey = tbn * glm::vec3(0, 1, 0), ez = tbn * glm::vec3(0, 0, 1);
    EXPECT_NEAR(glm::distance(ex, glm::vec3(1, 0, 0)), 0.f, 1e-6f);
    EXPECT_NEAR(glm::distance(ey, glm::vec3(0, 1, 0)), 0.f, 1e-6f);
    EXPECT_NEAR(glm::distance(ez, glm::vec3(0, 0, 1)), 0.f, 1e-6f);
  }
}

// The per-vertex tangent frame with the plane's tangent (1, 0, 0, 1) gives the
// varyings of the former uniform tangent (1, 0, 0), b = cross(n, t), bit for bit (the
// bump image stays the same bytes); handedness -1 mirrors the bitangent.
TEST(Bump, PerVertexTangentFrameEqualsTheUniformOneOnThePlane) {
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  for (float x : {0.f, 20.f}) {
    const auto p = plane_program<ParallaxProgram>(x, flat, flat, flat);
    for (int i = 0; i <= 20; ++i) {
      const glm::vec3 pos(-7.5f + 0.75f * float(i), 7.5f - 0.6f * float(i % 7), 0.f);
      const glm::vec2 uv(float(i) / 20.f, 1.f - float(i % 7) / 7.f);
      float clip[4], v[8], vm[8];
      p.vertex(TangentVertex{pos, {0, 0, 1}, uv, {1, 0, 0, 1}}, clip, v);
      // the former vertex stage: the uniform tangent (1, 0, 0), b = cross(n, t)
      const glm::vec3 wp = glm::vec3(p.model * glm::vec4(pos, 1.f));
      const glm::vec3 n = glm::normalize(p.normal_matrix * glm::vec3(0, 0, 1));
      const glm::vec3 t = glm::normalize(glm::mat3(p.model) * glm::vec3(1, 0, 0)), b = glm::cross(n, t);
      const glm::vec3 l = p.light_position - wp, e = p.camera_position - wp;
      const float want[8] = {uv.x,           uv.y,           glm::dot(l, t), glm::dot(l, b),
                             glm::dot(l, n), glm::dot(e, t), glm::dot(e, b), glm::dot(e, n)};
      for (int k = 0; k < 8; ++k) EXPECT_EQ(v[k], want[k]) << "x " << x << " vertex " << i << " varying " << k;
      p.vertex(TangentVertex{pos, {0, 0, 1}, uv, {1, 0, 0, -1}}, clip, vm);
      for (int k = 0; k < 8; ++k) EXPECT_EQ(vm[k], k == 3 || k == 6 ? -v[k] : v[k]) << "mirrored, varying " << k;
    }
  }
}

TEST(Bump, VertexStageGivesTangentSpaceLightAndEyeVectors) {
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  const auto p = plane_program<NormalMapProgram>(20.f, flat, flat, flat);
  const auto v = varyings_of(p, {1.f, 2.f, 0.f}, {0.25f, 0.75f});  // world (21, 2, 0)
  EXPECT_EQ(v[0], 0.25f);
  EXPECT_EQ(v[1], 0.75f);
  // planes: tangent space = world axes
  EXPECT_NEAR(v[2], 10.f - 21.f, 1e-5f);
  EXPECT_NEAR(v[3], 10.f - 2.f, 1e-5f);
  EXPECT_NEAR(v[4], 20.f, 1e-5f);
  EXPECT_NEAR(v[5], -21.f, 1e-5f);
  EXPECT_NEAR(v[6], -2.f, 1e-5f);
  EXPECT_NEAR(v[7], 40.f, 1e-5f);
}

TEST(Bump, FlatNormalMapGivesTheFormulasLambertAndBlinnPhong) {
  // normal map texel (0.5, 0.5, 1) as floats: N = (0, 0, 1) exactly
  std::vector<float> nrm(4 * 16);
  for (int i = 0; i < 16; ++i) nrm[4 * i] = 0.5f, nrm[4 * i + 1] = 0.5f, nrm[4 * i + 2] = 1.f, nrm[4 * i + 3] = 1.f;
  const Texture2D normal = Texture2D::from_rgba_float(4, 4, nrm);
  const Texture2D albedo = constant_texture(pack_rgba8(200, 100, 50));
  const auto p = plane_program<NormalMapProgram>(0.f, albedo, normal, albedo);
  const glm::vec3 L(3.f, -2.f, 6.f), E(-1.f, 4.f, 8.f);
  const float v[8] = {0.3f, 0.6f, L.x, L.y, L.z, E.x, E.y, E.z};
  const Rgba<float> c = p.fragment<float>(v, kZeroD, kZeroD);
  const glm::vec3 l = glm::normalize(L), e = glm::normalize(E), h = glm::normalize(l + e);
  const float lambert = std::max(0.f, l.z), spec = std::pow(std::max(0.f, h.z), 32.f);
  const glm::vec3 base = glm::vec3(200, 100, 50) / 255.f;
  const glm::vec3 want = 0.2f * base + 0.8f * lambert * base + 0.5f * spec;
  EXPECT_NEAR(c.r, want.r, 2e-6f);
  EXPECT_NEAR(c.g, want.g, 2e-6f);
  EXPECT_NEAR(c.b, want.b, 2e-6f);
  EXPECT_EQ(c.a, 1.f);
  // a light behind the surface: ambient + specular only (the specular is not gated)
  const float vb[8] = {0.3f, 0.6f, 10.f, 0.f, -1.f, -10.f, 0.f, 3.f};
  const glm::vec3 hb = glm::normalize(glm::normalize(glm::vec3(10, 0, -1)) + glm::normalize(glm::vec3(-10, 0, 3)));
  const float spec_b = std::pow(hb.z, 32.f);
  ASSERT_GT(spec_b, 0.1f);
  EXPECT_NEAR(p.fragment<float>(vb, kZeroD, kZeroD).r, 0.2f * base.r + 0.5f * spec_b, 2e-6f);
}

TEST(Bump, SpecularPeaksWhenHalfVectorEqualsNormal) {
  std::vector<float> nrm(4 * 16);
  for (int i = 0; i < 16; ++i) nrm[4 * i] = 0.5f, nrm[4 * i + 1] = 0.5f, nrm[4 * i + 2] = 1.f, nrm[4 * i + 3] = 1.f;
  const Texture2D normal = Texture2D::from_rgba_float(4, 4, nrm);
  const Texture2D black = constant_texture(pack_rgba8(0, 0, 0));
  const auto p = plane_program<NormalMapProgram>(0.f, black, normal, black);
  // mirror L and E about N = z: H = N, spec = 1 -> colour = specular 0.5 (black albedo)
  const float v[8] = {0.5f, 0.5f, 3.f, 1.f, 5.f, -3.f, -1.f, 5.f};
  EXPECT_NEAR(p.fragment<float>(v, kZeroD, kZeroD).g, 0.5f, 1e-6f);
  // tilting E away lowers it
  float tilted[8] = {0.5f, 0.5f, 3.f, 1.f, 5.f, -2.f, -1.f, 5.f};
  EXPECT_LT(p.fragment<float>(tilted, kZeroD, kZeroD).g, 0.5f);
  tilted[5] = -4.f;
  EXPECT_LT(p.fragment<float>(tilted, kZeroD, kZeroD).g, 0.5f);
}

TEST(Bump, TextureMapReadsAlbedo) {
  const Texture2D albedo = constant_texture(pack_rgba8(10, 20, 30, 40));
  const auto p = plane_program<TextureMapProgram>(-20.f, albedo, albedo, albedo);
  const float v[2] = {0.7f, 0.1f};
  const Rgba<float> c = p.fragment<float>(v, kZeroD, kZeroD);
  EXPECT_EQ(c.r, 10.f / 255.f);
  EXPECT_EQ(c.b, 30.f / 255.f);
  EXPECT_EQ(c.a, 1.f);
}

TEST(Bump, ParallaxOffsetsUvAlongEyeXy) {
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  for (uint32_t hb : {0u, 51u, 255u}) {
    const Texture2D height = constant_texture(pack_rgba8(hb, hb, hb));
    const auto p = plane_program<ParallaxProgram>(20.f, flat, flat, height);
    const float h = hb / 255.f;
    const glm::vec3 E(2.f, -3.f, 6.f);  // |E| = 7
    const float v[8] = {0.4f, 0.2f, 0.f, 0.f, 1.f, E.x, E.y, E.z};
    const lanes::Vec2<float> uv = p.parallax_uv<float>(v, kZeroD, kZeroD);
    const float hsb = h * 0.04f - 0.02f;
    EXPECT_NEAR(uv.x, 0.4f + hsb * 2.f / 7.f, 1e-7f) << hb;
    EXPECT_NEAR(uv.y, 0.2f + hsb * -3.f / 7.f, 1e-7f) << hb;
  }
  // h = 0.5: zero offset (float height map: exactly 0.5)
  std::vector<float> half(4 * 16, 0.5f);
  const Texture2D h05 = Texture2D::from_rgba_float(4, 4, half);
  const auto p = plane_program<ParallaxProgram>(20.f, flat, flat, h05);
  const float v[8] = {0.4f, 0.2f, 0.f, 0.f, 1.f, 2.f, -3.f, 6.f};
  const lanes::Vec2<float> uv = p.parallax_uv<float>(v, kZeroD, kZeroD);
  EXPECT_EQ(uv.x, 0.4f);
  EXPECT_EQ(uv.y, 0.2f);
  // eye straight above: zero offset whatever h
  const Texture2D h1 = constant_texture(pack_rgba8(255, 255, 255));
  const auto q = plane_program<ParallaxProgram>(20.f, flat, flat, h1);
  const float above[8] = {0.4f, 0.2f, 0.f, 0.f, 1.f, 0.f, 0.f, 9.f};
  const lanes::Vec2<float> uva = q.parallax_uv<float>(above, kZeroD, kZeroD);
  EXPECT_EQ(uva.x, 0.4f);
  EXPECT_EQ(uva.y, 0.2f);
}

TEST(Bump, ParallaxLightsAtTheShiftedUv) {
  // albedo differs left/right of u = 0.5; a shift across the boundary changes the colour
  std::vector<uint32_t> px(64 * 64);
  for (int i = 0; i < 64 * 64; ++i) px[i] = (i % 64) < 32 ? pack_rgba8(255, 0, 0) : pack_rgba8(0, 0, 255);
  const Texture2D albedo = Texture2D::from_rgba8(64, 64, px);
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  const Texture2D h1 = constant_texture(pack_rgba8(255, 255, 255));
  const auto p = plane_program<ParallaxProgram>(20.f, albedo, flat, h1);
  // u = 0.49 (red side), E.x > 0 and h = 1: uv' = 0.49 + 0.02 * E.x/|E| > 0.5 (blue side)
  const float v[8] = {0.49f, 0.5f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.2f};
  const Rgba<float> c = p.fragment<float>(v, kZeroD, kZeroD);
  EXPECT_GT(c.b, c.r);
}

// The dependent lookups' LOD comes from the derivatives of uv' itself (a GPU's
// texture(albedo, uv')): where the height steps within a quad, uv' jumps between its
// pixels and the LOD rises; where the height is flat it is uv's. The albedo is a
// 1-texel checkerboard, so level 0 is black or white and the levels above grey: the
// old behaviour (uv's derivatives for every lookup) reads black at the step.
TEST(Bump, ParallaxLodRisesWhereTheHeightSteps) {
  constexpr int n = 64;
  std::vector<uint32_t> checker(n * n), step(n * n);
  for (int i = 0; i < n * n; ++i) {
    checker[i] = (i % n + i / n) % 2 ? pack_rgba8(255, 255, 255) : pack_rgba8(0, 0, 0);
    step[i] = (i % n) < n / 2 ? pack_rgba8(0, 0, 0) : pack_rgba8(255, 255, 255);
  }
  const Texture2D albedo = Texture2D::from_rgba8(n, n, checker), height = Texture2D::from_rgba8(n, n, step);
  const Texture2D flat = constant_texture(pack_rgba8(128, 128, 255));
  const auto p = plane_program<ParallaxProgram>(20.f, albedo, flat, height);
  // one texel per pixel along u (analytic LOD 0); quad 0's left column at u = 0.49
  // (h = 0), its right one across the step (h = 1); quad 1 at u = 0.2, flat.
  // E = (20, 0, 20): uv' = uv + (h * 0.04 - 0.02) * 0.707 (u jumps by 0.024 in quad 0).
  const float du = 1.f / n, u0[2] = {0.49f, 0.2f}, t0 = 10.5f / n;
  alignas(64) float lv[8][lanes::kLanes];  // (16 lanes: quads 2 and 3 repeat 0 and 1)
  for (int l = 0; l < lanes::kLanes; ++l) {
    const float v[8] = {u0[l / 4 % 2] + float(l % 2) * du, t0 + float(l / 2 % 2) * du, 5.f, 5.f, 20.f, 20.f, 0.f, 20.f};
    for (int k = 0; k < 8; ++k) lv[k][l] = v[k];
  }
  vfloat v[8], dx[8], dy[8];
  for (int k = 0; k < 8; ++k) v[k] = vfloat::load_aligned(lv[k]), dx[k] = dy[k] = vfloat(0.f);
  dx[0] = dy[1] = vfloat(du);
  const lanes::Grad2<vfloat> g = p.parallax_uv_derivatives<vfloat>(v, dx, dy);
  const vfloat lod = textures::mip_lambda(n, n, g.dx.x, g.dx.y, g.dy.x, g.dy.y);
  const vfloat old_lod = textures::mip_lambda(n, n, dx[0], dx[1], dy[0], dy[1]);
  for (int l = 0; l < 4; ++l) {
    // the coarse difference: h = 0.86 at the right column (bilinear across the step)
    EXPECT_NEAR(g.dx.x.get(l), du + 0.86f * 0.04f * std::sqrt(0.5f), 1e-5f) << l;
    EXPECT_GT(lod.get(l), 1.3f) << l;  // log2(2.56 texels)
    EXPECT_NEAR(old_lod.get(l), 0.f, 1e-6f) << l;
  }
  for (int l = 4; l < 8; ++l) {
    EXPECT_NEAR(g.dx.x.get(l), du, 1e-6f) << l;
    EXPECT_NEAR(g.dy.y.get(l), du, 1e-6f) << l;
    EXPECT_NEAR(lod.get(l), 0.f, 1e-4f) << l;
  }
  // at n x n samples the one-pixel differences are scaled as the analytic derivatives
  const lanes::Grad2<vfloat> g2 = p.parallax_uv_derivatives<vfloat>(v, dx, dy, 0.5f);
  EXPECT_NEAR(g2.dx.x.get(4), 0.5f * du, 1e-6f);
  EXPECT_NEAR(g2.dy.y.get(4), 0.5f * du, 1e-6f);
  // the colour: grey from the upper levels at the step (not the black texel the old
  // LOD reads there), the same as with uv's derivatives where flat
  const Rgba<vfloat> c = p.fragment<vfloat>(v, dx, dy);
  const float uv0[2] = {g.value.x.get(0), g.value.y.get(0)};
  const Rgba<float> old =
      shading::detail::lit_fragment<float>(p, uv0[0], uv0[1], kZeroD, kZeroD, {5.f, 5.f, 20.f}, {20.f, 0.f, 20.f});
  const Rgba<float> base_old = textures::sample(albedo, p.sampler, uv0[0], uv0[1], du, 0.f, 0.f, du);
  EXPECT_LT(base_old.r, 0.1f);           // the old lookup: (nearly) the black texel 30
  EXPECT_GT(c.r.get(0) - old.r, 0.15f);  // the new one: grey, brighter
  const float uv4[2] = {g.value.x.get(4), g.value.y.get(4)};
  const float d4[2] = {du, 0.f}, e4[2] = {0.f, du};
  const Rgba<float> flat4 =
      shading::detail::lit_fragment<float>(p, uv4[0], uv4[1], d4, e4, {5.f, 5.f, 20.f}, {20.f, 0.f, 20.f});
  EXPECT_NEAR(c.r.get(4), flat4.r, 1e-4f);
}

TEST(Bump, SquaringPowMatchesExactPowClosely) {
  float max_rel = 0.f;
  for (int i = 1; i <= 100000; ++i) {
    const float x = i / 100000.f;
    const float e = std::pow(x, 32.f), s = specular_power(x, 32.f, SpecularPow::kSquaring);
    if (e > 1e-30f) max_rel = std::max(max_rel, std::fabs(s - e) / e);
  }
  EXPECT_LT(max_rel, 1e-5f);  // measured: ~2e-6 (a few ulps over 5 squarings)
  std::printf("max relative error of squaring pow^32: %g\n", max_rel);
  EXPECT_EQ(specular_power(0.f, 32.f, SpecularPow::kSquaring), 0.f);
  EXPECT_EQ(specular_power(1.f, 32.f, SpecularPow::kSquaring), 1.f);
}

/// Runs the scalar and SIMD fragment() of a program on random varyings. A program
/// with quad derivatives gets affine varyings over each 2x2 quad (random per quad),
/// where the scalar instance's neighbours are the quad's pixels, and is compared at
/// the quads' upper-left pixels, whose coarse differences those are.
template <class P>
void expect_scalar_simd_agree(const P& p, unsigned seed) {
  constexpr int K = P::kDerivatives;
  constexpr bool kQuads = raster_quads<P>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uv(-0.5f, 1.5f), vec(-30.f, 30.f), d(-0.01f, 0.01f), dvec(-0.05f, 0.05f);
  for (int it = 0; it < 300; ++it) {
    alignas(64) float v[P::kVaryings][lanes::kLanes], dx[K][lanes::kLanes], dy[K][lanes::kLanes];
    for (int i = 0; i < lanes::kLanes; ++i) {
      v[0][i] = uv(rng), v[1][i] = uv(rng);
      for (int k = 2; k < P::kVaryings; ++k) v[k][i] = vec(rng);
      if (P::kVaryings > 4) v[4][i] = std::fabs(v[4][i]) + 1.f, v[7][i] = std::fabs(v[7][i]) + 1.f;
      for (int k = 0; k < K; ++k) dx[k][i] = k < 2 ? d(rng) : dvec(rng), dy[k][i] = k < 2 ? d(rng) : dvec(rng);
      if (kQuads && i % 4 != 0) {  // pixel (i % 2, i / 2 % 2) of the quad of lane i & ~3
        const int o = i & ~3;
        for (int k = 0; k < P::kVaryings; ++k)
          v[k][i] = v[k][o] + float(i % 2) * dx[k][o] + float(i / 2 % 2) * dy[k][o], dx[k][i] = dx[k][o],
          dy[k][i] = dy[k][o];
      }
    }
    vfloat vv[P::kVaryings], vdx[K], vdy[K];
    for (int k = 0; k < P::kVaryings; ++k) vv[k] = vfloat::load_aligned(v[k]);
    for (int k = 0; k < K; ++k) vdx[k] = vfloat::load_aligned(dx[k]), vdy[k] = vfloat::load_aligned(dy[k]);
    const Rgba<vfloat> cv = p.template fragment<vfloat>(vv, vdx, vdy);
    alignas(64) float r[lanes::kLanes], g[lanes::kLanes], b[lanes::kLanes], a[lanes::kLanes];
    cv.r.store_aligned(r), cv.g.store_aligned(g), cv.b.store_aligned(b), cv.a.store_aligned(a);
    for (int i = 0; i < lanes::kLanes; i += kQuads ? 4 : 1) {
      float sv[P::kVaryings], sdx[K], sdy[K];
      for (int k = 0; k < P::kVaryings; ++k) sv[k] = v[k][i];
      for (int k = 0; k < K; ++k) sdx[k] = dx[k][i], sdy[k] = dy[k][i];
      const Rgba<float> cs = p.template fragment<float>(sv, sdx, sdy);
      ASSERT_NEAR(cs.r, r[i], 2e-5f);
      ASSERT_NEAR(cs.g, g[i], 2e-5f);
      ASSERT_NEAR(cs.b, b[i], 2e-5f);
      ASSERT_EQ(cs.a, a[i]);
    }
  }
}

TEST(Bump, ScalarAndSimdProgramsAgree) {
  const textures::BrickTextures bricks = textures::make_brick_textures(64);
  expect_scalar_simd_agree(plane_program<TextureMapProgram>(-20.f, bricks.albedo, bricks.normal, bricks.height), 1);
  expect_scalar_simd_agree(plane_program<NormalMapProgram>(0.f, bricks.albedo, bricks.normal, bricks.height), 2);
  expect_scalar_simd_agree(plane_program<ParallaxProgram>(20.f, bricks.albedo, bricks.normal, bricks.height), 3);
  auto fast = plane_program<NormalMapProgram>(0.f, bricks.albedo, bricks.normal, bricks.height);
  fast.specular_pow = SpecularPow::kSquaring;
  expect_scalar_simd_agree(fast, 4);
  // every fast knob in the SIMD instance (the scalar one stays exact for rsqrt)
  auto all = plane_program<ParallaxProgram>(20.f, bricks.albedo, bricks.normal, bricks.height);
  all.specular_pow = SpecularPow::kSquaring;
  all.fast_rsqrt = true;
  all.sampler.fast_log2 = true;
  expect_scalar_simd_agree(all, 5);
}
