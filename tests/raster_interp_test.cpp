// Accuracy of the perspective-correct interpolation (packet.h) against exact
// values: long slivers and fans of slivers with w in 0.1..1000 (a perspective
// camera's range), widths down to a hundredth of a pixel, lengths up to 8000 px.
//
// The values are read back as the pipeline produces them: a program whose varyings
// are w, a texture coordinate in [0, 1] and a signed value in [-1, 1] writes them
// into the float colour target. The exact value at a covered pixel centre comes
// from the snapped vertices the pipeline uses (raster::to_window) with integer edge
// functions and double arithmetic: perspective barycentrics
//   l_k = (S_k / w_k) / sum_j (S_j / w_j),   S_k the doubled area opposite vertex k,
// and v* = sum_k l_k v_k; the interpolated w is sum_k l_k w_k = 1 / q*, q* the
// exact interpolated 1/w. The bound asserted (packet.h, docs/accuracy.md):
//   |v - v*| <= 2^-18 sum_k l_k |v_k|,  so |w - w*| <= 2^-18 w*, and w > 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "raster/pipeline.h"
#include "raster/setup.h"
#include "raster_programs.h"

namespace {

using raster::ClearValues;
using raster::CullMode;
using raster::DrawState;
using raster::Frame;
using raster::FrameOptions;
using raster::Renderer;
using raster::RenderTarget;
using Vertex = testing_support::ClipColour::Vertex;

constexpr double kBound = 0x1p-18;  // the stated bound (64 float ulps of 1)

struct FloatImage {
  int W, H;
  std::vector<uint32_t> c8;
  std::vector<float> rgba, depth;
  FloatImage(int w, int h) : W(w), H(h), c8(size_t(w) * h), rgba(size_t(w) * h * 4), depth(size_t(w) * h) {}
  const float* at(int x, int y) const { return rgba.data() + 4 * (size_t(y) * W + x); }
};

FloatImage render(const std::vector<Vertex>& v, const std::vector<uint32_t>& idx, int W, int H, int threads,
                  FrameOptions::Shading shading) {
  static Renderer r1(1), r2(2);
  FloatImage img(W, H);
  Frame f;
  ClearValues cv;
  cv.colour[0] = cv.colour[1] = cv.colour[2] = cv.colour[3] = 0.f;
  FrameOptions fo;
  fo.shading = shading;
  f.begin(RenderTarget{W, H, img.c8.data(), img.rgba.data(), img.depth.data()}, cv, fo);
  DrawState st;
  st.cull = CullMode::kNone;
  st.depth.test = false;
  st.depth.write = false;
  f.draw(threads == 1 ? r1 : r2, testing_support::ClipColour{}, std::span(v), std::span(idx), st);
  f.render(threads == 1 ? r1 : r2);
  return img;
}

/// A vertex at window pixel (x, y) with clip w = w: varyings w, u, s.
Vertex at(double x, double y, double w, float u, float s, int W, int H) {
  const double nx = 2.0 * x / W - 1.0, ny = 1.0 - 2.0 * y / H;
  const float fw = float(w);
  return {float(nx * fw), float(ny * fw), 0.f, fw, fw, u, s};
}

/// A triangle of the input and its vertices as the pipeline snaps them.
struct Snapped {
  const Vertex* v[3];
  raster::WindowVertex wv[3];
};
Snapped snap(const Vertex* a, const Vertex* b, const Vertex* c, int W, int H) {
  Snapped s{{a, b, c}, {}};
  for (int k = 0; k < 3; ++k) {
    const float clip[4] = {s.v[k]->x, s.v[k]->y, s.v[k]->z, s.v[k]->w};
    s.wv[k] = raster::to_window(clip, W, H);
  }
  return s;
}

/// Exact perspective barycentrics of triangle t at the centre of pixel (x, y),
/// from the snapped positions; false when the centre lies outside.
bool exact_barycentrics(const Snapped& t, int x, int y, double l[3]) {
  const raster::WindowVertex* wv = t.wv;
  const int64_t px = int64_t(x) * raster::kSubPixel + raster::kSubPixel / 2;
  const int64_t py = int64_t(y) * raster::kSubPixel + raster::kSubPixel / 2;
  int64_t s[3];
  for (int k = 0; k < 3; ++k) {
    const raster::WindowVertex &a = wv[(k + 1) % 3], &b = wv[(k + 2) % 3];
    s[k] = (a.X - px) * (b.Y - py) - (b.X - px) * (a.Y - py);  // exact: |coordinates| < 2^23
  }
  const bool pos = s[0] >= 0 && s[1] >= 0 && s[2] >= 0, neg = s[0] <= 0 && s[1] <= 0 && s[2] <= 0;
  if (!(pos || neg) || (s[0] == 0 && s[1] == 0 && s[2] == 0)) return false;
  double m[3], sum = 0;
  for (int k = 0; k < 3; ++k) sum += m[k] = double(s[k]) / double(t.v[k]->w);  // S_k / w_k, one sign
  for (int k = 0; k < 3; ++k) l[k] = m[k] / sum;
  return true;
}

struct Errors {
  int64_t checked = 0, over = 0, non_positive = 0, off_10_percent = 0;
  double worst_w = 0, worst_v = 0;  // largest error / bound scale seen
  std::string where;
};

/// Checks every covered pixel of img against the exact values of the triangles of
/// (v, idx) that contain its centre (pixels inside two that do not share an edge
/// there are skipped: which one was drawn last is not this test's business).
void check(const FloatImage& img, const std::vector<Vertex>& v, const std::vector<uint32_t>& idx, Errors& e) {
  std::vector<Snapped> tris;
  for (size_t i = 0; i + 2 < idx.size(); i += 3)
    tris.push_back(snap(&v[idx[i]], &v[idx[i + 1]], &v[idx[i + 2]], img.W, img.H));
  for (int y = 0; y < img.H; ++y)
    for (int x = 0; x < img.W; ++x) {
      const float* c = img.at(x, y);
      if (c[3] != 1.f) continue;
      int found = 0;
      double want[3] = {0, 0, 0}, scale[3] = {0, 0, 0};
      bool ambiguous = false;
      for (const Snapped& tri : tris) {
        const Vertex* const* t = tri.v;
        double l[3];
        if (!exact_barycentrics(tri, x, y, l)) continue;
        const double vals[3][3] = {
            {t[0]->r, t[1]->r, t[2]->r}, {t[0]->g, t[1]->g, t[2]->g}, {t[0]->b, t[1]->b, t[2]->b}};
        double wv[3], sc[3];
        for (int ch = 0; ch < 3; ++ch) {
          wv[ch] = l[0] * vals[ch][0] + l[1] * vals[ch][1] + l[2] * vals[ch][2];
          sc[ch] = l[0] * std::abs(vals[ch][0]) + l[1] * std::abs(vals[ch][1]) + l[2] * std::abs(vals[ch][2]);
        }
        if (found > 0 && std::abs(wv[0] - want[0]) > 1e-9 * want[0]) ambiguous = true;
        for (int ch = 0; ch < 3; ++ch) want[ch] = wv[ch], scale[ch] = sc[ch];
        ++found;
      }
      ASSERT_GT(found, 0) << "pixel " << x << "," << y << " covered outside every triangle";
      if (ambiguous) continue;
      ++e.checked;
      if (!(c[0] > 0.f)) ++e.non_positive;
      if (!(std::abs(c[0] - want[0]) <= 0.1 * want[0])) ++e.off_10_percent;
      bool bad = false;
      for (int ch = 0; ch < 3; ++ch) {
        const double err = std::abs(double(c[ch]) - want[ch]) / (kBound * scale[ch]);
        if (!(err <= 1.0)) bad = true;
        double& worst = ch == 0 ? e.worst_w : e.worst_v;
        if (!(err <= worst)) {
          worst = std::isnan(err) ? INFINITY : err;
          e.where = testing::PrintToString(x) + "," + testing::PrintToString(y) + " channel " +
                    testing::PrintToString(ch) + ": got " + testing::PrintToString(c[ch]) + ", exact " +
                    testing::PrintToString(want[ch]);
        }
      }
      e.over += bad;
    }
}

void expect_within_bound(const Errors& e, int64_t min_checked) {
  // (in the XML report: the margin the code keeps)
  testing::Test::RecordProperty("pixels_checked", testing::PrintToString(e.checked));
  testing::Test::RecordProperty("worst_w_error_over_bound", testing::PrintToString(e.worst_w));
  testing::Test::RecordProperty("worst_varying_error_over_bound", testing::PrintToString(e.worst_v));
  EXPECT_GE(e.checked, min_checked);
  EXPECT_EQ(e.non_positive, 0) << "interpolated w <= 0 (of " << e.checked << ")";
  EXPECT_EQ(e.over, 0) << "pixels beyond the bound, of " << e.checked << " (w more than 10 % off: " << e.off_10_percent
                       << "); worst w error " << e.worst_w << " x bound, worst varying error " << e.worst_v
                       << " x bound (" << e.where << ")";
}

double log_uniform(std::mt19937& rng, double lo, double hi) {
  return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
}

// Slivers through a 256x96 image at random angles: the two far vertices up to
// 8000 px apart (and up to 8000 px outside the image, inside the guard band), the
// third at 0.01..4 px from their edge, anywhere along it; w of each vertex in
// 0.1..1000. Eight slivers per frame, forward and deferred shading (the same
// bytes), within the bound at every covered pixel.
TEST(RasterInterp, LongSliversWithPerspectiveWStayWithinTheBound) {
  const int W = 256, H = 96;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u01(0.0, 1.0), sgn(-1.0, 1.0);
  Errors e;
  for (int frame = 0; frame < 300; ++frame) {
    std::vector<Vertex> v;
    std::vector<uint32_t> idx;
    while (v.size() < 24) {
      const double L = log_uniform(rng, 64.0, 8000.0), ang = 6.283185307179586 * u01(rng);
      const double dx = std::cos(ang), dy = std::sin(ang);
      const double cx = W * u01(rng), cy = H * u01(rng), s = u01(rng);
      const double ax = cx - s * L * dx, ay = cy - s * L * dy, bx = ax + L * dx, by = ay + L * dy;
      const double t = u01(rng), h = log_uniform(rng, 0.01, 4.0) * (u01(rng) < 0.5 ? -1 : 1);
      const double qx = ax + t * L * dx - h * dy, qy = ay + t * L * dy + h * dx;
      // stay inside the guard band (no clipping: the exact triangle is the input's)
      const auto far = [&](double x, double y) { return std::abs(x - W / 2) > 8000 || std::abs(y - H / 2) > 8000; };
      if (far(ax, ay) || far(bx, by) || far(qx, qy)) continue;
      const double p[3][2] = {{ax, ay}, {bx, by}, {qx, qy}};
      const int first = int(u01(rng) * 3);  // which vertex comes first (the planes' origin before)
      for (int k = 0; k < 3; ++k) {
        const double* pk = p[(first + k) % 3];
        idx.push_back(uint32_t(v.size()));
        v.push_back(at(pk[0], pk[1], log_uniform(rng, 0.1, 1000.0), float(u01(rng)), float(sgn(rng)), W, H));
      }
    }
    const FloatImage fwd = render(v, idx, W, H, 2, FrameOptions::Shading::kForward);
    const FloatImage def = render(v, idx, W, H, 1, FrameOptions::Shading::kDeferred);
    ASSERT_EQ(std::memcmp(fwd.rgba.data(), def.rgba.data(), fwd.rgba.size() * sizeof(float)), 0) << "frame " << frame;
    check(fwd, v, idx, e);
  }
  expect_within_bound(e, 50000);
}

// Fans: 48 slivers around a centre inside the image, out to 500..8000 px, over
// 0.5..8 degrees in all, w of each vertex in 0.1..1000 (the centre's shared by
// all); each covered pixel against the triangle that contains it (on a shared
// edge both give the same exact value).
TEST(RasterInterp, FansOfSliversWithPerspectiveWStayWithinTheBound) {
  const int W = 256, H = 96;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u01(0.0, 1.0), sgn(-1.0, 1.0);
  Errors e;
  for (int frame = 0; frame < 200; ++frame) {
    const double cx = W * u01(rng), cy = H * u01(rng);
    const double R = log_uniform(rng, 500.0, 7900.0), span = log_uniform(rng, 0.5, 8.0) * 3.14159265 / 180;
    const double a0 = 6.283185307179586 * u01(rng);
    const int n = 48;
    std::vector<Vertex> v{at(cx, cy, log_uniform(rng, 0.1, 1000.0), float(u01(rng)), float(sgn(rng)), W, H)};
    for (int i = 0; i <= n; ++i) {
      const double a = a0 + span * i / n, r = R * (0.9 + 0.1 * u01(rng));
      v.push_back(at(cx + r * std::cos(a), cy + r * std::sin(a), log_uniform(rng, 0.1, 1000.0), float(u01(rng)),
                     float(sgn(rng)), W, H));
    }
    std::vector<uint32_t> idx;
    for (int i = 0; i < n; ++i) idx.insert(idx.end(), {0u, uint32_t(i + 1), uint32_t(i + 2)});
    const FloatImage fwd = render(v, idx, W, H, 1, FrameOptions::Shading::kForward);
    const FloatImage def = render(v, idx, W, H, 2, FrameOptions::Shading::kDeferred);
    ASSERT_EQ(std::memcmp(fwd.rgba.data(), def.rgba.data(), fwd.rgba.size() * sizeof(float)), 0) << "frame " << frame;
    check(fwd, v, idx, e);
  }
  expect_within_bound(e, 30000);
}

}  // namespace

