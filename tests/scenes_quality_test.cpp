// Quality modes: the reference renderer against the seed-equivalent one, its
// convergence with samples per pixel, and forward/deferred shading equivalence on
// the real scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "metrics/compare.h"
#include "scenes/env.h"
#include "scenes/quality.h"
#include "scenes/registry.h"
#include "scenes/scene.h"

namespace {

using Shading = raster::FrameOptions::Shading;

scenes::FrameImage render(const std::string& name, int w, int h, double t, const scenes::QualitySettings& q,
                          int threads = 2) {
  auto s = scenes::make_scene(name, {});
  raster::Renderer r(threads);
  scenes::FrameImage img(w, h, true);
  scenes::render_quality(*s, r, img, t, q);
  return img;
}

std::vector<float> rgb(const scenes::FrameImage& img) {
  std::vector<float> v(size_t(img.width) * img.height * 3);
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i)
    for (int c = 0; c < 3; ++c) v[3 * i + c] = float((img.rgba8[i] >> (8 * c)) & 0xFF) / 255.f;
  return v;
}

// Seed-equivalent (float SIMD shading, 1 sample at the centre) against the
// reference shading in double at the same sample: within 1/255 on >= 99.9 % of
// the pixels for every scene (the toon bands are selects of the same d, so the
// toon images are expected identical).
TEST(Quality, SeedMatchesDoubleReferenceAtOneSample) {
  for (const char* name : {"toon", "bump", "env"}) {
    scenes::QualitySettings seed, ref;
    ref.reference = true;
    const auto a = render(name, 160, 90, 1.0, seed);
    const auto b = render(name, 160, 90, 1.0, ref);
    const auto d = metrics::compare_images(rgb(a).data(), rgb(b).data(), 160, 90);
    EXPECT_GE(d.frac_within_1, 0.999) << name;
    EXPECT_LE(d.max_abs, 4.5 / 255.0) << name;
  }
}

// A later sample of a supersampled frame (RenderSettings::same_frame) reuses the env
// cube pass: the image is the one a fresh scene renders for that sample.
TEST(Quality, SameFrameSamplesReuseWorkWithoutChangingTheImage) {
  raster::Renderer r(2);
  scenes::RenderSettings first, later;
  first.jitter_x = 0.25f, first.jitter_y = -0.25f;
  later.jitter_x = -0.375f, later.jitter_y = 0.125f;
  later.same_frame = true;
  auto reused = scenes::make_scene("env", {});
  scenes::FrameImage a(160, 90, false), b(160, 90, false);
  reused->set_render_settings(first);
  reused->render(r, a.target(), 1.0);
  reused->set_render_settings(later);
  reused->render(r, a.target(), 1.0);
  auto fresh = scenes::make_scene("env", {});
  later.same_frame = false;
  fresh->set_render_settings(later);
  fresh->render(r, b.target(), 1.0);
  EXPECT_EQ(a.rgba8, b.rgba8);
  // and at another time the flag does not reuse a stale cube map
  later.same_frame = true;
  reused->set_render_settings(later);
  reused->render(r, a.target(), 2.0);
  later.same_frame = false;
  fresh->set_render_settings(later);
  fresh->render(r, b.target(), 2.0);
  EXPECT_EQ(a.rgba8, b.rgba8);
}

// Error of N samples against a 256-sample reference falls as N grows (stratified
// box filtering: roughly as N^-3/4 on edges).
TEST(Quality, ReferenceConvergesWithSamples) {
  scenes::QualitySettings q;
  q.reference = true;
  q.spp = 256;
  const auto truth = rgb(render("toon", 96, 54, 1.0, q));
  double prev = 1e9;
  for (int spp : {1, 4, 16, 64}) {
    q.spp = spp;
    const auto d = metrics::compare_images(rgb(render("toon", 96, 54, 1.0, q)).data(), truth.data(), 96, 54);
    EXPECT_LT(d.rms, 0.8 * prev) << spp << " spp";
    prev = d.rms;
  }
  EXPECT_LT(prev, 0.01);
}

