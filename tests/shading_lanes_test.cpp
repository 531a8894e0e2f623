// Every program of shading/ at 16 lanes gives, lane by lane, the bits of its 8-lane
// instance (lanes/lanes.h: the same IEEE result per lane at every width; textures'
// samplers and cube maps included, through the programs' lookups): random varyings
// and derivatives, 16 per trial, shaded as one 16-lane packet and as two 8-lane ones
// (whose quads are the 16-lane packet's, so quad derivatives see the same
// neighbours), with every quality knob (--fast-rsqrt, --fast-pow, --fast-log2,
// the filters). Skipped where the compiler does not target AVX-512.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "shading/bump.h"
#include "shading/env.h"
#include "shading/toon.h"
#include "textures/procedural.h"

#if defined(__AVX512F__) && defined(__AVX512BW__)

namespace {

using F8 = lanes::Float<8>;
using F16 = lanes::Float<16>;

template <class P, class F>
lanes::Rgba<F> shade(const P& p, const F* v, const F* dx, const F* dy) {
  if constexpr (requires { requires P::kQuadDerivatives; })
    return p.template fragment<F>(v, dx, dy, 0.5f);
  else if constexpr (requires { requires P::kLiveMask; })
    return p.template fragment<F>(v, dx, dy, F(0.f) == F(0.f));
  else
    return p.template fragment<F>(v, dx, dy);
}

/// Varyings uniform in [lo, hi], derivatives in [dlo, dhi] with random signs.
template <class P>
void expect_16_lanes_are_8_lanes(const P& p, float lo, float hi, float dlo, float dhi, const char* what) {
  constexpr int N = P::kVaryings, K = P::kDerivatives > 0 ? P::kDerivatives : 1;
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> value(lo, hi), deriv(dlo, dhi);
  std::bernoulli_distribution sign(0.5);
  int compared = 0;
  for (int trial = 0; trial < 64; ++trial) {
    alignas(64) float v[N][16], dx[K][16], dy[K][16];
    for (int i = 0; i < N; ++i)
      for (int l = 0; l < 16; ++l) v[i][l] = value(rng);
    for (int i = 0; i < K; ++i)
      for (int l = 0; l < 16; ++l)
        dx[i][l] = sign(rng) ? deriv(rng) : -deriv(rng), dy[i][l] = sign(rng) ? deriv(rng) : -deriv(rng);
    F16 v16[N], dx16[K], dy16[K];
    F8 v8[2][N], dx8[2][K], dy8[2][K];
    for (int i = 0; i < N; ++i) {
      v16[i] = F16::load_aligned(v[i]);
      for (int h = 0; h < 2; ++h) v8[h][i] = F8::load_aligned(v[i] + 8 * h);
    }
    for (int i = 0; i < K; ++i) {
      dx16[i] = F16::load_aligned(dx[i]), dy16[i] = F16::load_aligned(dy[i]);
      for (int h = 0; h < 2; ++h)
        dx8[h][i] = F8::load_aligned(dx[i] + 8 * h), dy8[h][i] = F8::load_aligned(dy[i] + 8 * h);
    }
    const lanes::Rgba<F16> c16 = shade(p, v16, dx16, dy16);
    alignas(64) float a16[4][16], a8[4][16];
    c16.r.store_aligned(a16[0]), c16.g.store_aligned(a16[1]), c16.b.store_aligned(a16[2]), c16.a.store_aligned(a16[3]);
    for (int h = 0; h < 2; ++h) {
      const lanes::Rgba<F8> c8 = shade(p, v8[h], dx8[h], dy8[h]);
      c8.r.store_aligned(a8[0] + 8 * h), c8.g.store_aligned(a8[1] + 8 * h);
      c8.b.store_aligned(a8[2] + 8 * h), c8.a.store_aligned(a8[3] + 8 * h);
    }
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 16; ++l, ++compared) {
        uint32_t b16, b8;
        std::memcpy(&b16, &a16[k][l], 4), std::memcpy(&b8, &a8[k][l], 4);
        ASSERT_EQ(b16, b8) << what << ": trial " << trial << " lane " << l << " channel " << k << ": " << a16[k][l]
                           << " at 16 lanes, " << a8[k][l] << " at 8";
      }
  }
  EXPECT_EQ(compared, 64 * 4 * 16);
}

