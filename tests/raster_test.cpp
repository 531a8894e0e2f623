// Rasterizer invariants: coverage, fill rule, clipping, degenerate input,
// interpolation, depth, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <type_traits>
#include <vector>

#include "raster/pipeline.h"
#include "raster_programs.h"

namespace {

using raster::ClearValues;
using raster::CullMode;
using raster::DrawState;
using raster::Frame;
using raster::PixelMask;
using raster::Renderer;
using raster::RenderTarget;

using ClipColour = testing_support::ClipColour;

// Window pixel coordinates (x right, y down) at depth 0 -> clip space.
ClipColour::Vertex px(float x, float y, int W, int H, float z = 0.f, float r = 1.f, float g = 1.f, float b = 1.f) {
  return {2.f * x / W - 1.f, 1.f - 2.f * y / H, z, 1.f, r, g, b};
}

struct Image {
  int w, h;
  std::vector<uint32_t> rgba;
  std::vector<float> depth;
};

Image render(Renderer& r, int W, int H, const std::vector<ClipColour::Vertex>& verts, const std::vector<uint32_t>& idx,
             DrawState st = {}, raster::FrameOptions fo = {}) {
  Image img{W, H, std::vector<uint32_t>(size_t(W) * H), std::vector<float>(size_t(W) * H)};
  Frame f;
  RenderTarget t{W, H, img.rgba.data(), nullptr, img.depth.data()};
  ClearValues cv;
  cv.colour[0] = cv.colour[1] = cv.colour[2] = 0.f;
  f.begin(t, cv, fo);
  f.draw(r, ClipColour{}, std::span(verts), std::span(idx), st);
  f.render(r);
  return img;
}

// Renders each triangle alone and counts how often each pixel is covered.
std::vector<int> coverage_counts(Renderer& r, int W, int H, const std::vector<ClipColour::Vertex>& verts,
                                 const std::vector<uint32_t>& idx, CullMode cull = CullMode::kNone) {
  std::vector<int> count(size_t(W) * H, 0);
  DrawState st;
  st.cull = cull;
  st.depth.test = false;
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const std::vector<uint32_t> one{idx[t], idx[t + 1], idx[t + 2]};
    const Image img = render(r, W, H, verts, one, st);
    for (size_t i = 0; i < img.rgba.size(); ++i) count[i] += (img.rgba[i] & 0xFFFFFF) != 0;
  }
  return count;
}

TEST(Raster, FanCoversEveryInsidePixelOnce) {
  Renderer r(2);
  const int W = 96, H = 80;
  // A fan of 13 triangles around a centre, approximating a circle; vertices off the
  // pixel grid so that every case of the edge tests occurs.
  std::vector<ClipColour::Vertex> v{px(47.3f, 39.7f, W, H)};
  const int n = 13;
  for (int i = 0; i < n; ++i) {
    const float a = 6.2831853f * i / n + 0.1f;
    v.push_back(px(47.3f + 35.f * std::cos(a), 39.7f - 35.f * std::sin(a), W, H));
  }
  std::vector<uint32_t> idx;
  for (int i = 0; i < n; ++i) idx.insert(idx.end(), {0u, uint32_t(1 + i), uint32_t(1 + (i + 1) % n)});
  const auto count = coverage_counts(r, W, H, v, idx);
  int inside = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int c = count[y * W + x];
      ASSERT_LE(c, 1) << "pixel " << x << "," << y << " covered twice";
      // Inside the polygon's inscribed circle (with margin): covered exactly once.
      const float dx = x + 0.5f - 47.3f, dy = y + 0.5f - 39.7f;
      if (dx * dx + dy * dy < 33.f * 33.f) {
        ASSERT_EQ(c, 1) << "pixel " << x << "," << y;
        ++inside;
      }
      if (dx * dx + dy * dy > 35.5f * 35.5f) {
        ASSERT_EQ(c, 0) << "pixel " << x << "," << y;
      }
    }
  EXPECT_GT(inside, 3000);
}

TEST(Raster, RandomTriangulationOfSquareCoversOnce) {
  Renderer r(2);
  const int W = 128, H = 128;
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> jitter(-2.4f, 2.4f);
  const int G = 9;  // grid of (G+1)^2 points, jittered inside, the border kept straight
  const float x0 = 10.25f, s = 12.1f;
  std::vector<ClipColour::Vertex> v;
  for (int j = 0; j <= G; ++j)
    for (int i = 0; i <= G; ++i) {
      float x = x0 + i * s, y = x0 + j * s;
      if (i > 0 && i < G) x += jitter(rng);
      if (j > 0 && j < G) y += jitter(rng);
      v.push_back(px(x, y, W, H));
    }
  std::vector<uint32_t> idx;
  for (int j = 0; j < G; ++j)
    for (int i = 0; i < G; ++i) {
      const uint32_t a = j * (G + 1) + i, b = a + 1, c = a + G + 1, d = c + 1;
      if (rng() & 1) {
        idx.insert(idx.end(), {a, b, d, a, d, c});
      } else {
        idx.insert(idx.end(), {a, b, c, b, d, c});
      }
    }
  const auto count = coverage_counts(r, W, H, v, idx);
  const float lo = x0, hi = x0 + G * s;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float cx = x + 0.5f, cy = y + 0.5f;
      const bool in = cx > lo && cx < hi && cy > lo && cy < hi;
      ASSERT_EQ(count[y * W + x], in ? 1 : 0) << "pixel " << x << "," << y;
    }
}

TEST(Raster, TopLeftRuleOnSharedHorizontalAndVerticalEdges) {
  Renderer r(1);
  const int W = 32, H = 32;
  // Square 4.5..20.5 split by a horizontal edge at y = 12.5 (through pixel centres)
  // into an upper (red) and lower (green) rectangle, each as two triangles.
  std::vector<ClipColour::Vertex> v{px(4.5f, 4.5f, W, H, 0, 1, 0, 0),  px(20.5f, 4.5f, W, H, 0, 1, 0, 0),
                                    px(4.5f, 12.5f, W, H, 0, 1, 0, 0), px(20.5f, 12.5f, W, H, 0, 1, 0, 0),
                                    px(4.5f, 12.5f, W, H, 0, 0, 1, 0), px(20.5f, 12.5f, W, H, 0, 0, 1, 0),
                                    px(4.5f, 20.5f, W, H, 0, 0, 1, 0), px(20.5f, 20.5f, W, H, 0, 0, 1, 0)};
  std::vector<uint32_t> idx{0, 2, 1, 1, 2, 3, 4, 6, 5, 5, 6, 7};
  const auto count = coverage_counts(r, W, H, v, idx);
  DrawState st;
  st.cull = CullMode::kNone;
  st.depth.test = false;
  const Image img = render(r, W, H, v, idx, st);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      // Centres x+0.5 in [4.5, 20.5): the left edge is included, the right one not.
      const bool in = x >= 4 && x < 20 && y >= 4 && y < 20;
      ASSERT_EQ(count[y * W + x], in ? 1 : 0) << x << "," << y;
    }
  // The row on the shared edge (y centre 12.5) is the top edge of the lower rectangle.
  EXPECT_EQ(img.rgba[12 * W + 10] & 0xFFFFFF, 0x00FF00u);
  EXPECT_EQ(img.rgba[11 * W + 10] & 0xFFFFFF, 0x0000FFu);
  // Vertical shared edge: split the square at x = 12.5 instead.
  std::vector<ClipColour::Vertex> v2{px(4.5f, 4.5f, W, H, 0, 1, 0, 0),   px(12.5f, 4.5f, W, H, 0, 1, 0, 0),
                                     px(4.5f, 20.5f, W, H, 0, 1, 0, 0),  px(12.5f, 20.5f, W, H, 0, 1, 0, 0),
                                     px(12.5f, 4.5f, W, H, 0, 0, 1, 0),  px(20.5f, 4.5f, W, H, 0, 0, 1, 0),
                                     px(12.5f, 20.5f, W, H, 0, 0, 1, 0), px(20.5f, 20.5f, W, H, 0, 0, 1, 0)};
  const auto count2 = coverage_counts(r, W, H, v2, idx);
  EXPECT_EQ(count2, count);
  const Image img2 = render(r, W, H, v2, idx, st);
  // Column x = 12 (centre 12.5) is the left edge of the right (green) rectangle.
  EXPECT_EQ(img2.rgba[10 * W + 12] & 0xFFFFFF, 0x00FF00u);
  EXPECT_EQ(img2.rgba[10 * W + 11] & 0xFFFFFF, 0x0000FFu);
}

