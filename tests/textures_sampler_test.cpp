// Tests of Texture2D, its mip chain and the 2D sampler (scalar reference and SIMD).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "textures/sampler.h"
#include "textures/texture2d.h"

using namespace textures;
using lanes::Rgba;
using lanes::vfloat;

namespace {

/// A w x h RGBA8 texture whose texel (x, y) has r = 10 x + 1... distinct per texel.
Texture2D gradient_texture(int w, int h, bool mips = true) {
  std::vector<uint32_t> t(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) t[size_t(y) * w + x] = pack_rgba8(x * 16 + 3, y * 16 + 5, (x * 7 + y * 13) & 255, 200);
  return Texture2D::from_rgba8(w, h, t, mips);
}

float byte_value(uint32_t b) { return float(b) / 255.f; }

Sampler make_sampler(Filter f, Wrap w) {
  Sampler s;
  s.filter = f;
  s.wrap_s = s.wrap_t = w;
  return s;
}

Rgba<float> at(const Texture2D& t, const Sampler& s, float u, float v, float lod = 0.f) {
  return sample_lod<float>(t, s, u, v, lod);
}

}  // namespace

TEST(Texture2D, MipChainSizesFloorHalves) {
  const Texture2D t = gradient_texture(12, 5);
  ASSERT_EQ(t.levels(), 4);  // 12x5, 6x2, 3x1, 1x1
  EXPECT_EQ(t.width(1), 6);
  EXPECT_EQ(t.height(1), 2);
  EXPECT_EQ(t.width(2), 3);
  EXPECT_EQ(t.height(2), 1);
  EXPECT_EQ(t.width(3), 1);
  EXPECT_EQ(t.height(3), 1);
}

TEST(Texture2D, MipChainOfKnownImageIsRounded2x2Box) {
  // 4x2 image: level 1 is 2x1, each texel the rounded average of a 2x2 block
  std::vector<uint32_t> px = {pack_rgba8(0, 0, 0, 255), pack_rgba8(1, 10, 255, 255), pack_rgba8(100, 0, 0, 0),
                              pack_rgba8(200, 0, 0, 0), pack_rgba8(1, 20, 255, 255), pack_rgba8(1, 30, 255, 255),
                              pack_rgba8(50, 0, 0, 0),  pack_rgba8(51, 0, 0, 1)};
  const Texture2D t = Texture2D::from_rgba8(4, 2, px);
  ASSERT_EQ(t.levels(), 3);
  // (0+1+1+1+2)>>2 = 1, (0+10+20+30+2)>>2 = 15, (0+255*3+2)>>2 = 191, 255
  EXPECT_EQ(t.rgba8(1)[0], pack_rgba8(1, 15, 191, 255));
  // (100+200+50+51+2)>>2 = 100, alpha (0+0+0+1+2)>>2 = 0
  EXPECT_EQ(t.rgba8(1)[1], pack_rgba8(100, 0, 0, 0));
  // level 2 = box of level 1 in x only (2x1 -> 1x1): (1+100+1)/2 rounded = 51 ... weights 0.5
  EXPECT_EQ(t.rgba8(2)[0], pack_rgba8(51, 8, 96, 128));
}

TEST(Texture2D, OddSizeMipIsAreaWeighted) {
  // 3x1 -> 1x1: mean of the three texels
  std::vector<uint32_t> px = {pack_rgba8(0, 0, 0, 0), pack_rgba8(30, 0, 0, 0), pack_rgba8(90, 0, 0, 0)};
  const Texture2D t = Texture2D::from_rgba8(3, 1, px);
  ASSERT_EQ(t.levels(), 2);
  EXPECT_EQ(t.rgba8(1)[0] & 0xFF, 40u);
}

TEST(Texture2D, FloatMipIsExactBox) {
  std::vector<float> px(4 * 4);
  for (int i = 0; i < 16; ++i) px[i] = float(i);
  const Texture2D t = Texture2D::from_rgba_float(2, 2, px);
  ASSERT_EQ(t.levels(), 2);
  const glm::vec4 c = t.texel(1, 0, 0);
  EXPECT_FLOAT_EQ(c.r, (0 + 4 + 8 + 12) / 4.f);
  EXPECT_FLOAT_EQ(c.a, (3 + 7 + 11 + 15) / 4.f);
}