namespace {

// The interpolation path per triangle (setup.h): a clip-space vertex at window pixel
// (x, y) with w and one varying.
std::vector<float> window_vertex(double x, double y, float w, float v, int W, int H) {
  return {float((2 * x / W - 1) * w), float((1 - 2 * y / H) * w), 0.f, w, v};
}

bool takes_exact_path(const std::vector<float> (&v)[3], int W, int H) {
  const float* p[3] = {v[0].data(), v[1].data(), v[2].data()};
  raster::TriSetup<1> t;
  EXPECT_TRUE(raster::setup_triangle<1>(p, W, H, CullMode::kNone, t));
  return t.exact;
}

}  // namespace

// Ordinary triangles, small and well shaped at w 1..100 as in the scenes, keep the
// plane path (the bytes of before); a long sliver with perspective w takes the exact one.
TEST(RasterInterp, OrdinaryTrianglesTakeThePlanePathLongSliversTheExactOne) {
  const int W = 320, H = 180;
  int exact = 0, n = 0;
  for (float w : {1.f, 3.f, 10.f, 40.f, 100.f})
    for (double x : {20.0, 150.0, 300.0}) {
      const std::vector<float> v[3] = {window_vertex(x, 40, w, 0.25f, W, H),
                                       window_vertex(x + 12.3, 44.6, w * 1.02f, 0.5f, W, H),
                                       window_vertex(x + 3.7, 55.1, w * 1.01f, 1.f, W, H)};
      exact += takes_exact_path(v, W, H), ++n;
    }
  EXPECT_EQ(exact, 0) << "of " << n;
  // a sliver across the image, 1/w from 1 to 1/100 along it
  const std::vector<float> s[3] = {window_vertex(1.3, 10.2, 1.f, 0.f, W, H),
                                   window_vertex(318.6, 12.1, 100.f, 1.f, W, H),
                                   window_vertex(318.4, 12.9, 100.f, 1.f, W, H)};
  EXPECT_TRUE(takes_exact_path(s, W, H));
}