TEST(Raster, DegenerateTrianglesProduceNoPixels) {
  Renderer r(1);
  const int W = 32, H = 32;
  std::vector<ClipColour::Vertex> v{px(3, 3, W, H),  px(20, 20, W, H), px(11.5f, 11.5f, W, H),  // collinear
                                    px(5, 25, W, H), px(5, 25, W, H),  px(25, 5, W, H),         // repeated
                                    px(7, 7, W, H),  px(7, 7, W, H),   px(7, 7, W, H)};         // a point
  const auto count = coverage_counts(r, W, H, v, {0, 1, 2, 3, 4, 5, 6, 7, 8});
  for (int c : count) ASSERT_EQ(c, 0);
}

TEST(Raster, TinyTriangleBetweenPixelCentresProducesNoPixels) {
  Renderer r(1);
  const int W = 16, H = 16;
  std::vector<ClipColour::Vertex> v{px(5.6f, 5.6f, W, H), px(6.4f, 5.6f, W, H), px(5.6f, 6.4f, W, H)};
  const auto count = coverage_counts(r, W, H, v, {0, 1, 2});
  for (int c : count) ASSERT_EQ(c, 0);
  // The same triangle moved over a pixel centre covers exactly that pixel.
  std::vector<ClipColour::Vertex> w{px(5.2f, 5.2f, W, H), px(6.0f, 5.2f, W, H), px(5.2f, 6.0f, W, H)};
  const auto c2 = coverage_counts(r, W, H, w, {0, 1, 2});
  int n = 0;
  for (int c : c2) n += c;
  EXPECT_EQ(n, 1);
  EXPECT_EQ(c2[5 * W + 5], 1);
}

// A ground quad seen by a perspective camera; part of it is behind the camera.
// Every pixel whose ray hits the quad in front of the near plane must be covered
// (up to one pixel at the silhouette) and the interpolated varying must equal the
// ray-cast value.
void check_ground(bool behind_camera) {
  Renderer r(2);
  const int W = 80, H = 60;
  const glm::mat4 proj = glm::perspective(glm::radians(75.f), float(W) / H, 0.1f, 100.f);
  const glm::mat4 view = glm::lookAt(glm::vec3(0, 1, 0), glm::vec3(0, 0.2f, -1), glm::vec3(0, 1, 0));
  const glm::mat4 vp = proj * view;
  // Ground y = 0 from z = +zb (behind or just in front) to z = -20, x in [-5, 5];
  // the varying is the world z.
  const float zb = behind_camera ? 5.f : -0.5f;
  const glm::vec3 P[4] = {{-5, 0, zb}, {5, 0, zb}, {5, 0, -20}, {-5, 0, -20}};
  std::vector<ClipColour::Vertex> v;
  for (auto& p : P) {
    const glm::vec4 c = vp * glm::vec4(p, 1);
    v.push_back({c.x, c.y, c.z, c.w, (p.z + 20.f) / 25.f, 0.5f, 0.5f});
  }
  std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
  std::vector<float> varying(W * H);
  // Capture the varying through the float colour plane.
  std::vector<uint32_t> rgba(W * H);
  std::vector<float> rgbaf(4 * W * H);
  Frame f;
  RenderTarget t{W, H, rgba.data(), rgbaf.data(), nullptr};
  ClearValues cv;
  cv.colour[0] = -1.f;
  f.begin(t, cv);
  DrawState st;
  st.cull = CullMode::kNone;
  f.draw(r, ClipColour{}, std::span(v), std::span(idx), st);
  f.render(r);
  if (behind_camera) {
    EXPECT_GT(f.counters().clipped, 0);
  }
  const glm::mat4 inv = glm::inverse(vp);
  int mismatches = 0, checked = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float nx = 2.f * (x + 0.5f) / W - 1.f, ny = 1.f - 2.f * (y + 0.5f) / H;
      glm::vec4 a = inv * glm::vec4(nx, ny, -1, 1), b = inv * glm::vec4(nx, ny, 1, 1);
      const glm::vec3 o = glm::vec3(a) / a.w, e = glm::vec3(b) / b.w;
      const glm::vec3 d = e - o;
      bool hit = false;
      float zhit = 0.f;
      if (std::abs(d.y) > 1e-9f) {
        const float s = -o.y / d.y;
        const glm::vec3 h = o + s * d;
        hit = s >= 0.f && s <= 1.f && h.x >= -5 && h.x <= 5 && h.z <= zb && h.z >= -20;
        zhit = h.z;
      }
      const float got = rgbaf[4 * (y * W + x)];
      const bool covered = got != -1.f;
      if (covered != hit) {
        ++mismatches;
        continue;
      }
      if (hit) {
        ++checked;
        EXPECT_NEAR(got, (zhit + 20.f) / 25.f, 2e-3f) << x << "," << y;
      }
    }  // for x
  EXPECT_GT(checked, 500);
  EXPECT_LT(mismatches, W + H);  // only along the silhouette
}
TEST(Raster, TriangleCrossingNearPlaneIsClipped) { check_ground(false); }
TEST(Raster, VertexBehindCameraIsClipped) { check_ground(true); }

TEST(Raster, NonFiniteVerticesAreDroppedAndCounted) {
  Renderer r(1);
  const int W = 16, H = 16;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<ClipColour::Vertex> v{
      px(1, 1, W, H), px(15, 1, W, H), px(1, 15, W, H), {nan, 0, 0, 1, 1, 1, 1}, {INFINITY, 0, 0, 1, 1, 1, 1}};
  std::vector<uint32_t> rgba(W * H);
  Frame f;
  f.begin({W, H, rgba.data(), nullptr, nullptr}, {});
  DrawState st;
  st.cull = CullMode::kNone;
  std::vector<uint32_t> idx{0, 1, 3, 0, 4, 2, 0, 1, 2, 0, 1, 99};
  f.draw(r, ClipColour{}, std::span(v), std::span(idx), st);
  f.render(r);
  EXPECT_EQ(f.counters().non_finite, 3);
  EXPECT_EQ(f.counters().rasterized, 1);
}

TEST(Raster, DepthTestIsLessOrEqualAndNearerWins) {
  Renderer r(1);
  const int W = 16, H = 16;
  std::vector<ClipColour::Vertex> v{
      px(0, 0, W, H, 0.5f, 1, 0, 0), px(16, 0, W, H, 0.5f, 1, 0, 0), px(0, 16, W, H, 0.5f, 1, 0, 0),
      px(0, 0, W, H, 0.5f, 0, 1, 0), px(16, 0, W, H, 0.5f, 0, 1, 0), px(0, 16, W, H, 0.5f, 0, 1, 0),
      px(0, 0, W, H, 0.6f, 0, 0, 1), px(16, 0, W, H, 0.6f, 0, 0, 1), px(0, 16, W, H, 0.6f, 0, 0, 1)};
  DrawState st;
  st.cull = CullMode::kNone;
  // Equal depth: the later draw wins (LEQUAL); farther (blue) loses.
  const Image img = render(r, W, H, v, {0, 1, 2, 3, 4, 5, 6, 7, 8}, st);
  EXPECT_EQ(img.rgba[2 * W + 2] & 0xFFFFFF, 0x00FF00u);
  EXPECT_NEAR(img.depth[2 * W + 2], 0.75f, 1e-6f);
  EXPECT_EQ(img.rgba[15 * W + 15] & 0xFFFFFF, 0u);
}

TEST(Raster, OutputIsIdenticalForAnyThreadCount) {
  const int W = 300, H = 200;
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> u(-1.3f, 1.3f), c(0.f, 1.f), w(0.2f, 3.f);
  std::vector<ClipColour::Vertex> v;
  for (int i = 0; i < 3000; ++i) {
    const float ww = w(rng);
    v.push_back({u(rng) * ww, u(rng) * ww, u(rng) * ww * 0.9f, ww, c(rng), c(rng), c(rng)});
  }
  std::vector<uint32_t> idx;
  for (uint32_t i = 0; i < 3000; ++i) idx.push_back(i);
  std::vector<Image> out;
  for (int threads : {1, 2, 3, 8}) {
    Renderer r(threads);
    out.push_back(render(r, W, H, v, idx));
  }
  for (size_t i = 1; i < out.size(); ++i) {
    EXPECT_EQ(out[i].rgba, out[0].rgba);
    EXPECT_EQ(std::memcmp(out[i].depth.data(), out[0].depth.data(), out[0].depth.size() * 4), 0);
  }
}

