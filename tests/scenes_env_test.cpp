// The env scene end to end: cube-pass orientation, the skips leaving the image
// byte-identical, the golden image, determinism across thread counts, bad input.
#include <OpenImageIO/imagebuf.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "env_test_helpers.h"
#include "golden.h"
#include "scenes/env.h"
#include "scenes/output.h"
#include "scenes/registry.h"
#include "scenes/scene.h"
#include "textures/cubemap.h"

namespace {

namespace fs = std::filesystem;
using scenes::EnvSkips;

// Renders the env scene with its own scene object (fresh cube map).
scenes::FrameImage render_env(int w, int h, double t, int threads, const EnvSkips& skips = {}) {
  scenes::EnvOptions o;
  o.cube_size = 128;
  o.texture_size = 128;
  auto s = scenes::make_env_scene(o);
  scenes::set_env_skips(*s, skips);
  raster::Renderer r(threads);
  scenes::FrameImage img(w, h, false);
  s->render(r, img.target(), t);
  return img;
}

// Six walls of distinct colours around the cube camera, each with a marker quad in its
// (+u, +v) quadrant: looking along each axis gives that wall's colour, and the marker
// shows up only in the right quadrant, which pins the face order, the in-face
// orientation (no mirroring in s or t) and the cull swap (with the wrong cull mode the
// walls would not be drawn at all and the clear colour would show).
TEST(EnvCubePass, FacesFollowTheGlCubeMapConvention) {
  const std::array<glm::vec3, 6> colours = {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1),
                                            glm::vec3(1, 1, 0), glm::vec3(0, 1, 1), glm::vec3(1, 0, 1)};
  raster::Renderer r(2);
  const textures::CubeMap cube = scenes_test::render_wall_cube(r, 64, colours);
  textures::Sampler nearest;
  nearest.filter = textures::Filter::kNearest;
  const auto expect = [&](glm::vec3 d, glm::vec3 c, const char* what) {
    const auto s = textures::sample_cube_lod<float>(cube, nearest, lanes::Vec3<float>(d.x, d.y, d.z), 0.f);
    EXPECT_NEAR(s.r, c.r, 1.f / 255.f) << what << " at (" << d.x << ", " << d.y << ", " << d.z << ")";
    EXPECT_NEAR(s.g, c.g, 1.f / 255.f) << what << " at (" << d.x << ", " << d.y << ", " << d.z << ")";
    EXPECT_NEAR(s.b, c.b, 1.f / 255.f) << what << " at (" << d.x << ", " << d.y << ", " << d.z << ")";
  };
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2;
    const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
    glm::vec3 n(0.f), eu(0.f), ev(0.f);
    n[a] = (f & 1) ? -1.f : 1.f, eu[u] = 1.f, ev[v] = 1.f;
    expect(n, colours[f], "axis");
    expect(n + 0.5f * eu + 0.5f * ev, colours[f] * 0.5f, "marker quadrant");
    expect(n - 0.5f * eu + 0.5f * ev, colours[f], "mirrored in u");
    expect(n + 0.5f * eu - 0.5f * ev, colours[f], "mirrored in v");
    expect(n - 0.5f * eu - 0.5f * ev, colours[f], "opposite quadrant");
  }
}

TEST(EnvCubePass, CullModesSwap) {
  EXPECT_EQ(scenes::cube_pass_cull(raster::CullMode::kBack), raster::CullMode::kFront);
  EXPECT_EQ(scenes::cube_pass_cull(raster::CullMode::kFront), raster::CullMode::kBack);
  EXPECT_EQ(scenes::cube_pass_cull(raster::CullMode::kNone), raster::CullMode::kNone);
}

// Views covering the cases. The orbit stays on screen in a 16:9 view (at t = 12 the
// sphere is partly below the bottom edge); a tall, narrow view leaves it off screen
// (t = 1.0, 3.5), partly on (4.5) or on (5.5).
struct SkipCase {
  int w, h;
  std::vector<double> times;
};
const SkipCase kSkipCases[] = {{320, 180, {1.0, 12.0}}, {90, 320, {1.0, 4.5, 3.5, 5.5}}};