// SceneOptions::line_aa: box-filtered helper lines are nearer the converged
// reference than aliased ones (env: its grid is seen from above, not edge-on).
TEST(Quality, SmoothHelperLinesLowerTheErrorAgainstTheReference) {
  scenes::QualitySettings q;
  q.reference = true;
  q.spp = 64;
  const auto truth = rgb(render("env", 240, 135, 1.0, q));
  scenes::EnvOptions o;
  o.line_aa = true;
  auto s = scenes::make_env_scene(o);
  raster::Renderer r(2);
  scenes::FrameImage aa(240, 135, true);
  scenes::render_quality(*s, r, aa, 1.0, {});
  const auto d_seed = metrics::compare_images(rgb(render("env", 240, 135, 1.0, {})).data(), truth.data(), 240, 135);
  const auto d_aa = metrics::compare_images(rgb(aa).data(), truth.data(), 240, 135);
  EXPECT_LT(d_aa.rms, 0.8 * d_seed.rms);
}

// QualitySettings::progress: called after each batch of 16 samples and at the end.
TEST(Quality, ProgressReportsEachBatchOfSamples) {
  scenes::QualitySettings q;
  q.spp = 36;
  std::vector<std::pair<int, int>> calls;
  q.progress = [&](int done, int total) { calls.emplace_back(done, total); };
  render("toon", 32, 18, 1.0, q);
  EXPECT_EQ(calls, (std::vector<std::pair<int, int>>{{16, 36}, {32, 36}, {36, 36}}));
}

TEST(Quality, SamplesPerPixelMustBeASquare) {
  EXPECT_TRUE(scenes::valid_spp(1));
  EXPECT_TRUE(scenes::valid_spp(4));
  EXPECT_TRUE(scenes::valid_spp(256));
  EXPECT_FALSE(scenes::valid_spp(0));
  EXPECT_FALSE(scenes::valid_spp(2));
  EXPECT_FALSE(scenes::valid_spp(-4));
  EXPECT_FALSE(scenes::valid_spp(8192));
  scenes::QualitySettings q;
  q.spp = 3;
  auto s = scenes::make_scene("toon", {});
  raster::Renderer r(1);
  scenes::FrameImage img(8, 8, true);
  EXPECT_THROW(scenes::render_quality(*s, r, img, 0.0, q), std::invalid_argument);
}

// Forward, deferred and automatic shading give the same bytes on every scene.
TEST(Quality, ShadingModesGiveTheSameImage) {
  for (const char* name : {"toon", "bump", "env"}) {
    scenes::QualitySettings f, d, a;
    f.shading = Shading::kForward;
    d.shading = Shading::kDeferred;
    a.shading = Shading::kAuto;
    const auto x = render(name, 200, 120, 1.5, f);
    EXPECT_EQ(x.rgba8, render(name, 200, 120, 1.5, d).rgba8) << name;
    EXPECT_EQ(x.rgba8, render(name, 200, 120, 1.5, a).rgba8) << name;
  }
  // adaptive supersampling too (bump's parallax program keeps whole quads in the
  // deferred refine pass: ParallaxProgram::kQuadDerivatives)
  scenes::QualitySettings f, d;
  f.shading = Shading::kForward;
  d.shading = Shading::kDeferred;
  f.spp = d.spp = 4;
  f.adaptive = d.adaptive = true;
  EXPECT_EQ(render("bump", 200, 120, 0.0, f).rgba8, render("bump", 200, 120, 0.0, d).rgba8);
}

// The fast modes' sample pattern: one sample per cell of the n x n grid and per
// column and row of width 1/(n*n), at those substrata's centres; n = 2 is the
// rotated grid of 4x antialiasing hardware.
TEST(Quality, RotatedGridIsOneSamplePerCellColumnAndRow) {
  for (int n = 1; n <= 8; ++n) {
    const auto g = scenes::rotated_grid(n);
    ASSERT_EQ(g.size(), size_t(n) * n);
    const int nn = n * n;
    std::vector<int> cols(size_t(nn), 0), rows(size_t(nn), 0), cells(size_t(nn), 0);
    for (const auto& o : g) {
      const double cx = (double(o[0]) + 0.5) * nn - 0.5, cy = (double(o[1]) + 0.5) * nn - 0.5;  // substratum index
      const int ix = int(std::lround(cx)), iy = int(std::lround(cy));
      EXPECT_NEAR(cx, ix, 1e-4) << n;  // at a substratum's centre
      EXPECT_NEAR(cy, iy, 1e-4) << n;
      ASSERT_TRUE(ix >= 0 && ix < nn && iy >= 0 && iy < nn) << n;
      ++cols[size_t(ix)], ++rows[size_t(iy)], ++cells[size_t(iy / n * n + ix / n)];
    }
    for (int i = 0; i < nn; ++i) {
      EXPECT_EQ(cols[size_t(i)], 1) << "n " << n << " column " << i;
      EXPECT_EQ(rows[size_t(i)], 1) << "n " << n << " row " << i;
      EXPECT_EQ(cells[size_t(i)], 1) << "n " << n << " cell " << i;
    }
  }
  const auto g = scenes::rotated_grid(2);
  const std::array<std::array<float, 2>, 4> rgss = {
      {{-0.375f, -0.125f}, {0.125f, -0.375f}, {-0.125f, 0.375f}, {0.375f, 0.125f}}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(g[size_t(k)][0], rgss[size_t(k)][0]) << k;
    EXPECT_EQ(g[size_t(k)][1], rgss[size_t(k)][1]) << k;
  }
}