// Deferred shading (the default) must give the image of forward shading, byte for
// byte: same visible triangle per pixel, same arithmetic per lane.
TEST(Raster, DeferredShadingMatchesForwardByteForByte) {
  const int W = 257, H = 190;
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> u(-1.2f, 1.2f), c(0.f, 1.f), w(0.3f, 2.f);
  std::vector<ClipColour::Vertex> v;
  for (int i = 0; i < 6000; ++i) {
    const float ww = w(rng);
    // Small triangles (a few pixels) around random centres, and some large ones.
    const float s = (i / 3) % 10 == 0 ? 1.f : 0.03f;
    static float cx, cy;
    if (i % 3 == 0) cx = u(rng), cy = u(rng);
    v.push_back({(cx + s * u(rng)) * ww, (cy + s * u(rng)) * ww, u(rng) * ww * 0.8f, ww, c(rng), c(rng), c(rng)});
  }
  std::vector<uint32_t> idx(v.size());
  for (uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
  Renderer r(2);
  raster::FrameOptions fwd, def;
  fwd.shading = raster::FrameOptions::Shading::kForward;
  def.shading = raster::FrameOptions::Shading::kDeferred;
  for (bool test : {true, false}) {
    DrawState st;
    st.cull = CullMode::kNone;
    st.depth.test = test;
    const Image a = render(r, W, H, v, idx, st, fwd);
    const Image b = render(r, W, H, v, idx, st, def);
    EXPECT_EQ(a.rgba, b.rgba) << "depth test " << test;
    EXPECT_EQ(std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * 4), 0);
  }
}

// A closed box seen from inside: only its back faces are visible, so culling front
// faces must leave every pixel covered (the skybox of the env scene), including
// where big triangles cross the near plane and the guard band.
TEST(Raster, BoxSeenFromInsideWithFrontFacesCulledCoversEveryPixel) {
  const int W = 320, H = 180;
  const glm::mat4 proj = glm::perspective(glm::radians(75.f), float(W) / H, 0.1f, 1000.f);
  const glm::mat4 view = glm::lookAt(glm::vec3(-10, 20, 30), glm::vec3(0), glm::vec3(0, 1, 0));
  // Box of side 1000 with counter-clockwise faces seen from outside.
  const glm::vec3 c[8] = {{-500, -500, -500}, {500, -500, -500}, {500, 500, -500}, {-500, 500, -500},
                          {-500, -500, 500},  {500, -500, 500},  {500, 500, 500},  {-500, 500, 500}};
  const uint32_t quads[6][4] = {{1, 2, 6, 5}, {0, 4, 7, 3}, {3, 7, 6, 2}, {0, 1, 5, 4}, {4, 5, 6, 7}, {0, 3, 2, 1}};
  std::vector<ClipColour::Vertex> v;
  for (const auto& p : c) {
    const glm::vec4 q = proj * view * glm::vec4(p, 1.f);
    v.push_back({q.x, q.y, q.z, q.w, 1, 1, 1});
  }
  std::vector<uint32_t> idx;
  for (const auto& q : quads) idx.insert(idx.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  Renderer r(2);
  for (CullMode cull : {CullMode::kFront, CullMode::kNone}) {
    DrawState st;
    st.cull = cull;
    const Image img = render(r, W, H, v, idx, st);
    int uncovered = 0;
    for (uint32_t p : img.rgba) uncovered += (p & 0xFFFFFF) == 0;
    EXPECT_EQ(uncovered, 0) << "cull " << int(cull);
  }
  // Culling back faces instead leaves nothing.
  DrawState st;
  st.cull = CullMode::kBack;
  const Image img = render(r, W, H, v, idx, st);
  int covered = 0;
  for (uint32_t p : img.rgba) covered += (p & 0xFFFFFF) != 0;
  EXPECT_EQ(covered, 0);
}

struct LineColour {
  using Vertex = ClipColour::Vertex;
  static constexpr int kVaryings = 3;
  static constexpr int kDerivatives = 0;
  void vertex(const Vertex& in, float clip[4], float* v) const { ClipColour{}.vertex(in, clip, v); }
  template <class F>
  ClipColour::Out<F> fragment(const F* v, const F*, const F*) const {
    return {v[0], v[1], v[2], F(1.f)};
  }
};

TEST(Raster, LinesAreOnePixelWideAndDepthTested) {
  Renderer r(1);
  const int W = 40, H = 20;
  std::vector<uint32_t> rgba(W * H);
  Frame f;
  f.begin({W, H, rgba.data(), nullptr, nullptr}, {});
  // A triangle in front over the right half, then a horizontal line behind it.
  std::vector<ClipColour::Vertex> tri{px(20, -10, W, H, -0.5f, 0, 0, 1), px(60, 10, W, H, -0.5f, 0, 0, 1),
                                      px(20, 30, W, H, -0.5f, 0, 0, 1)};
  std::vector<uint32_t> ti{0, 1, 2};
  DrawState st;
  st.cull = CullMode::kNone;
  f.draw(r, ClipColour{}, std::span(tri), std::span(ti), st);
  std::vector<ClipColour::Vertex> line{px(2.f, 10.3f, W, H, 0.f, 1, 0, 0), px(38.f, 10.3f, W, H, 0.f, 1, 0, 0)};
  std::vector<uint32_t> li{0, 1};
  f.draw_lines(r, LineColour{}, std::span(line), std::span(li), st);
  f.render(r);
  int red = 0;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      if ((rgba[y * W + x] & 0xFFFFFF) == 0xFFu) {
        ++red;
        EXPECT_EQ(y, 10);
        EXPECT_LT(x, 20);
      }
    }
  }
  EXPECT_EQ(red, 18);  // centres 2.5 .. 19.5; the rest is hidden by the triangle
}

// A program that takes quad derivatives (kQuadDerivatives): red = the coarse dFdy of
// v^2 for v = the window row y + 1/2 (interpolated), i.e. (t + 1.5)^2 - (t + 0.5)^2 =
// 2 t + 2 for the quad's top row t, in units of 1/255: it shows which rows form quads.
struct QuadRowProbe {
  using Vertex = ClipColour::Vertex;
  static constexpr int kVaryings = 3;
  static constexpr int kDerivatives = 0;
  static constexpr bool kQuadDerivatives = true;
  void vertex(const Vertex& in, float clip[4], float* v) const { ClipColour{}.vertex(in, clip, v); }
  template <class F>
  ClipColour::Out<F> fragment(const F* v, const F*, const F*, float) const {
    if constexpr (std::is_floating_point_v<F>) {
      return {F(0), F(0), F(0), F(1)};
    } else {
      // lane 4 q + 2 dy + dx is pixel (dx, dy) of quad q (program.h)
      alignas(64) float a[F::size], d[F::size];
      (v[0] * v[0]).store_aligned(a);
      for (size_t l = 0; l < F::size; ++l) d[l] = a[l / 4 * 4 + 2] - a[l / 4 * 4];
      return {F::load_aligned(d) * F(1.f / 255.f), F(0), F(0), F(1)};
    }
  }
};