TEST(Texture2D, RejectsBadSizes) {
  EXPECT_THROW(Texture2D::from_rgba8(0, 4, {}), std::invalid_argument);
  EXPECT_THROW(Texture2D::from_rgba8(kMaxTextureSize + 1, 1, {}), std::invalid_argument);
  std::vector<uint32_t> three(3);
  EXPECT_THROW(Texture2D::from_rgba8(2, 2, three), std::invalid_argument);
}

TEST(Sampler, NearestReadsExactTexelAtCentres) {
  const Texture2D t = gradient_texture(8, 4);
  const Sampler s = make_sampler(Filter::kNearest, Wrap::kRepeat);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      const Rgba<float> c = at(t, s, (x + 0.5f) / 8, (y + 0.5f) / 4);
      EXPECT_EQ(c.r, byte_value(x * 16 + 3));
      EXPECT_EQ(c.g, byte_value(y * 16 + 5));
      EXPECT_EQ(c.a, byte_value(200));
    }
}

TEST(Sampler, BilinearIsExactAtTexelCentresAndHalfwayBetween) {
  const Texture2D t = gradient_texture(8, 4);
  const Sampler s = make_sampler(Filter::kBilinear, Wrap::kClampToEdge);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      const Rgba<float> c = at(t, s, (x + 0.5f) / 8, (y + 0.5f) / 4);
      EXPECT_EQ(c.r, byte_value(x * 16 + 3));
      EXPECT_EQ(c.g, byte_value(y * 16 + 5));
    }
  // halfway between texels 2 and 3 in x: mean of the two
  const Rgba<float> c = at(t, s, 3.f / 8, 0.5f / 4);
  EXPECT_FLOAT_EQ(c.r, (2 * 16 + 3 + 3 * 16 + 3) / 2.f / 255.f);
}

TEST(Sampler, RepeatWrapsNegativeCoordinates) {
  const Texture2D t = gradient_texture(8, 4);
  const Sampler s = make_sampler(Filter::kNearest, Wrap::kRepeat);
  // -3.25 == 0.75 -> texel 6; -1e-7 -> last texel; 1 -> texel 0; 1.5 -> texel 4; 1e6 -> 0
  EXPECT_EQ(at(t, s, -3.25f, 0.1f).r, byte_value(6 * 16 + 3));
  EXPECT_EQ(at(t, s, -1e-7f, 0.1f).r, byte_value(7 * 16 + 3));
  EXPECT_EQ(at(t, s, 1.f, 0.1f).r, byte_value(0 * 16 + 3));
  EXPECT_EQ(at(t, s, 1.5f, 0.1f).r, byte_value(4 * 16 + 3));
  EXPECT_EQ(at(t, s, 1e6f, 0.1f).r, byte_value(0 * 16 + 3));
  EXPECT_EQ(at(t, s, 0.1f, -1e-7f).g, byte_value(3 * 16 + 5));
}

TEST(Sampler, RepeatBilinearBlendsAcrossTheSeam) {
  const Texture2D t = gradient_texture(8, 4);
  const Sampler s = make_sampler(Filter::kBilinear, Wrap::kRepeat);
  // u = 0 (and 1, and -1e-7 up to rounding) is halfway between texel 7 and texel 0
  const float mid = (7 * 16 + 3 + 0 * 16 + 3) / 2.f / 255.f;
  EXPECT_FLOAT_EQ(at(t, s, 0.f, 0.5f / 4).r, mid);
  EXPECT_FLOAT_EQ(at(t, s, 1.f, 0.5f / 4).r, mid);
  EXPECT_NEAR(at(t, s, -1e-7f, 0.5f / 4).r, mid, 1e-4f);
}