// refine_mask against the formula written out: |a + b - 2c| > threshold in R, G or B
// along the row, column or a diagonal, edge pixels repeated; widths that exercise
// the vector body, its tail and the scalar path, a row stride wider than the image.
TEST(Quality, RefineMaskIsTheSecondDifferenceTest) {
  uint32_t seed = 12345u;
  const auto rnd = [&] { return seed = seed * 1664525u + 1013904223u; };
  const std::array<std::array<int, 2>, 10> sizes = {
      {{1, 9}, {2, 9}, {5, 9}, {6, 9}, {7, 9}, {13, 9}, {64, 9}, {67, 9}, {130, 140}, {67, 129}}};
  for (const auto& [w, h] : sizes)
    for (const bool noisy : {true, false}) {
      const int stride = w + 3;
      std::vector<uint32_t> img(size_t(stride) * h);
      for (auto& p : img) {
        const uint32_t v = rnd(), u = rnd();
        if (noisy) {
          // small steps in each channel independently, with jumps in one channel at a
          // time; alpha random (it must not count)
          p = (v & 0xFF000000u) | (v >> 4 & 7u) | (v >> 8 & 7u) << 8 | (v >> 12 & 7u) << 16;
          if ((u >> 8 & 7u) == 0) p ^= 0xC0u << (8 * ((u >> 12) % 3));
        } else {
          // mostly flat (the vector path's quick test of eight pixels), with sparse
          // steps of 1 to 4 or 200 in one channel, and random alpha here and there
          // (decisions from the generator's high bits: its low bits have short periods)
          p = 0x80808080u;
          if ((u >> 28) == 0) p += ((u >> 27 & 1u) ? 200u : 1u + (u >> 25 & 3u)) << (8 * ((u >> 16) % 3));
          if ((v >> 27) == 0) p ^= v << 8 & 0xFF000000u;
        }
      }
      for (const int block : {0, 1, 2, 3, 4, 8})
        for (const int t : {0, 1, 2, 3, 4, 100, 510}) {
          // the squares of the image that hold one colour (block 0: none given)
          const int bxs = block ? (w + block - 1) / block : 0, bys = block ? (h + block - 1) / block : 0;
          std::vector<uint8_t> uniform(size_t(bxs) * bys, 1);
          for (int y = 0; y < h && block; ++y)
            for (int x = 0; x < w; ++x)
              if (img[size_t(y) * stride + x] != img[size_t(y / block * block) * stride + x / block * block])
                uniform[size_t(y / block) * bxs + x / block] = 0;
          if (block && !noisy && w > 2 * block) {
            ASSERT_GT(std::count(uniform.begin(), uniform.end(), 1), 1) << w;
          }
          raster::PixelMask got;
          got.rows.assign(3, ~uint64_t(0));  // resized and cleared by the call
          scenes::refine_mask(img.data(), w, h, stride, t, got, block ? uniform.data() : nullptr, block);
          ASSERT_EQ(got.width, w);
          ASSERT_EQ(got.height, h);
          const auto at = [&](int x, int y, int c) {
            x = std::clamp(x, 0, w - 1), y = std::clamp(y, 0, h - 1);
            return int(img[size_t(y) * stride + x] >> (8 * c) & 0xFFu);
          };
          for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
              int m = 0;
              for (int c = 0; c < 3; ++c)
                for (const auto& d : {std::array<int, 2>{1, 0}, std::array<int, 2>{0, 1}, std::array<int, 2>{1, 1},
                                      std::array<int, 2>{1, -1}})
                  m = std::max(m, std::abs(at(x - d[0], y - d[1], c) + at(x + d[0], y + d[1], c) - 2 * at(x, y, c)));
              ASSERT_EQ(int(got.get(x, y)), m > t ? 1 : 0) << "w " << w << " t " << t << " block " << block
                                                           << (noisy ? " noisy" : " flat") << " at " << x << "," << y;
            }
          // each tile's flag: one of its pixels set; no bit outside the image
          ASSERT_TRUE(got.fits(w, h));
          for (int tile = 0; tile < got.tiles_x * got.tiles_y; ++tile) {
            bool any = false;
            for (int y = 0; y < raster::kTileSize; ++y)
              for (int x = 0; x < raster::kTileSize; ++x) {
                const bool bit = got.rows[size_t(tile) * raster::kTileSize + size_t(y)] >> x & 1u;
                const bool inside =
                    tile % got.tiles_x * raster::kTileSize + x < w && tile / got.tiles_x * raster::kTileSize + y < h;
                if (!inside) {
                  ASSERT_FALSE(bit) << tile << ": " << x << "," << y;
                }
                any |= bit;
              }
            EXPECT_EQ(got.tile_any[size_t(tile)] != 0, any) << tile;
          }
        }
    }
  // a linear ramp needs no samples, a step does
  std::vector<uint32_t> ramp(16 * 4), step(16 * 4);
  for (int i = 0; i < 64; ++i)
    ramp[size_t(i)] = uint32_t(i % 16 * 10) * 0x010101u, step[size_t(i)] = i % 16 < 8 ? 0 : 0xFFFFFFu;
  raster::PixelMask m;
  scenes::refine_mask(ramp.data(), 16, 4, 16, 0, m);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(m.get(i % 16, i / 16), i % 16 == 0 || i % 16 == 15) << i;  // ends bend
  scenes::refine_mask(step.data(), 16, 4, 16, 4, m);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(m.get(i % 16, i / 16), i % 16 == 7 || i % 16 == 8) << i;
}