// GL pairs rows into quads from the window's bottom row (window y 0-1, 2-3, ...): at an
// even height the image rows 0-1, 2-3, ...; at an odd height 1-2, 3-4, ... with row 0
// paired with the row above the image (Frame::row_offset), forward and deferred alike.
TEST(Raster, QuadsPairRowsFromTheWindowsBottomRow) {
  Renderer r(2);
  for (const int H : {40, 41, 91}) {
    for (const auto shading : {raster::FrameOptions::Shading::kForward, raster::FrameOptions::Shading::kDeferred}) {
      const int W = 16;
      // a full-screen quad whose red varying is the window row coordinate
      const std::vector<ClipColour::Vertex> v{px(0, 0, W, H, 0, 0), px(W, 0, W, H, 0, 0), px(W, H, W, H, 0, float(H)),
                                              px(0, H, W, H, 0, float(H))};
      const std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
      std::vector<uint32_t> rgba(size_t(W) * H);
      Frame f;
      raster::FrameOptions fo;
      fo.shading = shading;
      f.begin({W, H, rgba.data(), nullptr, nullptr}, {}, fo);
      EXPECT_EQ(f.row_offset(), H & 1);
      DrawState st;
      st.cull = CullMode::kNone;
      f.draw(r, QuadRowProbe{}, std::span(v), std::span(idx), st);
      f.render(r);
      for (int y = 0; y < H; ++y) {
        const int top = (H & 1) ? y - ((y + 1) & 1) : y - (y & 1);  // the quad's top row
        for (int x = 0; x < W; ++x)
          ASSERT_EQ(int(rgba[size_t(y) * W + x] & 0xFFu), 2 * top + 2) << "H " << H << " y " << y << " x " << x;
      }
    }
  }
}

// A line exactly between two rows or columns (a tie GL leaves to the implementation)
// takes the lower GL window coordinate, as Mesa does: the left column; the larger image
// row where rows run downwards, the smaller where they run upwards (FrameOptions::
// rows_up, the cube faces). Ties off the boundary are not ties: 10.01 stays in row 10.
TEST(Raster, LineTiesGoToTheLowerWindowCoordinate) {
  Renderer r(1);
  const int W = 40, H = 20;
  // the rows (columns) a line from (ax, ay) to (bx, by) lights
  const auto lit = [&](float ax, float ay, float bx, float by, bool rows_up, bool columns) {
    std::vector<uint32_t> rgba(W * H);
    Frame f;
    raster::FrameOptions fo;
    fo.rows_up = rows_up;
    f.begin({W, H, rgba.data(), nullptr, nullptr}, {}, fo);
    std::vector<ClipColour::Vertex> line{px(ax, ay, W, H, 0.f, 1, 0, 0), px(bx, by, W, H, 0.f, 1, 0, 0)};
    std::vector<uint32_t> li{0, 1};
    f.draw_lines(r, LineColour{}, std::span(line), std::span(li), DrawState{});
    f.render(r);
    std::vector<int> out;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if ((rgba[y * W + x] & 0xFFFFFF) == 0xFFu) {
          const int k = columns ? x : y;
          if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
        }
    return out;
  };
  using V = std::vector<int>;
  EXPECT_EQ(lit(2.f, 10.f, 38.f, 10.f, false, false), V{10});  // rows down: the larger image row
  EXPECT_EQ(lit(2.f, 10.f, 38.f, 10.f, true, false), V{9});    // rows up: the smaller
  EXPECT_EQ(lit(2.f, 10.01f, 38.f, 10.01f, true, false), V{10});
  EXPECT_EQ(lit(20.f, 2.f, 20.f, 18.f, false, true), V{19});  // columns: the left, either way
  EXPECT_EQ(lit(20.f, 2.f, 20.f, 18.f, true, true), V{19});
  // the reference path (the scalar loop) breaks ties alike
  std::vector<uint32_t> a(W * H), b(W * H);
  for (int k = 0; k < 2; ++k) {
    Frame f;
    raster::FrameOptions fo;
    fo.rows_up = true;
    fo.reference = k == 1;
    f.begin({W, H, (k ? b : a).data(), nullptr, nullptr}, {}, fo);
    std::vector<ClipColour::Vertex> line{px(2.f, 10.f, W, H, 0.f, 1, 0, 0), px(38.f, 10.f, W, H, 0.f, 1, 0, 0)};
    std::vector<uint32_t> li{0, 1};
    f.draw_lines(r, LineColour{}, std::span(line), std::span(li), DrawState{});
    f.render(r);
  }
  EXPECT_EQ(a, b);
}

// DrawState::smooth_lines: each step covers the two pixels nearest the minor
// coordinate m with weights 1 - |m - centre|, blended over what is there:
// dst + w (src - dst) in every channel. Red lines over a blue-grey clear colour in a
// 128x96 image: a row and a column crossing the tile boundaries at 64 (each step's
// two pixels in different tiles), and at a sample footprint f = 1/2 (FrameOptions::
// derivative_scale) the weights |[m - 1/2, m + 1/2] n [c - 1/4, c + 1/4]| / (1/2).
TEST(Raster, SmoothLinesBlendEachStepByCoverageOfThePixelCentres) {
  Renderer r(2);
  const int W = 128, H = 96;
  // a row at 64.25 (x-major), a column at 63.75 (y-major), a row through pixel
  // centres at 17.5, a row at 6.125 (all exact in the 8 sub-pixel bits)
  std::vector<ClipColour::Vertex> line{px(2.f, 64.25f, W, H, 0.f, 1, 0, 0),  px(50.f, 64.25f, W, H, 0.f, 1, 0, 0),
                                       px(63.75f, 70.f, W, H, 0.f, 1, 0, 0), px(63.75f, 90.f, W, H, 0.f, 1, 0, 0),
                                       px(2.f, 17.5f, W, H, 0.f, 1, 0, 0),   px(28.f, 17.5f, W, H, 0.f, 1, 0, 0),
                                       px(70.f, 6.125f, W, H, 0.f, 1, 0, 0), px(100.f, 6.125f, W, H, 0.f, 1, 0, 0)};
  std::vector<uint32_t> li{0, 1, 2, 3, 4, 5, 6, 7};
  raster::ClearValues cv;
  cv.colour[0] = 0.2f, cv.colour[1] = 0.4f, cv.colour[2] = 0.6f, cv.colour[3] = 1.f;
  for (float f : {1.f, 0.5f}) {
    for (bool float_target : {false, true}) {
      std::vector<uint32_t> rgba(W * H);
      std::vector<float> rgbaf(size_t(W) * H * 4);
      raster::FrameOptions fo;
      fo.derivative_scale = f;
      Frame fr;
      fr.begin({W, H, rgba.data(), float_target ? rgbaf.data() : nullptr, nullptr}, cv, fo);
      DrawState st;
      st.smooth_lines = true;
      fr.draw_lines(r, LineColour{}, std::span(line), std::span(li), st);
      fr.render(r);
      const auto chan = [&](int x, int y, int c) {
        return float_target ? rgbaf[4 * size_t(y * W + x) + c] : float((rgba[y * W + x] >> (8 * c)) & 0xFF) / 255.f;
      };
      const float tol = float_target ? 1e-6f : 0.5f / 255.f + 1e-6f;
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          float w = 0.f;                                                 // coverage of the red lines
          if (x >= 2 && x < 50 && y == 63) w = f == 1.f ? 0.25f : 0.f;   // centre 63.5: 0.75 away
          if (x >= 2 && x < 50 && y == 64) w = f == 1.f ? 0.75f : 1.f;   // centre 64.5: 0.25 away
          if (y >= 70 && y < 90 && x == 63) w = f == 1.f ? 0.75f : 1.f;  // centre 63.5: 0.25 away
          if (y >= 70 && y < 90 && x == 64) w = f == 1.f ? 0.25f : 0.f;
          if (x >= 2 && x < 28 && y == 17) w = 1.f;
          if (x >= 70 && x < 100 && y == 5) w = f == 1.f ? 0.375f : 0.25f;  // centre 5.5: 0.625 away
          if (x >= 70 && x < 100 && y == 6) w = f == 1.f ? 0.625f : 0.75f;  // centre 6.5: 0.375 away
          const float want[4] = {0.2f + w * 0.8f, 0.4f * (1.f - w), 0.6f * (1.f - w), 1.f};
          for (int c = 0; c < 4; ++c)
            ASSERT_NEAR(chan(x, y, c), want[c], tol)
                << x << "," << y << " channel " << c << " f " << f << (float_target ? " float" : " rgba8");
        }
    }
  }
}