TEST(Sampler, ClampToEdgeHoldsEdgeTexels) {
  const Texture2D t = gradient_texture(8, 4);
  for (Filter f : {Filter::kNearest, Filter::kBilinear}) {
    const Sampler s = make_sampler(f, Wrap::kClampToEdge);
    EXPECT_EQ(at(t, s, -1e-7f, 0.5f / 4).r, byte_value(3)) << int(f);
    EXPECT_EQ(at(t, s, -3.25f, 0.5f / 4).r, byte_value(3));
    EXPECT_EQ(at(t, s, 1.f, 0.5f / 4).r, byte_value(7 * 16 + 3));
    EXPECT_EQ(at(t, s, 1.5f, 0.5f / 4).r, byte_value(7 * 16 + 3));
    EXPECT_EQ(at(t, s, 1e6f, 0.5f / 4).r, byte_value(7 * 16 + 3));
  }
}

TEST(Sampler, MirroredRepeatReflectsEveryOtherPeriod) {
  const Texture2D t = gradient_texture(8, 4);
  const Sampler s = make_sampler(Filter::kNearest, Wrap::kMirroredRepeat);
  // [1,2) mirrored: u = 1 + (x+0.5)/8 reads texel 7 - x; [-1,0) mirrored too
  for (int x = 0; x < 8; ++x) {
    EXPECT_EQ(at(t, s, 1.f + (x + 0.5f) / 8, 0.1f).r, byte_value((7 - x) * 16 + 3)) << x;
    EXPECT_EQ(at(t, s, -(x + 0.5f) / 8, 0.1f).r, byte_value(x * 16 + 3)) << x;
    EXPECT_EQ(at(t, s, 2.f + (x + 0.5f) / 8, 0.1f).r, byte_value(x * 16 + 3)) << x;
  }
  EXPECT_EQ(at(t, s, -1e-7f, 0.1f).r, byte_value(3));
  EXPECT_EQ(at(t, s, 1.f, 0.1f).r, byte_value(7 * 16 + 3));
  EXPECT_EQ(at(t, s, 1.5f, 0.1f).r, byte_value(3 * 16 + 3));  // 2 - 1.5 = 0.5 -> texel 4 mirrored: 7-4
  EXPECT_EQ(
      at(t, s, -3.25f, 0.1f).r,
      byte_value(6 * 16 + 3));  // -3.25 mod 2 = 0.75, an unmirrored period -> texel 6 (GL table: 7 - mirror(6 - 8))
  EXPECT_EQ(at(t, s, 1e6f, 0.1f).r, byte_value(3));
  // bilinear at the mirror edge u = 1 duplicates texel 7
  EXPECT_EQ(at(t, make_sampler(Filter::kBilinear, Wrap::kMirroredRepeat), 1.f, 0.5f / 4).r, byte_value(7 * 16 + 3));
}

TEST(Sampler, HugeAndNaNCoordinatesStayInBounds) {
  const Texture2D t = gradient_texture(8, 4);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (Filter f : {Filter::kNearest, Filter::kBilinear, Filter::kTrilinear})
    for (Wrap w : {Wrap::kRepeat, Wrap::kClampToEdge, Wrap::kMirroredRepeat})
      for (float u : {nan, inf, -inf, 1e7f, -1e7f, 1e30f, -1e30f}) {
        const Sampler s = make_sampler(f, w);
        const Rgba<float> c = sample<float>(t, s, u, u, u, u, u, u);
        EXPECT_TRUE(c.r >= 0.f && c.r <= 1.f) << int(f) << " " << int(w) << " " << u;
        EXPECT_TRUE(c.a >= 0.f && c.a <= 1.f);
        const float values[8] = {u, 0.5f, u, -u, 1e7f, nan, 0.f, 1.f};
        alignas(64) float in[lanes::kLanes];
        for (int i = 0; i < lanes::kLanes; ++i) in[i] = values[i % 8];
        const vfloat v = vfloat::load_aligned(in);
        const Rgba<vfloat> cv = sample<vfloat>(t, s, v, v, v, v, v, v);
        EXPECT_TRUE(xsimd::all(cv.r >= vfloat(0.f) && cv.r <= vfloat(1.f)));
      }
}

