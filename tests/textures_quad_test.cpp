// The quad derivatives of lanes.h (GLSL's dFdxFine/dFdyFine/dFdxCoarse/dFdyCoarse over
// the packet's 2x2 quads) on known data, and dependent_derivatives' scalar and lane
// instances agreeing where the varyings are affine.
#include <gtest/gtest.h>

#include "textures/lanes.h"

using lanes::kWidth;
using lanes::vfloat;

namespace {

// Lane l of a packet is pixel (x, y) = (2 * (l / 4) + l % 2, (l / 2) % 2) (lanes.h).
int lane_x(int l) { return 2 * (l / 4) + l % 2; }
int lane_y(int l) { return (l / 2) % 2; }

template <class Fn>
vfloat per_lane(const Fn& f) {
  alignas(64) float a[kWidth];
  for (int l = 0; l < kWidth; ++l) a[l] = f(lane_x(l), lane_y(l));
  return vfloat::load_aligned(a);
}

void expect_lanes(const vfloat& got, const vfloat& want, const char* what) {
  alignas(64) float g[kWidth], w[kWidth];
  got.store_aligned(g), want.store_aligned(w);
  for (int l = 0; l < kWidth; ++l) EXPECT_EQ(g[l], w[l]) << what << ", lane " << l;
}

}  // namespace

TEST(QuadDerivatives, LinearDataGiveItsSlopesEverywhere) {
  const vfloat v = per_lane([](int x, int y) { return 3.f * float(x) - 5.f * float(y) + 1.f; });
  const vfloat three(3.f), minus_five(-5.f);
  expect_lanes(lanes::quad_dfdx_fine(v), three, "fine x");
  expect_lanes(lanes::quad_dfdx_coarse(v), three, "coarse x");
  expect_lanes(lanes::quad_dfdy_fine(v), minus_five, "fine y");
  expect_lanes(lanes::quad_dfdy_coarse(v), minus_five, "coarse y");
}

// f = x^2 + 7xy + 2y^2: the fine differences vary per row (x) and per column (y),
// the coarse ones are those of the quad's upper-left pixel in all four lanes.
TEST(QuadDerivatives, QuadraticDataGiveGlslsFineAndCoarseDifferences) {
  const auto f = [](int x, int y) { return float(x * x + 7 * x * y + 2 * y * y); };
  const vfloat v = per_lane(f);
  const auto x0 = [](int x) { return x & ~1; };  // the quad's left column; its top row is 0
  expect_lanes(lanes::quad_dfdx_fine(v), per_lane([&](int x, int y) { return f(x0(x) + 1, y) - f(x0(x), y); }),
               "fine x");
  expect_lanes(lanes::quad_dfdy_fine(v), per_lane([&](int x, int) { return f(x, 1) - f(x, 0); }), "fine y");
  expect_lanes(lanes::quad_dfdx_coarse(v), per_lane([&](int x, int) { return f(x0(x) + 1, 0) - f(x0(x), 0); }),
               "coarse x");
  expect_lanes(lanes::quad_dfdy_coarse(v), per_lane([&](int x, int) { return f(x0(x), 1) - f(x0(x), 0); }), "coarse y");
  // the two definitions differ on this data: fine x at the lower row is 7 more
  alignas(64) float fine[kWidth], coarse[kWidth];
  lanes::quad_dfdx_fine(v).store_aligned(fine), lanes::quad_dfdx_coarse(v).store_aligned(coarse);
  EXPECT_EQ(fine[2] - coarse[2], 7.f);
}

// Where the varyings are affine across the quad, the scalar instance's neighbours
// (v + dvdx, v + dvdy) are the quad's pixels, so it gives the lanes' coarse
// differences at the quad's upper-left pixel exactly, for any f.
TEST(QuadDerivatives, DependentDerivativesScalarEqualsLanesAtTheQuadsUpperLeftPixel) {
  const float v0[2] = {0.3f, -1.25f}, dx[2] = {0.125f, 0.5f}, dy[2] = {-0.25f, 0.0625f};
  const auto f = [](const auto* v) {
    using F = std::remove_cv_t<std::remove_reference_t<decltype(v[0])>>;
    return lanes::Vec2<F>{v[0] * v[0] * v[1], v[1] * v[1] + F(2.f) * v[0]};
  };
  vfloat lv[2], ldx[2], ldy[2];
  for (int i = 0; i < 2; ++i) {
    lv[i] = per_lane([&](int x, int y) { return v0[i] + float(x & 1) * dx[i] + float(y) * dy[i]; });
    ldx[i] = vfloat(dx[i]), ldy[i] = vfloat(dy[i]);
  }
  const lanes::Grad2<vfloat> g = lanes::dependent_derivatives<2>(f, lv, ldx, ldy);
  const lanes::Grad2<float> s = lanes::dependent_derivatives<2>(f, v0, dx, dy);
  alignas(64) float gx[kWidth], gy[kWidth], hx[kWidth], hy[kWidth];
  g.dx.x.store_aligned(gx), g.dx.y.store_aligned(gy), g.dy.x.store_aligned(hx), g.dy.y.store_aligned(hy);
  for (int q = 0; q < kWidth; q += 4) {  // every quad holds the same data
    EXPECT_EQ(gx[q], s.dx.x);
    EXPECT_EQ(gy[q], s.dx.y);
    EXPECT_EQ(hx[q], s.dy.x);
    EXPECT_EQ(hy[q], s.dy.y);
    EXPECT_NE(s.dx.x, 0.f);
  }
  EXPECT_EQ(s.value.x, f(v0).x);
}