// Smooth lines are depth-tested per pixel and write depth only where the aliased
// line would (the pixel holding the line's centre): a line at y = 10.3 behind a
// triangle that hides row 9 (not row 10) of its right half.
TEST(Raster, SmoothLinesAreDepthTestedAndWriteTheAliasedPixelsDepth) {
  Renderer r(1);
  const int W = 40, H = 20;
  std::vector<uint32_t> rgba(W * H);
  std::vector<float> depth(W * H);
  Frame f;
  f.begin({W, H, rgba.data(), nullptr, depth.data()}, {});
  std::vector<ClipColour::Vertex> quad{px(20, 0, W, H, -0.5f, 0, 0, 1), px(40, 0, W, H, -0.5f, 0, 0, 1),
                                       px(40, 9.875f, W, H, -0.5f, 0, 0, 1), px(20, 9.875f, W, H, -0.5f, 0, 0, 1)};
  std::vector<uint32_t> qi{0, 1, 2, 0, 2, 3};
  DrawState st;
  st.cull = CullMode::kNone;
  f.draw(r, ClipColour{}, std::span(quad), std::span(qi), st);
  std::vector<ClipColour::Vertex> line{px(2.f, 10.3f, W, H, 0.f, 1, 0, 0), px(38.f, 10.3f, W, H, 0.f, 1, 0, 0)};
  std::vector<uint32_t> li{0, 1};
  st.smooth_lines = true;
  f.draw_lines(r, LineColour{}, std::span(line), std::span(li), st);
  f.render(r);
  const float clear_depth = 1.f;
  for (int x = 2; x < 38; ++x) {
    const uint32_t p9 = rgba[9 * W + x], p10 = rgba[10 * W + x];
    if (x >= 20)
      EXPECT_EQ(p9 & 0xFFFFFFu, 0xFF0000u) << x;  // hidden: the triangle's blue
    else
      EXPECT_EQ(p9 & 0xFFu, 51u) << x;        // centre 9.5: 0.8 away (10.3 snaps to 10.30078), 0.2 * 255
    EXPECT_EQ(p10 & 0xFFu, 204u) << x;        // centre 10.5: 0.2 away, visible everywhere
    EXPECT_EQ(depth[10 * W + x], 0.5f) << x;  // the aliased pixel: the line's depth
    EXPECT_EQ(depth[9 * W + x], x >= 20 ? 0.25f : clear_depth) << x;  // the triangle's, or the clear
  }
}

TEST(Raster, WritesNothingOutsideTheImage) {
  Renderer r(2);
  const int W = 70, H = 33;  // not multiples of the tile size
  std::vector<uint32_t> rgba(W * H + 64, 0xDEADBEEFu);
  std::vector<float> depth(W * H + 64, -7.f);
  Frame f;
  f.begin({W, H, rgba.data(), nullptr, depth.data()}, {});
  std::vector<ClipColour::Vertex> v{px(-50, -50, W, H), px(200, -50, W, H), px(-50, 200, W, H)};
  std::vector<uint32_t> idx{0, 1, 2};
  DrawState st;
  st.cull = CullMode::kNone;
  f.draw(r, ClipColour{}, std::span(v), std::span(idx), st);
  f.render(r);
  for (int i = W * H; i < W * H + 64; ++i) {
    ASSERT_EQ(rgba[i], 0xDEADBEEFu);
    ASSERT_EQ(depth[i], -7.f);
  }
  for (int i = 0; i < W * H; ++i) ASSERT_EQ(rgba[i], 0xFFFFFFFFu);
}

// FrameOptions::background: the tiles start from a background image, so a triangle
// drawn over it leaves the background everywhere else (in the tiles it touches and in
// the ones it does not, edge tiles included), writes the clear depth where it is not,
// and is the same triangle as over a cleared frame. The background may be the
// target's own colours or another image (rows of another stride). Frames with float
// colour cannot have one.
TEST(Raster, BackgroundShowsWhereNothingIsDrawn) {
  Renderer r(2);
  // several tiles; partial edge tiles of 22 columns and 7 rows (an odd row: a packet
  // with one row) that the triangle reaches, so that loads of partial packets happen
  const int W = 150, H = 71;
  const auto pattern = [](int x, int y) { return 0xFF000000u | uint32_t(x * 7 + y * 131) * 2654435761u >> 8; };
  const std::vector<ClipColour::Vertex> v{px(10, 5, W, H, 0.5f), px(149, 60, W, H, 0.5f), px(30, 71, W, H, 0.5f)};
  const std::vector<uint32_t> idx{0, 1, 2};
  DrawState st;
  st.cull = CullMode::kNone;
  ClearValues cv;
  cv.colour[0] = cv.colour[1] = cv.colour[2] = 0.f;
  const Image cleared = render(r, W, H, v, idx, st);
  for (const bool own : {true, false}) {
    const int bs = own ? W : W + 5;
    std::vector<uint32_t> back(size_t(bs) * H), rgba(size_t(W) * H, 0x12345678u);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) back[size_t(y) * bs + x] = pattern(x, y);
    if (own) rgba = back;
    std::vector<float> depth(size_t(W) * H, -7.f);
    Frame f;
    raster::FrameOptions fo;
    fo.background = own ? rgba.data() : back.data();
    fo.background_stride = own ? 0 : bs;
    f.begin({W, H, rgba.data(), nullptr, depth.data()}, cv, fo);
    f.draw(r, ClipColour{}, std::span(v), std::span(idx), st);
    f.render(r);
    int drawn = 0, kept = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const size_t i = size_t(y) * W + x;
        if (cleared.depth[i] < 1.f) {
          ASSERT_EQ(rgba[i], cleared.rgba[i]) << x << ", " << y << (own ? " own" : " other");
          ++drawn;
        } else {
          ASSERT_EQ(rgba[i], pattern(x, y)) << x << ", " << y << (own ? " own" : " other");
          ++kept;
        }
        ASSERT_EQ(depth[i], cleared.depth[i]) << x << ", " << y;
      }
    EXPECT_GT(drawn, 1000);
    EXPECT_GT(kept, 5000);
  }
  // refused where the colours are not 8-bit only, and for sample offsets
  std::vector<uint32_t> rgba(size_t(W) * H);
  std::vector<float> rgbaf(size_t(4) * W * H), depth(size_t(W) * H);
  raster::FrameOptions fo;
  fo.background = rgba.data();
  Frame f;
  EXPECT_THROW(f.begin({W, H, rgba.data(), rgbaf.data(), nullptr}, cv, fo), std::invalid_argument);
  EXPECT_THROW(f.begin({W, H, nullptr, nullptr, depth.data()}, cv, fo), std::invalid_argument);
  fo.float_colour = true;
  EXPECT_THROW(f.begin({W, H, rgba.data(), nullptr, nullptr}, cv, fo), std::invalid_argument);
  fo.float_colour = false;
  fo.sample_offsets = true;
  EXPECT_THROW(f.begin({W, H, rgba.data(), nullptr, nullptr}, cv, fo), std::invalid_argument);
  fo.sample_offsets = false;
  fo.background_stride = W + 1;  // the target's own colours read with another stride
  EXPECT_THROW(f.begin({W, H, rgba.data(), nullptr, nullptr}, cv, fo), std::invalid_argument);
}