// Adaptive supersampling gives the same bytes and floats on 1 and 4 threads (its
// mask and sample passes run on the workers, tile by tile).
TEST(Quality, AdaptiveSamplingIsTheSameOnAnyThreadCount) {
  scenes::QualitySettings q;
  q.spp = 4;
  q.adaptive = true;
  for (const std::string name : {"toon", "env"}) {
    const auto one = render(name, 480, 270, 1.0, q, 1), four = render(name, 480, 270, 1.0, q, 4);
    EXPECT_EQ(one.rgba8, four.rgba8) << name;
    EXPECT_EQ(one.rgba32f, four.rgba32f) << name;
    EXPECT_NE(one.rgba8, render(name, 480, 270, 1.0, {}, 1).rgba8) << name;  // something was refined
  }
}

// QualitySettings::adaptive: the pixels refine_mask leaves out keep the 1-sample
// image byte for byte, and the image is much nearer the converged reference than
// the seed's (env: lines, silhouettes and reflections refined).
TEST(Quality, AdaptiveSamplingRefinesOnlyWhereTheImageBends) {
  const int w = 240, h = 135;
  scenes::QualitySettings ref;
  ref.reference = true;
  ref.spp = 64;
  const auto truth = rgb(render("env", w, h, 1.0, ref));
  const auto seed = render("env", w, h, 1.0, {});
  scenes::QualitySettings q;
  q.spp = 16;
  q.adaptive = true;
  const auto adaptive = render("env", w, h, 1.0, q);
  raster::PixelMask mask;
  scenes::refine_mask(seed.rgba8.data(), w, h, w, q.adaptive_threshold, mask);
  int refined = 0;
  for (int i = 0; i < w * h; ++i) {
    const bool m = mask.get(i % w, i / w);
    if (!m) {
      ASSERT_EQ(adaptive.rgba8[size_t(i)], seed.rgba8[size_t(i)]) << i;
    }
    refined += m;
  }
  EXPECT_GT(refined, w * h / 10);  // small: much of it bends
  EXPECT_LT(refined, w * h * 3 / 4);
  const auto d_seed = metrics::compare_images(rgb(seed).data(), truth.data(), w, h);
  const auto d_adaptive = metrics::compare_images(rgb(adaptive).data(), truth.data(), w, h);
  EXPECT_LT(d_adaptive.rms, 0.4 * d_seed.rms) << d_adaptive.rms << " vs " << d_seed.rms;
  // at 1 sample per pixel there is nothing to refine with: the seed image
  q.spp = 1;
  EXPECT_EQ(render("env", w, h, 1.0, q).rgba8, seed.rgba8);
}

}  // namespace