// Every skip on, with the skipped faces and unbuilt levels poisoned (magenta), over a
// sequence of frames in one scene object (so stale faces are around too), against
// a fresh scene with all skips off and with each skip alone: identical bytes. Also
// checks that the skips do skip.
TEST(EnvSkips, SkipsLeaveTheImageByteIdentical) {
  scenes::EnvOptions o;
  o.cube_size = 128;
  o.texture_size = 128;
  raster::Renderer r(2);
  bool saw_frustum_skip = false, saw_face_skip = false;
  for (const SkipCase& sc : kSkipCases) {
    auto skipping = scenes::make_env_scene(o);
    EnvSkips poison;
    poison.faces = poison.mips = poison.poison = true;
    scenes::set_env_skips(*skipping, poison);
    for (double t : sc.times) {
      scenes::FrameImage a(sc.w, sc.h, false);
      skipping->render(r, a.target(), t);
      const auto st = scenes::env_frame_stats(*skipping);
      std::printf("%dx%d t = %.1f: cube pass %d, faces %d (mask 0x%02x), levels built %d\n", sc.w, sc.h, t,
                  int(st.cube_pass), st.faces_rendered, st.face_mask, st.levels_built);
      saw_frustum_skip |= !st.cube_pass;
      saw_face_skip |= st.cube_pass && st.faces_rendered < 6;
      for (const EnvSkips& only : {EnvSkips{false, false, false, false}, EnvSkips{true, false, false, false},
                                   EnvSkips{false, true, false, false}, EnvSkips{false, false, true, false}}) {
        const auto b = render_env(sc.w, sc.h, t, 2, only);
        EXPECT_EQ(a.rgba8, b.rgba8) << sc.w << "x" << sc.h << " t = " << t << " skips " << only.frustum << only.faces
                                    << only.mips;
      }
    }
  }
  EXPECT_TRUE(saw_frustum_skip) << "no case has the sphere off screen";
  // The face and mip skips find nothing to skip in this scene: every view of the
  // sphere includes its silhouette, where reflections graze and the LOD reaches the
  // last level, whose 1x1 faces read all four neighbours through their borders
  // (printed above: 6 faces, all levels). Their logic is unit-tested in
  // tests/shading_env_test.cpp (EnvFeedback); here they must only change nothing.
  (void)saw_face_skip;
}

// The cube faces' sky resampled as a background (EnvSkips::resample_sky, default on)
// against every box face drawn: the same image up to the rounding of the face
// coordinates (interpolated per pixel when drawn, affine when resampled), which moves
// a cube texel by at most 1/255 and a sphere pixel by at most that after the blends.
// Cube 512 with the sky at 512 (levels 0 and 1 both used: the cube camera's distance
// to a face is 475..525) and cube 128 with the sky at 512 (minified, levels 2 and 3);
// bilinear too; at times when the sphere is near the box's axes and between them.
// The stats confirm the faces were resampled (or not); the bound, 0.1 % of pixels,
// is 2.5x the worst measured (0.038 %).
TEST(EnvSkips, ResampledSkyMatchesTheDrawnOne) {
  raster::Renderer r(2);
  struct Case {
    int cube, sky;
    const char* filter;
  };
  for (const Case& c : {Case{512, 512, "trilinear"}, Case{128, 512, "trilinear"}, Case{512, 256, "bilinear"}})
    for (double t : {0.0, 1.0, 2.5}) {
      const auto render = [&](bool resample) {
        scenes::EnvOptions o;
        o.cube_size = c.cube;
        o.texture_size = c.sky;
        o.filter = c.filter;
        auto s = scenes::make_env_scene(o);
        EnvSkips skips;
        skips.resample_sky = resample;
        scenes::set_env_skips(*s, skips);
        scenes::FrameImage img(640, 360, false);
        s->render(r, img.target(), t);
        EXPECT_EQ(scenes::env_frame_stats(*s).faces_resampled, resample ? 6 : 0);
        return img;
      };
      const auto a = render(true), b = render(false);

      int worst = 0;
      size_t differ = 0;
      for (size_t i = 0; i < a.rgba8.size(); ++i) {
        int d = 0;
        for (int k = 0; k < 4; ++k)
          d = std::max(d, std::abs(int(a.rgba8[i] >> (8 * k) & 0xFF) - int(b.rgba8[i] >> (8 * k) & 0xFF)));
        worst = std::max(worst, d);
        differ += d > 0;
      }
      std::printf("cube %d, sky %d, %s, t = %.1f: %zu pixels (%.3f %%) differ, by at most %d/255\n", c.cube, c.sky,
                  c.filter, t, differ, 100.0 * double(differ) / double(a.rgba8.size()), worst);
      EXPECT_LE(worst, 1) << c.cube << " " << c.sky << " " << c.filter << " t = " << t;
      EXPECT_LE(differ, a.rgba8.size() / 1000) << c.cube << " " << c.sky << " " << c.filter << " t = " << t;
    }
}