TEST(Sampler, LambdaFromDerivatives) {
  // a 64x64 texture on a quad at 1:1, 2:1 and 8:1 minification: lambda 0, 1, 3
  EXPECT_FLOAT_EQ(mip_lambda(64, 64, 1.f / 64, 0.f, 0.f, 1.f / 64), 0.f);
  EXPECT_FLOAT_EQ(mip_lambda(64, 64, 2.f / 64, 0.f, 0.f, 2.f / 64), 1.f);
  EXPECT_FLOAT_EQ(mip_lambda(64, 64, 8.f / 64, 0.f, 0.f, 8.f / 64), 3.f);
  // anisotropic: the longer axis wins; rotated derivatives: the length counts
  EXPECT_FLOAT_EQ(mip_lambda(64, 64, 1.f / 64, 0.f, 0.f, 4.f / 64), 2.f);
  EXPECT_FLOAT_EQ(mip_lambda(64, 32, 0.f, 2.f / 32, 2.f / 64, 0.f), 1.f);
  const float r = std::sqrt(0.5f) * 2.f / 64;
  EXPECT_NEAR(mip_lambda(64, 64, r, r, -r, r), 1.f, 1e-6f);
}

/// Straightforward bilinear reference on one level with repeat wrap (red channel).
static float bilinear_red_ref(const Texture2D& t, int level, float u, float v) {
  const int w = t.width(level), h = t.height(level);
  const double x = double(u) * w - 0.5, y = double(v) * h - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const auto T = [&](int i, int j) { return double(t.texel(level, ((i % w) + w) % w, ((j % h) + h) % h).r); };
  return float((1 - fy) * ((1 - fx) * T(x0, y0) + fx * T(x0 + 1, y0)) +
               fy * ((1 - fx) * T(x0, y0 + 1) + fx * T(x0 + 1, y0 + 1)));
}

TEST(Sampler, TrilinearPicksLevelsFromDerivatives) {
  // a 64x64 noise-like texture (every level differs); a quad at 1:1, 2:1 and 8:1
  // minification must read exactly levels 0, 1 and 3
  const int n = 64;
  std::vector<uint32_t> px(n * n);
  for (int i = 0; i < n * n; ++i) px[i] = pack_rgba8((i * 37 + (i / n) * 11) & 255, 0, 0, 255);
  const Texture2D c = Texture2D::from_rgba8(n, n, px);
  const Sampler s = make_sampler(Filter::kTrilinear, Wrap::kRepeat);
  const float u = 0.3137f, v = 0.5511f;
  const std::pair<float, int> cases[] = {{1.f, 0}, {2.f, 1}, {8.f, 3}};
  for (auto [scale, level] : cases) {
    const float got = sample<float>(c, s, u, v, scale / n, 0.f, 0.f, scale / n).r;
    EXPECT_NEAR(got, bilinear_red_ref(c, level, u, v), 1e-6f) << "scale " << scale;
    if (level > 0) {
      EXPECT_GT(std::fabs(got - bilinear_red_ref(c, level - 1, u, v)), 1e-3f);
    }
  }
  // lod beyond the chain clamps to the last level (1x1); magnification = level 0
  EXPECT_EQ(sample<float>(c, s, u, v, 1e3f, 0.f, 0.f, 1e3f).r, c.texel(c.levels() - 1, 0, 0).r);
  EXPECT_NEAR(sample<float>(c, s, u, v, 1e-3f, 0.f, 0.f, 1e-3f).r, bilinear_red_ref(c, 0, u, v), 1e-6f);
}

TEST(Sampler, TrilinearBlendsAdjacentLevels) {
  std::vector<uint32_t> chk(16 * 16);
  for (int i = 0; i < 256; ++i)
    chk[i] = ((i % 16 + i / 16) & 1) ? pack_rgba8(255, 0, 0, 255) : pack_rgba8(0, 0, 0, 255);
  const Texture2D c = Texture2D::from_rgba8(16, 16, chk);
  const Sampler s = make_sampler(Filter::kTrilinear, Wrap::kRepeat);
  const float u = 0.5f / 16, v = 0.5f / 16;  // texel centre of level 0: value 0
  const float l0 = sample_lod<float>(c, s, u, v, 0.f).r, l1 = sample_lod<float>(c, s, u, v, 1.f).r;
  EXPECT_NEAR(sample_lod<float>(c, s, u, v, 0.25f).r, l0 + 0.25f * (l1 - l0), 1e-6f);
}

