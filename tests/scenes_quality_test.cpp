// Quality modes: the reference renderer against the seed-equivalent one, its
// convergence with samples per pixel, and forward/deferred shading equivalence on
// the real scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "scenes/compare.h"
#include "scenes/quality.h"
#include "scenes/scene.h"

namespace {

using Shading = raster::FrameOptions::Shading;

scenes::FrameImage render(const std::string& name, int w, int h, double t, const scenes::QualitySettings& q) {
  auto s = scenes::make_scene(name, {});
  raster::Renderer r(2);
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
    const auto d = scenes::compare_images(rgb(a).data(), rgb(b).data(), 160, 90);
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
    const auto d = scenes::compare_images(rgb(render("toon", 96, 54, 1.0, q)).data(), truth.data(), 96, 54);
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
  scenes::SceneOptions o;
  o.line_aa = true;
  auto s = scenes::make_scene("env", o);
  raster::Renderer r(2);
  scenes::FrameImage aa(240, 135, true);
  scenes::render_quality(*s, r, aa, 1.0, {});
  const auto dSeed = scenes::compare_images(rgb(render("env", 240, 135, 1.0, {})).data(), truth.data(), 240, 135);
  const auto dAa = scenes::compare_images(rgb(aa).data(), truth.data(), 240, 135);
  EXPECT_LT(dAa.rms, 0.8 * dSeed.rms);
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
}

}  // namespace