// Frame::render_samples: each pixel the sum of the samples' float colours in sample
// order times 1 / count (covered pixels and the clear colour of empty tiles alike),
// the bytes from it, the depth of the first sample; and the same over batches that
// carry their sums (SampleSums).
TEST(Raster, RenderSamplesAveragesTheSamplesInOrder) {
  Renderer r(2);
  const int W = 150, H = 70;                   // several tiles, some of them empty
  const float shade[3] = {0.25f, 0.7f, 0.1f};  // the triangle's red in each sample
  std::vector<std::vector<ClipColour::Vertex>> v;
  for (int k = 0; k < 3; ++k)  // sample k moves the triangle by k pixels and to depth k / 4
    v.push_back({px(10.f + k, 10, W, H, 0.25f * k, shade[k], 0.5f, 1.f),
                 px(60.f + k, 10, W, H, 0.25f * k, shade[k], 0.5f, 1.f),
                 px(10.f + k, 60, W, H, 0.25f * k, shade[k], 0.5f, 1.f)});
  const std::vector<uint32_t> idx{0, 1, 2};
  ClearValues cv;
  cv.colour[0] = 0.125f, cv.colour[1] = cv.colour[2] = 0.f;
  raster::FrameOptions fo;
  fo.float_colour = true;  // no rgba32f in the first target below
  DrawState st;
  st.cull = CullMode::kNone;
  // each sample alone, into its own float target
  std::vector<std::vector<float>> alone(3, std::vector<float>(size_t(W) * H * 4));
  std::vector<float> depth0(size_t(W) * H);
  for (int k = 0; k < 3; ++k) {
    Frame f;
    f.begin({W, H, nullptr, alone[size_t(k)].data(), k == 0 ? depth0.data() : nullptr}, cv);
    f.draw(r, ClipColour{}, std::span(v[size_t(k)]), std::span(idx), st);
    f.render(r);
  }
  for (int batches : {1, 2}) {  // one call of 3, or calls of 2 and 1
    std::vector<uint32_t> rgba8(size_t(W) * H);
    std::vector<float> rgbaf(size_t(W) * H * 4), depth(size_t(W) * H), sums(size_t(W) * H * 4);
    Frame frames[3];
    for (int k = 0; k < 3; ++k) {
      // only the last call writes the colours: its target is the one that counts
      frames[k].begin({W, H, rgba8.data(), batches == 1 ? nullptr : rgbaf.data(), depth.data()}, cv, fo);
      frames[k].draw(r, ClipColour{}, std::span(v[size_t(k)]), std::span(idx), st);
    }
    Frame* all[3] = {&frames[0], &frames[1], &frames[2]};
    if (batches == 1) {
      Frame::render_samples(r, all);
    } else {
      raster::SampleSums s{sums.data(), false, false, 3};
      Frame::render_samples(r, std::span(all, 2), s);
      s.add = true, s.resolve = true;
      Frame::render_samples(r, std::span(all + 2, 1), s);
    }
    for (size_t p = 0; p < size_t(W) * H; ++p) {
      float c[4];
      for (int k = 0; k < 4; ++k)
        c[k] = (alone[0][4 * p + k] + alone[1][4 * p + k] + alone[2][4 * p + k]) * (1.f / 3.f);
      ASSERT_EQ(rgba8[p], raster::pack_rgba8(c)) << p << " batches " << batches;
      if (batches == 2) {
        for (int k = 0; k < 4; ++k) ASSERT_EQ(rgbaf[4 * p + k], c[k]) << p;
      }
      ASSERT_EQ(depth[p], depth0[p]) << p;
    }
    const auto red = [&](int x, int y) { return rgba8[size_t(y) * W + x] & 0xFF; };
    EXPECT_EQ(red(20, 20), uint32_t(raster::to_unorm8((0.25f + 0.7f + 0.1f) * (1.f / 3.f))));  // in all three
    EXPECT_EQ(red(140, 60), uint32_t(raster::to_unorm8(0.125f)));                              // an empty tile
  }
  // a sample shading 8-bit colours cannot be averaged
  std::vector<uint32_t> rgba8(size_t(W) * H);
  Frame f;
  f.begin({W, H, rgba8.data(), nullptr, nullptr}, cv);
  Frame* one[1] = {&f};
  EXPECT_THROW(Frame::render_samples(r, one), std::invalid_argument);
}

TEST(Raster, ColourConversionRoundsHalfUpAndClamps) {
  EXPECT_EQ(raster::to_unorm8(0.3f), 77);  // 76.5 rounds up here (GL drivers: 76)
  EXPECT_EQ(raster::to_unorm8(0.f), 0);
  EXPECT_EQ(raster::to_unorm8(1.f), 255);
  EXPECT_EQ(raster::to_unorm8(-3.f), 0);
  EXPECT_EQ(raster::to_unorm8(7.f), 255);
  EXPECT_EQ(raster::to_unorm8(std::nanf("")), 0);
  const float values[8] = {0.3f, 0.f, 1.f, -3.f, 7.f, std::nanf(""), 0.5f, 0.2f};
  alignas(64) float in[lanes::kLanes];
  for (int i = 0; i < lanes::kLanes; ++i) in[i] = values[i % 8];
  alignas(64) int32_t out[lanes::kLanes];
  raster::to_unorm8(lanes::vfloat::load_aligned(in)).store_aligned(out);
  for (int i = 0; i < lanes::kLanes; ++i) EXPECT_EQ(out[i], raster::to_unorm8(in[i])) << i;
}

}  // namespace

namespace offsets {

using raster::FrameOptions;

// Flat-coloured triangles (large and small, over several tiles, overlapping at
// different depths) and an aliased and a smooth line, moved by (dx, dy) pixels; all
// coordinates multiples of 1/256 pixel in a 256 x 128 image, so that clip space and
// back are exact.
struct Scene {
  std::vector<ClipColour::Vertex> tris, lines;
  std::vector<uint32_t> ti, li;
  Scene(float dx, float dy) {
    const int W = 256, H = 128;
    const auto tri = [&](float x0, float y0, float x1, float y1, float x2, float y2, float z, float r, float g) {
      const uint32_t b = uint32_t(tris.size());
      for (auto [x, y] : {std::pair{x0, y0}, std::pair{x1, y1}, std::pair{x2, y2}})
        tris.push_back(px(x + dx, y + dy, W, H, z, r, g, 0.5f));
      ti.insert(ti.end(), {b, b + 1, b + 2});
    };
    tri(10.25f, 5.5f, 200.75f, 30.125f, 40.5f, 120.25f, 0.5f, 1.f, 0.f);
    tri(100.f, 10.f, 250.5f, 100.75f, 90.25f, 110.5f, 0.25f, 0.f, 1.f);
    // straight edges 3/4 into a pixel on the last column / row of a tile: moved
    // samples find pixels (in the tile before) that no pixel centre does
    tri(63.75f, 10.f, 63.75f, 50.f, 90.f, 30.f, -0.75f, 0.75f, 0.75f);
    tri(150.f, 63.75f, 190.f, 63.75f, 170.f, 90.f, -0.75f, 0.75f, 0.25f);
    // and 1/4 into the first column / row of a tile: samples moved back reach them
    tri(100.f, 20.f, 128.25f, 5.f, 128.25f, 50.f, -0.75f, 0.5f, 0.5f);
    tri(200.f, 40.f, 240.f, 64.25f, 190.f, 64.25f, -0.75f, 0.25f, 0.75f);
    for (int k = 0; k < 40; ++k) {  // small ones
      const float x = 20.f + 5.25f * float(k), y = 60.f + float(k % 7) * 3.5f;
      tri(x, y, x + 4.5f, y + 1.25f, x + 1.75f, y + 3.75f, -0.25f, 0.25f * float(k % 4), 0.5f);
    }
    for (auto [x, y] :
         {std::pair{3.5f, 90.3f}, std::pair{250.2f, 70.6f}, std::pair{30.1f, 2.2f}, std::pair{60.7f, 126.9f}})
      lines.push_back(px(x + dx, y + dy, W, H, -0.5f, 0.f, 0.f, 1.f));
    li = {0, 1, 2, 3};
  }
  void draw(Renderer& r, Frame& f) const {
    DrawState st;
    st.cull = CullMode::kNone;
    f.draw(r, ClipColour{}, std::span(tris), std::span(ti), st);
    f.draw_lines(r, LineColour{}, std::span(lines), std::span(li).subspan(0, 2), st);
    st.smooth_lines = true;
    f.draw_lines(r, LineColour{}, std::span(lines), std::span(li).subspan(2, 2), st);
  }
};

struct Planes {
  std::vector<uint32_t> rgba8;
  std::vector<float> rgbaf, depth;
  explicit Planes(int n, uint32_t fill8 = 0, float fillf = 0.f)
      : rgba8(size_t(n), fill8), rgbaf(size_t(n) * 4, fillf), depth(size_t(n), fillf) {}
  RenderTarget target(int W, int H) { return {W, H, rgba8.data(), rgbaf.data(), depth.data()}; }
};

constexpr int W = 256, H = 128;
const ClearValues kClear = [] {
  ClearValues cv;
  cv.colour[0] = 0.125f, cv.colour[3] = 0.f;
  return cv;
}();

Planes render_plain(Renderer& r, const Scene& s, FrameOptions fo) {
  Planes p(W * H);
  Frame f;
  f.begin(p.target(W, H), kClear, fo);
  s.draw(r, f);
  f.render(r);
  return p;
}

}  // namespace offsets