TEST(Sampler, MaxLodClampsTheLevel) {
  std::vector<uint32_t> chk(16 * 16);
  for (int i = 0; i < 256; ++i)
    chk[i] = ((i % 16 + i / 16) & 1) ? pack_rgba8(255, 0, 0, 255) : pack_rgba8(0, 0, 0, 255);
  const Texture2D c = Texture2D::from_rgba8(16, 16, chk);
  Sampler s = make_sampler(Filter::kTrilinear, Wrap::kRepeat);
  s.max_lod = 0.f;
  EXPECT_EQ(sample_lod<float>(c, s, 0.5f / 16, 0.5f / 16, 3.f).r, 0.f);
}

TEST(Sampler, FloatTextureSamplesLikeRgba8) {
  const Texture2D t8 = gradient_texture(8, 8);
  std::vector<float> px(4 * 64);
  for (int i = 0; i < 64; ++i) {
    const glm::vec4 c = t8.texel(0, i % 8, i / 8);
    for (int k = 0; k < 4; ++k) px[4 * i + k] = c[k];
  }
  const Texture2D tf = Texture2D::from_rgba_float(8, 8, px);
  const Sampler s = make_sampler(Filter::kBilinear, Wrap::kRepeat);
  for (float u : {0.1f, 0.37f, 0.99f, -0.2f}) {
    EXPECT_NEAR(at(t8, s, u, 0.6f).r, at(tf, s, u, 0.6f).r, 1e-6f);
    EXPECT_NEAR(at(t8, s, u, 0.6f).b, at(tf, s, u, 0.6f).b, 1e-6f);
  }
}

TEST(Sampler, ScalarAndSimdAgreeOnRandomInputs) {
  const Texture2D t8 = gradient_texture(37, 16);  // non-power-of-two on purpose
  std::vector<float> px(4 * 37 * 16);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  for (float& p : px) p = unit(rng);
  const Texture2D tf = Texture2D::from_rgba_float(37, 16, px);
  std::uniform_real_distribution<float> coord(-3.f, 3.f), deriv(-0.3f, 0.3f);
  for (const Texture2D* t : {&t8, &tf})
    for (Filter f : {Filter::kNearest, Filter::kBilinear, Filter::kTrilinear})
      for (Wrap w : {Wrap::kRepeat, Wrap::kClampToEdge, Wrap::kMirroredRepeat}) {
        Sampler s = make_sampler(f, w);
        for (int it = 0; it < 50; ++it) {
          alignas(64) float u[lanes::kLanes], v[lanes::kLanes], d[4][lanes::kLanes], r[lanes::kLanes], a[lanes::kLanes];
          for (int i = 0; i < lanes::kLanes; ++i) {
            u[i] = coord(rng), v[i] = coord(rng);
            for (int k = 0; k < 4; ++k) d[k][i] = deriv(rng) * deriv(rng);
          }
          const auto L = [](const float* p) { return vfloat::load_aligned(p); };
          const Rgba<vfloat> cv = sample<vfloat>(*t, s, L(u), L(v), L(d[0]), L(d[1]), L(d[2]), L(d[3]));
          cv.r.store_aligned(r);
          cv.a.store_aligned(a);
          for (int i = 0; i < lanes::kLanes; ++i) {
            const Rgba<float> c = sample<float>(*t, s, u[i], v[i], d[0][i], d[1][i], d[2][i], d[3][i]);
            EXPECT_NEAR(c.r, r[i], 2e-5f) << int(f) << int(w) << " u=" << u[i] << " v=" << v[i];
            EXPECT_NEAR(c.a, a[i], 2e-5f);
          }
        }
      }
}

// ---- fast approximations (the --fast-rsqrt and --fast-log2 knobs) ----------------