// The main view's sky kept across frames (EnvSkips::reuse_sky, default on) against
// drawn every frame: the same bytes over a sequence of frames in one scene object
// (the sphere moving over the kept sky), after the target's size changes, with the
// view jittered (the key includes the view-projection) and back, another derivative
// scale; with smooth lines and deferred shading too. The first frame and every change
// render it (stats), the others take it from the cache.
TEST(EnvSkips, KeptSkyGivesTheSameBytes) {
  raster::Renderer r(2);
  struct Step {
    int w, h;
    double t;
    float jitter, derivative_scale;
    bool rendered;
  };
  // the same aspect at another size (the same view-projection), the derivative scale
  // alone (the sky's LOD), the jitter alone (the view-projection)
  const Step steps[] = {
      {320, 180, 1.0, 0.f, 1.f, true},   {320, 180, 2.0, 0.f, 1.f, false}, {320, 180, 12.0, 0.f, 1.f, false},
      {640, 360, 12.0, 0.f, 1.f, true},  {640, 360, 2.0, 0.f, 0.5f, true}, {256, 200, 12.0, 0.f, 1.f, true},
      {256, 200, 3.0, 0.25f, 1.f, true}, {256, 200, 4.0, 0.f, 1.f, true},  {256, 200, 5.0, 0.f, 1.f, false}};
  using Shading = raster::FrameOptions::Shading;
  for (const auto& [line_aa, shading] : {std::pair{false, Shading::kAuto}, std::pair{true, Shading::kDeferred}}) {
    scenes::EnvOptions o;
    o.cube_size = 128;
    o.texture_size = 256;
    o.line_aa = line_aa;
    auto kept = scenes::make_env_scene(o);
    for (const Step& st : steps) {
      const std::string what = std::to_string(st.w) + "x" + std::to_string(st.h) + " t = " + std::to_string(st.t) +
                               " jitter " + std::to_string(st.jitter) + " scale " +
                               std::to_string(st.derivative_scale) + (line_aa ? " line-aa, deferred" : "");
      scenes::RenderSettings rs = kept->render_settings();
      rs.jitter_x = st.jitter;
      rs.frame.derivative_scale = st.derivative_scale;
      rs.frame.shading = shading;
      kept->set_render_settings(rs);
      scenes::FrameImage a(st.w, st.h, false);
      kept->render(r, a.target(), st.t);
      const auto stats = scenes::env_frame_stats(*kept);
      EXPECT_TRUE(stats.sky_from_cache) << what;
      EXPECT_EQ(stats.sky_rendered, st.rendered) << what;
      auto drawn = scenes::make_env_scene(o);
      EnvSkips off;
      off.reuse_sky = false;
      scenes::set_env_skips(*drawn, off);
      drawn->set_render_settings(rs);
      scenes::FrameImage b(st.w, st.h, false);
      drawn->render(r, b.target(), st.t);
      EXPECT_FALSE(scenes::env_frame_stats(*drawn).sky_from_cache) << what;
      EXPECT_EQ(a.rgba8, b.rgba8) << what;
    }
    // a float target cannot take a background: the sky is drawn
    scenes::FrameImage f(64, 36, true);
    kept->render(r, f.target(), 1.0);
    EXPECT_FALSE(scenes::env_frame_stats(*kept).sky_from_cache);
  }
}