// Frame::render_offsets at the pixel centre is the frame itself (colours, float
// colours, depth), and conservative boxes (FrameOptions::sample_offsets) do not
// change the image; forward and deferred shading alike.
TEST(Raster, RenderOffsetsAtThePixelCentreIsTheFrame) {
  using namespace offsets;
  Renderer r(2);
  const Scene s(0.f, 0.f);
  for (auto shading : {FrameOptions::Shading::kForward, FrameOptions::Shading::kDeferred}) {
    FrameOptions fo;
    fo.shading = shading;
    const Planes plain = render_plain(r, s, fo);
    fo.sample_offsets = true;
    const Planes conservative = render_plain(r, s, fo);
    EXPECT_EQ(conservative.rgba8, plain.rgba8);
    EXPECT_EQ(conservative.rgbaf, plain.rgbaf);
    EXPECT_EQ(conservative.depth, plain.depth);
    Planes p(W * H, 0xDEADBEEFu, -7.f);
    Frame f;
    f.begin(p.target(W, H), kClear, fo);
    s.draw(r, f);
    const std::array<int32_t, 2> centre[1] = {{0, 0}};
    f.render_offsets(r, centre, 1.f);
    EXPECT_EQ(p.rgba8, plain.rgba8);
    EXPECT_EQ(p.rgbaf, plain.rgbaf);
    EXPECT_EQ(p.depth, plain.depth);
  }
}

// A sample moved by (ox, oy) sub-pixel steps sees what the pixel centre sees of the
// scene moved by (-ox, -oy): coverage, the line pixels and depth exactly, triangles
// that only the moved samples reach included (the conservative boxes and bins).
TEST(Raster, SampleOffsetsSeeTheSceneMovedTheOtherWay) {
  using namespace offsets;
  Renderer r(2);
  const Scene s(0.f, 0.f);
  for (auto shading : {FrameOptions::Shading::kForward, FrameOptions::Shading::kDeferred})
    for (const auto o : {std::array<int32_t, 2>{64, -32}, std::array<int32_t, 2>{-128, 127},
                         std::array<int32_t, 2>{101, 3}, std::array<int32_t, 2>{-101, -101}}) {
      FrameOptions fo;
      fo.shading = shading;
      const Planes moved = render_plain(r, Scene(-float(o[0]) / 256.f, -float(o[1]) / 256.f), fo);
      fo.sample_offsets = true;
      Planes p(W * H);
      Frame f;
      f.begin(p.target(W, H), kClear, fo);
      s.draw(r, f);
      const std::array<int32_t, 2> one[1] = {o};
      f.render_offsets(r, one, 1.f);
      int differ = 0, covered = 0;
      for (int i = 0; i < W * H; ++i) {
        differ += p.rgba8[size_t(i)] != moved.rgba8[size_t(i)] || p.depth[size_t(i)] != moved.depth[size_t(i)];
        covered += (moved.rgba8[size_t(i)] >> 24) != 0;
      }
      EXPECT_EQ(differ, 0) << o[0] << " " << o[1];
      EXPECT_GT(covered, W * H / 4);
    }
}

// SampleSums::refine: only the listed pixels are sampled and written (colour planes;
// depth stays), with the values a full render_offsets gives them; tiles without one
// are not touched.
TEST(Raster, RefinedSamplesWriteOnlyTheirPixels) {
  using namespace offsets;
  Renderer r(2);
  const Scene s(0.f, 0.f);
  const std::vector<std::array<int32_t, 2>> four = {{-64, -64}, {64, -64}, {-64, 64}, {64, 64}};
  std::vector<uint8_t> refine(size_t(W) * H, 0);
  for (int x = 0; x < 120; ++x) refine[size_t(x / 2 + 3) * W + x] = 1;  // a slope across tiles
  refine[size_t(100) * W + 200] = 1;                                    // one pixel alone in its tile
  refine[size_t(H - 1) * W + W - 1] = 1;                                // the last one
  for (auto shading : {FrameOptions::Shading::kForward, FrameOptions::Shading::kDeferred}) {
    FrameOptions fo;
    fo.shading = shading;
    fo.sample_offsets = true;
    Planes full(W * H), part(W * H, 0xDEADBEEFu, -7.f);
    for (Planes* p : {&full, &part}) {
      Frame f;
      f.begin(p->target(W, H), kClear, fo);
      s.draw(r, f);
      raster::SampleSums sums;
      const PixelMask mask = PixelMask::from_bytes(refine.data(), W, H);
      sums.refine = p == &part ? &mask : nullptr;
      f.render_offsets(r, four, 0.5f, sums);
    }
    int written = 0;
    for (size_t i = 0; i < size_t(W) * H; ++i) {
      if (refine[i]) {
        ASSERT_EQ(part.rgba8[i], full.rgba8[i]) << i;
        for (int c = 0; c < 4; ++c) ASSERT_EQ(part.rgbaf[4 * i + c], full.rgbaf[4 * i + c]) << i;
        ++written;
      } else {
        ASSERT_EQ(part.rgba8[i], 0xDEADBEEFu) << i;
        for (int c = 0; c < 4; ++c) ASSERT_EQ(part.rgbaf[4 * i + c], -7.f) << i;
      }
      ASSERT_EQ(part.depth[i], -7.f) << i;
    }
    EXPECT_EQ(written, 122);
  }
}

// Aliased lines are stepped eight pixels per packet (detail::line_steps), the
// reference mode steps them one at a time (raster_line's scalar loop; LineColour's
// double instance returns its float varyings as they are): the same pixels, colours
// and depths, for a fan at every slope and both directions over a triangle they
// cross in depth, through several tiles, at the pixel centres and at four offsets.
TEST(Raster, AliasedLinePacketsDrawTheScalarLoopsPixels) {
  using namespace offsets;
  Renderer r(2);
  std::vector<ClipColour::Vertex> v{px(20.f, 10.f, W, H, -0.2f, 0.f, 1.f, 0.f),
                                    px(240.f, 30.f, W, H, 0.3f, 0.f, 1.f, 0.f),
                                    px(60.f, 120.f, W, H, 0.1f, 0.f, 1.f, 0.f)};
  std::vector<uint32_t> ti{0, 1, 2}, li;
  for (int k = 0; k < 64; ++k) {
    const float a = 0.0982f * float(k) + 0.013f, x = 128.3f + 150.f * std::cos(a), y = 64.6f + 150.f * std::sin(a);
    const uint32_t b = uint32_t(v.size());
    // every other line drawn outwards, the others inwards; depths from -0.6 to 0.6
    const auto inner = px(128.3f, 64.6f, W, H, -0.6f, float(k % 3) * 0.5f, 0.f, 1.f);
    const auto outer = px(x, y, W, H, 0.6f, 1.f, float(k % 5) * 0.25f, 0.f);
    v.push_back(k % 2 ? inner : outer), v.push_back(k % 2 ? outer : inner);
    li.insert(li.end(), {b, b + 1});
  }
  const std::vector<std::array<int32_t, 2>> four = {{-64, -64}, {64, -64}, {-64, 64}, {64, 64}};
  for (const bool at_offsets : {false, true}) {
    Planes planes[2] = {Planes(W * H), Planes(W * H)};
    for (int ref = 0; ref < 2; ++ref) {
      FrameOptions fo;
      fo.reference = ref == 1;
      fo.sample_offsets = at_offsets;
      Frame f;
      f.begin(planes[ref].target(W, H), kClear, fo);
      DrawState st;
      st.cull = CullMode::kNone;
      f.draw(r, ClipColour{}, std::span(v).subspan(0, 3), std::span(ti), st);
      f.draw_lines(r, LineColour{}, std::span(v), std::span(li), st);
      if (at_offsets)
        f.render_offsets(r, four, 0.5f);
      else
        f.render(r);
    }
    EXPECT_EQ(planes[0].rgba8, planes[1].rgba8) << at_offsets;
    EXPECT_EQ(planes[0].rgbaf, planes[1].rgbaf) << at_offsets;
    EXPECT_EQ(planes[0].depth, planes[1].depth) << at_offsets;
    int drawn = 0;  // the lines' blue or red pixels
    for (size_t i = 0; i < planes[0].rgba8.size(); ++i) drawn += (planes[0].rgba8[i] & 0xFF) > 64u;
    EXPECT_GT(drawn, 4000) << at_offsets;
  }
}