template <class P>
P bump_program(const textures::BrickTextures& bricks) {
  P p;
  p.model = glm::translate(glm::mat4(1.f), glm::vec3(3.f, 0.f, 0.f));
  p.normal_matrix = glm::transpose(glm::inverse(glm::mat3(p.model)));
  p.view_proj = glm::perspective(glm::radians(75.f), 1.f, 0.1f, 1000.f) *
                glm::lookAt(glm::vec3(0, 0, 40), glm::vec3(0), glm::vec3(0, 1, 0));
  p.albedo = &bricks.albedo;
  p.normal_map = &bricks.normal;
  p.height_map = &bricks.height;
  return p;
}

/// The bump program in every quality mode the scene offers.
template <class P>
void expect_bump_modes(const textures::BrickTextures& bricks, const char* what) {
  for (int mode = 0; mode < 5; ++mode) {
    P p = bump_program<P>(bricks);
    p.fast_rsqrt = mode == 1 || mode == 4;
    p.specular_pow = mode == 2 || mode == 4 ? shading::SpecularPow::kSquaring : shading::SpecularPow::kExact;
    p.sampler.fast_log2 = mode == 3 || mode == 4;
    if (mode == 4) p.sampler.filter = textures::Filter::kBilinear;
    // uv over a few repeats, tangent-space vectors of either sign; derivatives from
    // magnification to minification over several mip levels
    expect_16_lanes_are_8_lanes(p, -2.f, 2.f, 1e-4f, 0.2f, what);
  }
}

}  // namespace

TEST(LaneWidths, ToonAt16LanesIsItsEightLaneInstanceBitForBit) {
  shading::ToonProgram p;
  expect_16_lanes_are_8_lanes(p, -1.f, 1.f, 0.f, 0.f, "toon");
  p.fast_rsqrt = true;
  expect_16_lanes_are_8_lanes(p, -1.f, 1.f, 0.f, 0.f, "toon --fast-rsqrt");
}

TEST(LaneWidths, BumpProgramsAt16LanesAreTheirEightLaneInstancesBitForBit) {
  const textures::BrickTextures bricks = textures::make_brick_textures(64);
  expect_bump_modes<shading::TextureMapProgram>(bricks, "texture map");
  expect_bump_modes<shading::NormalMapProgram>(bricks, "normal map");
  expect_bump_modes<shading::ParallaxProgram>(bricks, "parallax (quad derivatives)");
  expect_bump_modes<shading::ParallaxAnalyticProgram>(bricks, "parallax (analytic)");
}

TEST(LaneWidths, EnvProgramsAt16LanesAreTheirEightLaneInstancesBitForBit) {
  const textures::CubeMap sky = textures::make_desert_sky_cube(64);
  for (const textures::Filter f :
       {textures::Filter::kTrilinear, textures::Filter::kBilinear, textures::Filter::kNearest})
    for (const bool fast_log2 : {false, true}) {
      shading::EnvProgram env;
      env.env_map = &sky;
      env.sampler.filter = f, env.sampler.fast_log2 = fast_log2;
      expect_16_lanes_are_8_lanes(env, -1.f, 1.f, 1e-4f, 0.1f, "env sphere");
      shading::SkyboxProgram box;
      box.sky = &sky;
      box.sampler.filter = f, box.sampler.fast_log2 = fast_log2;
      expect_16_lanes_are_8_lanes(box, -50.f, 50.f, 1e-3f, 1.f, "skybox");
      shading::SkyFaceProgram face;
      face.sky = &sky, face.face = 2;
      face.sampler.filter = f, face.sampler.fast_log2 = fast_log2;
      expect_16_lanes_are_8_lanes(face, -1.f, 1.f, 1e-4f, 0.1f, "sky face");
    }
  for (int mode = 0; mode < 3; ++mode) {
    shading::PhongProgram phong;
    phong.eye = {0.f, 0.f, 40.f};
    phong.fast_rsqrt = mode >= 1;
    phong.specular_pow = mode == 2 ? shading::SpecularPow::kSquaring : shading::SpecularPow::kExact;
    expect_16_lanes_are_8_lanes(phong, -10.f, 10.f, 0.f, 0.f, "phong");
  }
}

#else
TEST(LaneWidths, SkippedWithoutAvx512) { GTEST_SKIP() << "the compiler does not target AVX-512: no 16-lane instance"; }
#endif