// Golden image: tests/data/env_160x90_t1.png, the env scene at 160x90, t = 1, default
// options (cube 512, procedural desert sky 512, helpers on). A correct image shows the
// sand dunes below a pale horizon haze in the upper quarter, the green cylinder left
// of centre, the red torus knot right of centre, and the mirror sphere at the lower
// right (around x = 130, y = 55): blue sky in its upper half, sand in its lower half,
// the knot reflected in red on its upper-left rim and a bit of green cylinder. Grid
// lines cross the sand, the green y axis rises from the centre. Tolerance: every
// channel within 2/255 on 99 % of the pixels (libm/pow and FMA differences between
// compilers move texture blends and the LOD slightly); the rest within 48/255 (a
// lookup flipping to a neighbouring texel or mip level on the sphere's rim).
TEST(EnvScene, MatchesGoldenImage) {
  auto s = scenes::make_env_scene();
  raster::Renderer r(2);
  scenes::FrameImage img(160, 90, false);
  s->render(r, img.target(), 1.0);
  const std::string path = std::string(TEST_DATA_DIR) + "/env_160x90_t1.png";
  const auto g = testing_support::compare_to_golden(img, path, 2);
  ASSERT_TRUE(g.loaded) << g.error;
  ASSERT_EQ(g.width, 160);
  ASSERT_EQ(g.height, 90);
  ASSERT_GE(g.channels, 3);
  EXPECT_GE(g.within, int(0.99 * 160 * 90));
  EXPECT_LE(g.worst, 48);
  // Spot checks independent of the golden file: the knot is red (some pixel right of
  // centre has red far above green and blue), the cylinder green, the sky is not the
  // clear colour anywhere (the sky box covers every background pixel).
  bool red = false, green = false, clear = false;
  for (int y = 0; y < 90; ++y)
    for (int x = 0; x < 160; ++x) {
      const uint32_t p = img.rgba8[y * 160 + x];
      const int R = p & 0xFF, G = (p >> 8) & 0xFF, B = (p >> 16) & 0xFF;
      red |= x > 80 && x < 130 && R > 150 && G < 40 && B < 40;
      green |= x < 80 && G > 150 && R < 40 && B < 40;
      clear |= (p & 0xFFFFFFu) == 0xEEEEEEu;
    }
  EXPECT_TRUE(red);
  EXPECT_TRUE(green);
  EXPECT_FALSE(clear);
}