// Lines under a sparse refine mask (raster_line skips four steps at a time when no
// pixel they can draw is sampled): a fan of aliased and smooth lines at every slope,
// both directions, through several tiles; the mask holds every 13th pixel a line
// draws and, for every 29th, the pixel beside it (smooth lines draw both).
TEST(Raster, RefinedLinesDrawTheirSampledPixels) {
  using namespace offsets;
  Renderer r(2);
  std::vector<ClipColour::Vertex> v;
  std::vector<uint32_t> idx;
  for (int k = 0; k < 48; ++k) {
    const float a = 0.1309f * float(k) + 0.05f, x = 128.3f + 170.f * std::cos(a), y = 64.6f + 170.f * std::sin(a);
    v.push_back(px(128.3f, 64.6f, W, H, -0.5f, 0.f, 1.f, 0.f));
    v.push_back(px(x, y, W, H, 0.25f, 1.f, 0.f, 1.f));
    idx.insert(idx.end(), {uint32_t(2 * k), uint32_t(2 * k + 1)});
  }
  const std::vector<std::array<int32_t, 2>> four = {{-64, -64}, {64, -64}, {-64, 64}, {64, 64}};
  FrameOptions fo;
  fo.sample_offsets = true;
  const auto render = [&](Planes& p, const uint8_t* refine) {
    Frame f;
    f.begin(p.target(W, H), kClear, fo);
    DrawState st;
    f.draw_lines(r, LineColour{}, std::span(v), std::span(idx).subspan(0, 48), st);
    st.smooth_lines = true;
    f.draw_lines(r, LineColour{}, std::span(v), std::span(idx).subspan(48), st);
    raster::SampleSums sums;
    const PixelMask mask = refine ? PixelMask::from_bytes(refine, W, H) : PixelMask{};
    sums.refine = refine ? &mask : nullptr;
    f.render_offsets(r, four, 0.5f, sums);
  };
  Planes full(W * H);
  render(full, nullptr);
  std::vector<uint8_t> refine(size_t(W) * H, 0);
  int drawn = 0;
  for (size_t i = 0; i < refine.size(); ++i)
    if (full.rgbaf[4 * i + 3] > 0.f) {  // alpha: cleared to 0, lines draw 1
      if (drawn % 13 == 0) refine[i] = 1;
      if (drawn % 29 == 0 && i + 1 < refine.size()) refine[i + 1] = 1;
      ++drawn;
    }
  ASSERT_GT(drawn, 2000);
  Planes part(W * H, 0xDEADBEEFu, -7.f);
  render(part, refine.data());
  for (size_t i = 0; i < refine.size(); ++i) {
    if (!refine[i]) {
      ASSERT_EQ(part.rgba8[i], 0xDEADBEEFu) << i;
      continue;
    }
    ASSERT_EQ(part.rgba8[i], full.rgba8[i]) << "pixel " << i % W << ", " << i / W;
    for (int c = 0; c < 4; ++c) ASSERT_EQ(part.rgbaf[4 * i + c], full.rgbaf[4 * i + c]) << i;
  }
}

TEST(Raster, RenderOffsetsRejectsBadInput) {
  using namespace offsets;
  Renderer r(1);
  Planes p(W * H);
  Frame f;
  f.begin(p.target(W, H), kClear);  // no sample offsets
  const std::array<int32_t, 2> centre[1] = {{0, 0}};
  EXPECT_THROW(f.render_offsets(r, centre, 1.f), std::invalid_argument);
  FrameOptions fo;
  fo.sample_offsets = true;
  f.begin(p.target(W, H), kClear, fo);
  for (const auto o : {std::array<int32_t, 2>{128, 0}, std::array<int32_t, 2>{0, -129}}) {
    const std::array<int32_t, 2> bad[1] = {o};
    EXPECT_THROW(f.render_offsets(r, bad, 1.f), std::invalid_argument);
  }
  // a refine mask of another size (the same number of tiles, or fields set by hand)
  const std::vector<uint8_t> all(size_t(W + 7) * (H + 5), 1);
  for (const PixelMask& m : {PixelMask::from_bytes(all.data(), W + 7, H + 5),
                             PixelMask::from_bytes(all.data(), W - 1, H), PixelMask{W, H, 0, 0, {}, {}}}) {
    raster::SampleSums sums;
    sums.refine = &m;
    EXPECT_THROW(f.render_offsets(r, centre, 1.f, sums), std::invalid_argument) << m.width << "x" << m.height;
  }
  raster::SampleSums sums;
  const PixelMask ok = PixelMask::from_bytes(all.data(), W, H);
  sums.refine = &ok;
  EXPECT_NO_THROW(f.render_offsets(r, centre, 1.f, sums));
}

// RefineTile: pixels in packet order, and the 4x4 block rows that let the
// rasterizer skip whole primitives.
TEST(Raster, RefineTileListsPacketsAndBlocks) {
  const int W = 100, H = 70;  // the tile at (64, 64) is 36 x 6
  std::vector<uint8_t> img(size_t(W) * H, 0);
  img[size_t(65) * W + 70] = 1;  // tile-relative (6, 1)
  img[size_t(69) * W + 99] = 1;  // (35, 5), the tile's last pixel
  const PixelMask m = PixelMask::from_bytes(img.data(), W, H);
  ASSERT_EQ(m.tiles_x, 2);
  ASSERT_EQ(m.tiles_y, 2);
  EXPECT_EQ(m.tile_any, (std::vector<uint8_t>{0, 0, 0, 1}));
  auto t = std::make_unique<raster::RefineTile>();
  ASSERT_TRUE(t->build(m, 3));
  EXPECT_EQ(t->npackets, 2);
  EXPECT_EQ(t->packets[0], raster::tile_index(4, 0));  // the packets in order
  EXPECT_EQ(t->packets[1], raster::tile_index(32, 4));
  // every lane of both packets: set exactly at the two pixels
  for (const int p0 : {raster::tile_index(4, 0), raster::tile_index(32, 4)})
    for (int l = 0; l < lanes::kLanes; ++l) {
      const raster::TilePixel o = raster::packet_origin(p0);
      const int x = o.x + raster::kLaneX[l], y = o.y + raster::kLaneY[l];
      EXPECT_EQ(t->pixel[p0 + l], (x == 6 && y == 1) || (x == 35 && y == 5) ? 0xFF : 0) << x << "," << y;
    }
  EXPECT_EQ(t->pixel[raster::tile_index(6, 1)], 0xFF);
  EXPECT_EQ(t->pixel[raster::tile_index(35, 5)], 0xFF);
  EXPECT_EQ(t->pixel[raster::tile_index(7, 1)], 0);
  EXPECT_TRUE(t->any(4, 0, 7, 3));
  EXPECT_TRUE(t->any(0, 0, 63, 63));
  EXPECT_FALSE(t->any(8, 0, 31, 63));
  EXPECT_FALSE(t->any(0, 8, 63, 63));
  EXPECT_TRUE(t->any(32, 4, 35, 7));
  EXPECT_FALSE(t->build(m, 0));
  EXPECT_EQ(t->npackets, 0);
  // PixelMask's bits: tile-major words, nothing outside the image
  EXPECT_TRUE(m.get(70, 65));
  EXPECT_EQ(m.word(1, 65), uint64_t(1) << 6);
  EXPECT_EQ(m.rows[size_t(3) * raster::kTileSize + 1], uint64_t(1) << 6);
  EXPECT_EQ(m.rows[size_t(3) * raster::kTileSize + 5], uint64_t(1) << 35);
  EXPECT_EQ(std::count_if(m.rows.begin(), m.rows.end(), [](uint64_t w) { return w != 0; }), 2);
  // bits outside the image are not taken (set() ignores them; a word set by hand)
  PixelMask edge = m;
  edge.set(W, 65), edge.set(70, H), edge.set(-1, 0);
  EXPECT_EQ(edge.rows, m.rows);
  edge.rows[size_t(3) * raster::kTileSize + 1] |= uint64_t(1) << 40;  // x = 104 >= W
  edge.rows[size_t(3) * raster::kTileSize + 6] = ~uint64_t(0);        // y = 70 >= H
  ASSERT_TRUE(t->build(edge, 3));
  EXPECT_EQ(t->npackets, 2);
}