// rsqrt_fast (estimate + one Newton step) against the double 1/sqrt over 60 octaves:
// relative error below 5e-7; exact in scalar instances.
TEST(FastApproximations, RsqrtRelativeError) {
  double worst = 0.0;
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> m(1.f, 2.f);
  for (int i = 0; i < 200000; i += lanes::kLanes) {
    alignas(64) float x[lanes::kLanes], y[lanes::kLanes];
    for (int l = 0; l < lanes::kLanes; ++l) x[l] = std::ldexp(m(rng), (i / lanes::kLanes) % 61 - 30);
    lanes::rsqrt_fast(vfloat::load_aligned(x)).store_aligned(y);
    for (int l = 0; l < lanes::kLanes; ++l) {
      const double ref = 1.0 / std::sqrt(double(x[l]));
      worst = std::max(worst, std::abs(y[l] - ref) / ref);
    }
  }
  std::printf("rsqrt_fast: max relative error %.3g\n", worst);
  EXPECT_LT(worst, 5e-7);
  EXPECT_EQ(lanes::rsqrt_fast(4.f), 0.5f);
  // normalize(a, true) is a unit vector to the same precision
  const auto n = lanes::normalize(lanes::Vec3<vfloat>(vfloat(3.f), vfloat(4.f), vfloat(12.f)), true);
  EXPECT_NEAR(n.x.get(0), 3.f / 13.f, 2e-7f);
  EXPECT_NEAR(n.z.get(0), 12.f / 13.f, 5e-7f);
}

// log2_fast against std::log2 from 1e-30 to 1e30: absolute error below 1.5e-4, exact
// at powers of two; scalar and SIMD instances agree; the LOD's special inputs stay
// finite or clamp as documented.
TEST(FastApproximations, Log2AbsoluteError) {
  double worst = 0.0;
  float worst_scalar_simd = 0.f;
  for (int i = 0; i < 400000; i += lanes::kLanes) {
    alignas(64) float x[lanes::kLanes], y[lanes::kLanes];
    for (int l = 0; l < lanes::kLanes; ++l) x[l] = std::pow(10.f, -30.f + 60.f * float(i + l) / 400000.f);
    lanes::log2_fast(vfloat::load_aligned(x)).store_aligned(y);
    for (int l = 0; l < lanes::kLanes; ++l) {
      if (!std::isnormal(x[l])) continue;
      worst = std::max(worst, std::abs(double(y[l]) - std::log2(double(x[l]))));
      worst_scalar_simd = std::max(worst_scalar_simd, std::abs(lanes::log2_fast(x[l]) - y[l]));
    }
  }
  std::printf("log2_fast: max absolute error %.3g, scalar vs SIMD %.3g\n", worst, double(worst_scalar_simd));
  EXPECT_LT(worst, 1.5e-4);
  EXPECT_LE(worst_scalar_simd, 1e-6f);
  for (int e = -20; e <= 20; ++e) EXPECT_EQ(lanes::log2_fast(std::ldexp(1.f, e)), float(e));
  EXPECT_EQ(lanes::log2_fast(0.f), -127.f);
  EXPECT_EQ(lanes::log2_fast(std::numeric_limits<float>::infinity()), 128.f);
  EXPECT_EQ(lanes::log2_fast(8.0), 3.0);  // double: std::log2
}

// A trilinear lookup with the fast LOD differs from the exact one by the LOD error
// times a texel difference: below 1e-4 on a texture whose neighbouring levels differ.
TEST(FastApproximations, TrilinearWithFastLodIsClose) {
  const Texture2D t = gradient_texture(64, 64);
  Sampler exact = make_sampler(Filter::kTrilinear, Wrap::kRepeat), fast = exact;
  fast.fast_log2 = true;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> uv(0.f, 1.f), d(0.f, 0.2f);
  float worst = 0.f;
  for (int i = 0; i < 20000; ++i) {
    const float u = uv(rng), v = uv(rng), a = d(rng), b = d(rng);
    const Rgba<float> p = sample(t, exact, u, v, a, 0.f, 0.f, b);
    const Rgba<float> q = sample(t, fast, u, v, a, 0.f, 0.f, b);
    worst = std::max({worst, std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b)});
  }
  std::printf("trilinear, fast LOD vs exact: max difference %.3g\n", double(worst));
  EXPECT_LT(worst, 1e-4f);
}