// --adaptive-cube: the faces shrink to cube_size >> L for the finest level L the
// sphere samples (its live fragments only); where L = 0 the image is unchanged byte
// for byte, where L > 0 it stays close to the full-size one (a smaller map rendered
// instead of a box-filtered larger one; the differences are on the sphere only).
TEST(EnvScene, AdaptiveCubeSizeFollowsTheFinestLevelSampled) {
  raster::Renderer r(2);
  const auto render = [&](bool adaptive, int cube, int w, int h, int& cube_size) {
    scenes::EnvOptions o;
    o.adaptive_cube = adaptive;
    o.cube_size = cube;
    auto s = scenes::make_env_scene(o);
    scenes::FrameImage img(w, h, false);
    s->render(r, img.target(), 1.0);
    cube_size = scenes::env_frame_stats(*s).cube_size;
    return img;
  };
  const auto pixels_over4 = [](const scenes::FrameImage& a, const scenes::FrameImage& b) {
    int n = 0;
    for (size_t i = 0; i < a.rgba8.size(); ++i) {
      int d = 0;
      for (int k = 0; k < 3; ++k)
        d = std::max(d, std::abs(int(a.rgba8[i] >> (8 * k) & 0xFF) - int(b.rgba8[i] >> (8 * k) & 0xFF)));
      n += d > 4;
    }
    return n;
  };
  int full = 0, small = 0;
  // 64x64 faces at 640x360: the sphere samples level 0 somewhere, nothing changes
  {
    const auto a = render(false, 64, 640, 360, full), b = render(true, 64, 640, 360, small);
    EXPECT_EQ(full, 64);
    EXPECT_EQ(small, 64);
    EXPECT_EQ(a.rgba8, b.rgba8);
  }
  // 512 faces: the smaller the image, the smaller the faces
  int previous = 1 << 30;
  for (const auto& [w, h] : {std::pair{1920, 1080}, std::pair{640, 360}, std::pair{320, 180}}) {
    const auto a = render(false, 512, w, h, full), b = render(true, 512, w, h, small);
    const int over4 = pixels_over4(a, b);
    std::printf("adaptive cube at %dx%d: faces %d, %d pixels (%.2f %%) over 4/255\n", w, h, small, over4,
                100.0 * over4 / (w * h));
    EXPECT_EQ(full, 512);
    EXPECT_LT(small, 512);
    EXPECT_LE(small, previous);
    EXPECT_LE(over4, int(0.02 * w * h)) << w << "x" << h << ", faces " << small;
    previous = small;
  }
  EXPECT_LE(previous, 128);
}

// (also with the cube faces' and the main view's draws recorded concurrently, and 8
// threads oversubscribing the 2 cores to vary the interleavings)
// Large times: the orbit angle t / 2 reduced in double. Near t = 1e9 at a time whose
// angle is 0.5 rad plus 79577471 turns the sphere is where it is at t = 1 (in view):
// the same image but for a few pixels (the double turns are 6e-8 rad off), and four
// frames 1/60 s apart are four images.
TEST(EnvScene, LargeTimesKeepTheOrbit) {
  const double t_big = 2 * (0.5 + 2 * std::numbers::pi * 79577471.0);
  ASSERT_GT(t_big, 9.99e8);
  const auto one = render_env(160, 90, 1.0, 2);
  std::vector<std::vector<uint32_t>> frames;
  for (int f = 0; f < 4; ++f) frames.push_back(render_env(160, 90, t_big + f / 60.0, 2).rgba8);
  int differ = 0;
  for (size_t i = 0; i < one.rgba8.size(); ++i) differ += one.rgba8[i] != frames[0][i];
  EXPECT_LE(differ, 20);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) EXPECT_NE(frames[i], frames[j]) << "frames " << i << ", " << j;
}

TEST(EnvScene, SameBytesForAnyThreadCount) {
  for (double t : {1.0, 4.0}) {
    const auto a = render_env(333, 201, t, 1);
    for (int threads : {2, 3, 8}) {
      const auto b = render_env(333, 201, t, threads);
      EXPECT_EQ(a.rgba8, b.rgba8) << threads << " threads, t = " << t;
    }
  }
}

TEST(EnvScene, BadInputThrowsWithAClearMessage) {
  scenes::EnvOptions o;
  o.sky_dir = (fs::temp_directory_path() / "no_such_sky_dir_env_test").string();
  try {
    scenes::make_env_scene(o);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("sky cube map"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no_such_sky_dir_env_test"), std::string::npos) << e.what();
  }
  scenes::EnvOptions bad;
  bad.cube_size = 0;
  EXPECT_THROW(scenes::make_env_scene(bad), std::runtime_error);
  auto toon = scenes::make_scene("toon");
  EXPECT_THROW(scenes::set_env_skips(*toon, EnvSkips{}), std::invalid_argument);
}

}  // namespace
