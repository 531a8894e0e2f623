// The quad derivatives of lanes/lanes.h (GLSL's dFdxFine/dFdyFine/dFdxCoarse/dFdyCoarse
// over the packet's 2x2 quads) on known data at every width (8 and 16 lanes, where
// the compiler targets them), and dependent_derivatives' scalar and lane instances
// agreeing where the varyings are affine.
#include <gtest/gtest.h>

#include "lanes/lanes.h"

namespace {

// Lane l of a packet is pixel (dx, dy) of quad l / 4, quad q at (2 (q & 1), 2 (q >> 1))
// (lanes.h, raster/framebuffer.h): 8 lanes are 4x2 pixels, 16 lanes 4x4.
int lane_x(int l) { return 2 * ((l >> 2) & 1) + (l & 1); }
int lane_y(int l) { return 2 * (l >> 3) + ((l >> 1) & 1); }

template <class V, class Fn>
V per_lane(const Fn& f) {
  alignas(64) float a[V::size];
  for (int l = 0; l < int(V::size); ++l) a[l] = f(lane_x(l), lane_y(l));
  return V::load_aligned(a);
}

template <class V>
void expect_lanes(const V& got, const V& want, const char* what) {
  alignas(64) float g[V::size], w[V::size];
  got.store_aligned(g), want.store_aligned(w);
  for (int l = 0; l < int(V::size); ++l) EXPECT_EQ(g[l], w[l]) << what << ", lane " << l;
}

template <class V>
class QuadDerivatives : public ::testing::Test {};
#if defined(__AVX512F__) && defined(__AVX512BW__)
using Widths = ::testing::Types<lanes::Float<8>, lanes::Float<16>>;
#else
using Widths = ::testing::Types<lanes::Float<8>>;
#endif
TYPED_TEST_SUITE(QuadDerivatives, Widths);

}  // namespace

TYPED_TEST(QuadDerivatives, LinearDataGiveItsSlopesEverywhere) {
  using V = TypeParam;
  const V v = per_lane<V>([](int x, int y) { return 3.f * float(x) - 5.f * float(y) + 1.f; });
  const V three(3.f), minus_five(-5.f);
  expect_lanes(lanes::quad_dfdx_fine(v), three, "fine x");
  expect_lanes(lanes::quad_dfdx_coarse(v), three, "coarse x");
  expect_lanes(lanes::quad_dfdy_fine(v), minus_five, "fine y");
  expect_lanes(lanes::quad_dfdy_coarse(v), minus_five, "coarse y");
}

// f = x^2 + 7xy + 2y^2: the fine differences vary per row (x) and per column (y),
// the coarse ones are those of the quad's upper-left pixel in all four lanes.
TYPED_TEST(QuadDerivatives, QuadraticDataGiveGlslsFineAndCoarseDifferences) {
  using V = TypeParam;
  const auto f = [](int x, int y) { return float(x * x + 7 * x * y + 2 * y * y); };
  const V v = per_lane<V>(f);
  const auto o = [](int c) { return c & ~1; };  // the quad's left column, top row
  expect_lanes(lanes::quad_dfdx_fine(v), per_lane<V>([&](int x, int y) { return f(o(x) + 1, y) - f(o(x), y); }),
               "fine x");
  expect_lanes(lanes::quad_dfdy_fine(v), per_lane<V>([&](int x, int y) { return f(x, o(y) + 1) - f(x, o(y)); }),
               "fine y");
  expect_lanes(lanes::quad_dfdx_coarse(v), per_lane<V>([&](int x, int y) { return f(o(x) + 1, o(y)) - f(o(x), o(y)); }),
               "coarse x");
  expect_lanes(lanes::quad_dfdy_coarse(v), per_lane<V>([&](int x, int y) { return f(o(x), o(y) + 1) - f(o(x), o(y)); }),
               "coarse y");
  // the two definitions differ on this data: fine x at the lower row is 7 more
  alignas(64) float fine[V::size], coarse[V::size];
  lanes::quad_dfdx_fine(v).store_aligned(fine), lanes::quad_dfdx_coarse(v).store_aligned(coarse);
  EXPECT_EQ(fine[2] - coarse[2], 7.f);
}

// Where the varyings are affine across the quad, the scalar instance's neighbours
// (v + dvdx, v + dvdy) are the quad's pixels, so it gives the lanes' coarse
// differences at the quad's upper-left pixel exactly, for any f.
TYPED_TEST(QuadDerivatives, DependentDerivativesScalarEqualsLanesAtTheQuadsUpperLeftPixel) {
  using V = TypeParam;
  const float v0[2] = {0.3f, -1.25f}, dx[2] = {0.125f, 0.5f}, dy[2] = {-0.25f, 0.0625f};
  const auto f = [](const auto* v) {
    using F = std::remove_cv_t<std::remove_reference_t<decltype(v[0])>>;
    return lanes::Vec2<F>{v[0] * v[0] * v[1], v[1] * v[1] + F(2.f) * v[0]};
  };
  V lv[2], ldx[2], ldy[2];
  for (int i = 0; i < 2; ++i) {
    lv[i] = per_lane<V>([&](int x, int y) { return v0[i] + float(x & 1) * dx[i] + float(y & 1) * dy[i]; });
    ldx[i] = V(dx[i]), ldy[i] = V(dy[i]);
  }
  const lanes::Grad2<V> g = lanes::dependent_derivatives<2>(f, lv, ldx, ldy);
  const lanes::Grad2<float> s = lanes::dependent_derivatives<2>(f, v0, dx, dy);
  alignas(64) float gx[V::size], gy[V::size], hx[V::size], hy[V::size];
  g.dx.x.store_aligned(gx), g.dx.y.store_aligned(gy), g.dy.x.store_aligned(hx), g.dy.y.store_aligned(hy);
  for (int q = 0; q < int(V::size); q += 4) {  // every quad holds the same data
    EXPECT_EQ(gx[q], s.dx.x);
    EXPECT_EQ(gy[q], s.dx.y);
    EXPECT_EQ(hx[q], s.dy.x);
    EXPECT_EQ(hy[q], s.dy.y);
    EXPECT_NE(s.dx.x, 0.f);
  }
  EXPECT_EQ(s.value.x, f(v0).x);
}
