// The lane vocabulary (lanes/lanes.h, lanes/gather.h) at 16 lanes against 8: fused
// multiply-adds round once at both widths (xsimd 8.1's AVX-512 fma is two roundings
// unless lanes.h supplies the kernel), and every function a sampler or shader uses
// gives the same bits per lane (random inputs over each function's domain, the fast
// approximations included). Skipped where the compiler does not target AVX-512.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "lanes/gather.h"

#if defined(__AVX512F__) && defined(__AVX512BW__)

namespace {

using F8 = lanes::Float<8>;
using F16 = lanes::Float<16>;

/// fn(a, b) on 16 random lanes as one 16-lane batch and as two 8-lane ones: the
/// number of lanes whose bits differ, over `trials` packets.
template <class Fn>
int differing_lanes(const Fn& fn, float lo, float hi, int trials = 4000) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(lo, hi);
  int bad = 0;
  for (int t = 0; t < trials; ++t) {
    alignas(64) float a[16], b[16], r16[16], r8[16];
    for (int l = 0; l < 16; ++l) a[l] = d(rng), b[l] = d(rng);
    fn(F16::load_aligned(a), F16::load_aligned(b)).store_aligned(r16);
    for (int h = 0; h < 2; ++h) fn(F8::load_aligned(a + 8 * h), F8::load_aligned(b + 8 * h)).store_aligned(r8 + 8 * h);
    for (int l = 0; l < 16; ++l) bad += std::memcmp(&r16[l], &r8[l], 4) != 0;
  }
  return bad;
}

}  // namespace

// (1 + 2^-23)^2 - (1 + 2^-22) is 2^-46 with one rounding, 0 with two. (Without
// lanes.h's kernels the 16-lane result is left to the compiler's contraction of
// xsimd's x * y + z: 0 under -ffp-contract=off.)
TEST(LaneVocabulary, FusedMultiplyAddRoundsOnceAtEveryWidth) {
  volatile float av = 1.f + 0x1p-23f, cv = -(1.f + 0x1p-22f);  // not folded at compile time
  const float a = av, c = cv;
  EXPECT_EQ(xsimd::fma(F16(a), F16(a), F16(c)).get(15), 0x1p-46f);
  EXPECT_EQ(xsimd::fma(F8(a), F8(a), F8(c)).get(7), 0x1p-46f);
  EXPECT_EQ(lanes::fma(F16(a), F16(a), F16(c)).get(0), 0x1p-46f);
  EXPECT_EQ(xsimd::fms(F16(a), F16(a), F16(-c)).get(3), 0x1p-46f);
  EXPECT_EQ(xsimd::fnma(F16(a), F16(a), F16(-c)).get(3), -0x1p-46f);
  EXPECT_EQ(xsimd::fnms(F16(a), F16(a), F16(c)).get(3), -0x1p-46f);
}

TEST(LaneVocabulary, MathAt16LanesIsItsEightLaneInstanceBitForBit) {
  const auto k30 = [](auto b) { return b * decltype(b)(30.f); };
  EXPECT_EQ(differing_lanes([&](auto a, auto b) { return xsimd::pow(a, k30(b)); }, 0.f, 1.f), 0) << "pow";
  EXPECT_EQ(differing_lanes([&](auto a, auto b) { return lanes::pow_non_negative(a, k30(b)); }, 0.f, 1.f), 0);
  EXPECT_EQ(differing_lanes([](auto a, auto) { return lanes::exp2(a); }, -20.f, 20.f), 0) << "exp2";
  EXPECT_EQ(differing_lanes([](auto a, auto) { return lanes::log2(a); }, 0.f, 100.f), 0) << "log2";
  EXPECT_EQ(differing_lanes([](auto a, auto) { return lanes::cbrt(a); }, -8.f, 8.f), 0) << "cbrt";
  EXPECT_EQ(differing_lanes([](auto a, auto) { return lanes::rsqrt(a); }, 0.f, 100.f), 0) << "rsqrt";
  EXPECT_EQ(differing_lanes([](auto a, auto) { return lanes::rsqrt_fast(a); }, 0.f, 100.f), 0) << "rsqrt_fast";
  EXPECT_EQ(differing_lanes([](auto a, auto) { return lanes::log2_fast(a); }, 0.f, 1e6f), 0) << "log2_fast";
  EXPECT_EQ(differing_lanes([](auto a, auto) { return lanes::floor(a); }, -1e3f, 1e3f), 0) << "floor";
  EXPECT_EQ(differing_lanes([](auto a, auto b) { return lanes::select(a < b, a / b, b - a); }, -1.f, 1.f), 0);
}

TEST(LaneVocabulary, GathersAt16LanesAreTheirEightLaneInstancesBitForBit) {
  std::vector<int32_t> texels(4096);
  std::vector<float> floats(4096);
  for (size_t i = 0; i < texels.size(); ++i)
    texels[i] = int32_t(uint32_t(i) * 2654435761u), floats[i] = float(i) * 0.37f - 100.f;
  // (the index computation of the samplers: a clamped float converted, then read)
  const auto read = [&](auto a, auto) {
    using F = decltype(a);
    const auto i = lanes::to_index(lanes::clamp_index(a, F(4094.f)));
    auto q0 = i, q1 = i;
    lanes::gather_pair(texels.data(), i, q0, q1);
    return lanes::byte_of<F, 1>(q0) + lanes::byte_of<F, 3>(q1) + lanes::byte_of<F, 0>(lanes::gather(texels.data(), i)) +
           lanes::gather(floats.data(), i) + lanes::gather_f<F>(floats.data(), i + decltype(i)(1));
  };
  EXPECT_EQ(differing_lanes(read, -100.f, 5000.f), 0);
}

#else
TEST(LaneVocabulary, SkippedWithoutAvx512) {
  GTEST_SKIP() << "the compiler does not target AVX-512: no 16-lane instance";
}
#endif
