// Toon shader: band thresholds (exclusive lower bounds), exact colours, and the
// scalar and SIMD instances agreeing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shading/toon.h"

namespace {

using shading::toon_band;

void expect_colour(const lanes::Rgba<float>& c, float r, float g, float b) {
  EXPECT_EQ(c.r, r);
  EXPECT_EQ(c.g, g);
  EXPECT_EQ(c.b, b);
  EXPECT_EQ(c.a, 1.f);
}

TEST(Toon, BandBoundaryIsExclusive) {
  // At each threshold the lower band applies; just above it, the upper one.
  expect_colour(toon_band(0.8f), 0.3f, 0.3f, 0.6f);
  expect_colour(toon_band(std::nextafter(0.8f, 1.f)), 0.8f, 0.8f, 1.0f);
  expect_colour(toon_band(0.6f), 0.2f, 0.2f, 0.4f);
  expect_colour(toon_band(std::nextafter(0.6f, 1.f)), 0.3f, 0.3f, 0.6f);
  expect_colour(toon_band(0.3f), 0.1f, 0.1f, 0.2f);
  expect_colour(toon_band(std::nextafter(0.3f, 1.f)), 0.2f, 0.2f, 0.4f);
}

TEST(Toon, ExactColoursAcrossTheRange) {
  expect_colour(toon_band(1.f), 0.8f, 0.8f, 1.0f);
  expect_colour(toon_band(0.7f), 0.3f, 0.3f, 0.6f);
  expect_colour(toon_band(0.45f), 0.2f, 0.2f, 0.4f);
  expect_colour(toon_band(0.f), 0.1f, 0.1f, 0.2f);
  expect_colour(toon_band(-1.f), 0.1f, 0.1f, 0.2f);
}

TEST(Toon, NaNFallsToTheDarkestBand) { expect_colour(toon_band(std::nanf("")), 0.1f, 0.1f, 0.2f); }

TEST(Toon, FragmentNormalizesTheInterpolatedNormal) {
  shading::ToonProgram p;
  // A normal towards the light, of length 7: d = 1 after normalization.
  const float n[3] = {7.f / std::sqrt(3.f), 7.f / std::sqrt(3.f), 7.f / std::sqrt(3.f)};
  expect_colour(p.fragment<float>(n, nullptr, nullptr), 0.8f, 0.8f, 1.0f);
  const float away[3] = {-1.f, -1.f, -1.f};
  expect_colour(p.fragment<float>(away, nullptr, nullptr), 0.1f, 0.1f, 0.2f);
}

TEST(Toon, ScalarAndSimdInstancesAgree) {
  shading::ToonProgram p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2.f, 2.f);
  constexpr int W = lanes::kLanes;
  int mismatches = 0;
  for (int it = 0; it < 20000; ++it) {
    alignas(64) float v[3][W];
    for (int c = 0; c < 3; ++c)
      for (int l = 0; l < W; ++l) v[c][l] = u(rng);
    // Put some lanes exactly on band thresholds: d = 0.8 etc. along the light.
    if (it % 4 == 0) {
      const float t[4] = {0.8f, 0.6f, 0.3f, 0.f};
      const float k = 1.f / std::sqrt(3.f);
      for (int l = 0; l < W; l += 2) {
        const float d = t[(l / 2) % 4];
        // n = d * L + e * perp, |n| = 1.
        const float e = std::sqrt(1.f - d * d);
        v[0][l] = d * k + e * 0.70710678f;
        v[1][l] = d * k - e * 0.70710678f;
        v[2][l] = d * k;
      }
    }
    const lanes::vfloat vv[3] = {lanes::vfloat::load_aligned(v[0]), lanes::vfloat::load_aligned(v[1]),
                                 lanes::vfloat::load_aligned(v[2])};
    const auto c = p.fragment<lanes::vfloat>(vv, nullptr, nullptr);
    for (int l = 0; l < W; ++l) {
      const float s[3] = {v[0][l], v[1][l], v[2][l]};
      const auto ref = p.fragment<float>(s, nullptr, nullptr);
      mismatches += ref.r != c.r.get(l) || ref.g != c.g.get(l) || ref.b != c.b.get(l) || ref.a != c.a.get(l);
    }
  }
  // Both instances compute the same float operations in the same order.
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
