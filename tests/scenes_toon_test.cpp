// The toon scene end to end: golden image, determinism across thread counts,
// the command-line contract and its errors.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

#include "golden.h"
#include "scenes/camera.h"
#include "scenes/output.h"
#include "scenes/registry.h"
#include "scenes/scene.h"

namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code;
  std::string out, err;
};

// Runs raster-render with the given arguments, capturing stdout and stderr.
CliResult run(const std::string& args) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path();
  const std::string o = (dir / ("rr_out_" + std::to_string(getpid()) + "_" + std::to_string(n))).string();
  const std::string e = (dir / ("rr_err_" + std::to_string(getpid()) + "_" + std::to_string(n++))).string();
  const std::string cmd = std::string(RASTER_RENDER_EXE) + " " + args + " >" + o + " 2>" + e + " </dev/null";
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o), slurp(e)};
  fs::remove(o);
  fs::remove(e);
  return r;
}

fs::path tmpdir() {
  const fs::path d = fs::temp_directory_path() / ("rr_test_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

scenes::FrameImage render_scene(const std::string& name, int w, int h, double t, int threads, bool helpers = true) {
  auto s = scenes::make_scene(name, {{"no-helpers", helpers ? "false" : "true"}});
  raster::Renderer r(threads);
  scenes::FrameImage img(w, h, false);
  s->render(r, img.target(), t);
  return img;
}

// Golden image: tests/data/toon_160x90_t1.png, the toon scene at 160x90, t = 1,
// helpers on. A correct image shows the torus tilted about x and y, light blue
// (0.8, 0.8, 1.0) on the upper-right-facing side, three darker bands towards the
// lower left, the clear colour 0xEEEEEE in the hole and around, the red x axis
// running right from the centre along row 45, the green y axis up from the
// centre, and the pink grid centre line on the horizon. Tolerance: every channel
// within 1/255 on 99.5 % of the pixels (float contraction and libm differences
// between compilers), none off by more than a band step elsewhere.
TEST(ToonScene, MatchesGoldenImage) {
  const auto img = render_scene("toon", 160, 90, 1.0, 2);
  const auto g = testing_support::compare_to_golden(img, std::string(TEST_DATA_DIR) + "/toon_160x90_t1.png", 1);
  ASSERT_TRUE(g.loaded) << g.error;
  ASSERT_EQ(g.width, 160);
  ASSERT_EQ(g.height, 90);
  ASSERT_GE(g.channels, 3);
  EXPECT_GE(g.within, int(0.995 * 160 * 90));
  // Spot checks that do not depend on the golden file.
  const uint32_t clear = 0xFFEEEEEEu;
  EXPECT_EQ(img.rgba8[5 * 160 + 5], clear);  // top-left corner: background
  // The x axis runs right of the centre on the horizon row: red 255, blue 0.
  const uint32_t axis = img.rgba8[45 * 160 + 150] | img.rgba8[44 * 160 + 150];
  EXPECT_EQ(axis & 0xFF, 0xFFu);
  // The hole of the torus at the centre shows the background (or the axes).
  EXPECT_EQ(img.rgba8[40 * 160 + 85], clear);
}

TEST(ToonScene, SameBytesForAnyThreadCount) {
  const auto a = render_scene("toon", 333, 201, 0.7, 1);
  for (int threads : {2, 3, 8}) {
    const auto b = render_scene("toon", 333, 201, 0.7, threads);
    EXPECT_EQ(a.rgba8, b.rgba8) << threads << " threads";
  }
}

// Large times: four frames 1/60 s apart at t = 1e7 and just below 1e9 are four
// different images (a float angle would make them one), and t = 1e9 shows the angle
// of its exact reduction: the same image as t0 = 2 r + 4 pi, r = reduce_angle(5e8),
// a time whose half is r plus one turn (it goes through reduce_angle too, so the
// angles agree to an ulp; at most a few pixels may flip on a rounding).
TEST(ToonScene, LargeTimesKeepFramesDistinctAndExact) {
  for (double t0 : {1e7, 1e9 - 0.1}) {
    std::vector<std::vector<uint32_t>> frames;
    for (int f = 0; f < 4; ++f) frames.push_back(render_scene("toon", 96, 54, t0 + f / 60.0, 2).rgba8);
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) EXPECT_NE(frames[i], frames[j]) << "t = " << t0 << ": frames " << i << ", " << j;
  }
  const double r = scenes::reduce_angle(0.5 * 1e9);
  const auto big = render_scene("toon", 96, 54, 1e9, 2);
  const auto small = render_scene("toon", 96, 54, 2 * r + 4 * std::numbers::pi, 2);
  int differ = 0;
  for (size_t i = 0; i < big.rgba8.size(); ++i) differ += big.rgba8[i] != small.rgba8[i];
  EXPECT_LE(differ, 3);
  // and not the image of another angle: 0.1 s earlier differs in many pixels
  const auto later = render_scene("toon", 96, 54, 1e9 - 0.1, 2);
  int moved = 0;
  for (size_t i = 0; i < big.rgba8.size(); ++i) moved += big.rgba8[i] != later.rgba8[i];
  EXPECT_GT(moved, 20);
}

TEST(ToonScene, CliOutputIdenticalForThreads1238) {
  const fs::path d = tmpdir();
  std::vector<std::vector<unsigned char>> files;
  for (int t : {1, 2, 3, 8}) {
    const fs::path p = d / ("toon_t" + std::to_string(t) + ".png");
    const CliResult r =
        run("--scene toon --width 320 --height 180 --time 1.0 --threads " + std::to_string(t) + " --out " + p.string());
    ASSERT_EQ(r.code, 0) << r.err;
    OIIO::ImageBuf b(p.string());
    ASSERT_TRUE(b.read(0, 0, true, OIIO::TypeDesc::UINT8));
    std::vector<unsigned char> px(320 * 180 * 4);
    b.get_pixels(OIIO::ROI(0, 320, 0, 180, 0, 1, 0, 4), OIIO::TypeDesc::UINT8, px.data());
    files.push_back(px);
  }
  for (size_t i = 1; i < files.size(); ++i) EXPECT_EQ(files[i], files[0]);
}

TEST(ToonScene, StatsPrintsOneJsonLine) {
  const fs::path d = tmpdir();
  const CliResult r = run("--scene toon --width 64 --height 48 --frames 3 --warmup 1 --stats --threads 2 --out " +
                          (d / "s.png").string());
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  for (const char* key : {"\"scene\":\"toon\"", "\"width\":64", "\"height\":48", "\"threads\":2", "\"frames\":3",
                          "\"ms_median\":", "\"ms_min\":", "\"ms_max\":"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " in " << r.out;
}

TEST(ToonScene, FramePatternWritesEveryFrame) {
  const fs::path d = tmpdir() / "seq";
  fs::create_directories(d);
  const CliResult r = run("--width 32 --height 32 --frames 3 --out " + (d / "frame_####.png").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "frame_0000.png"));
  EXPECT_TRUE(fs::exists(d / "frame_0001.png"));
  EXPECT_TRUE(fs::exists(d / "frame_0002.png"));
  EXPECT_FALSE(fs::exists(d / "frame_0003.png"));
}

TEST(ToonScene, ExrHoldsFloatColourAndDepth) {
  const fs::path p = tmpdir() / "toon.exr";
  const CliResult r = run("--width 64 --height 36 --time 1 --out " + p.string());
  ASSERT_EQ(r.code, 0) << r.err;
  OIIO::ImageBuf b(p.string());
  ASSERT_TRUE(b.read(0, 0, true, OIIO::TypeDesc::FLOAT));
  ASSERT_EQ(b.spec().nchannels, 5);
  EXPECT_EQ(b.spec().channelnames[4], "Z");
  // Background: clear colour and Z +infinity (no surface); the nearest pixel (the grid
  // reaches towards the camera) lies between the near plane and the torus's centre.
  EXPECT_NEAR(b.getchannel(1, 1, 0, 0), 0xEE / 255.f, 1e-6f);
  EXPECT_EQ(b.getchannel(1, 1, 0, 4), std::numeric_limits<float>::infinity());
  float zmin = std::numeric_limits<float>::infinity();
  for (int y = 0; y < 36; ++y)
    for (int x = 0; x < 64; ++x) zmin = std::min(zmin, b.getchannel(x, y, 0, 4));
  EXPECT_GE(zmin, 0.1f);
  EXPECT_LT(zmin, 5.f);
}

// Bad input: a one-line message, a non-zero exit, no output file.
void expect_error(const std::string& args, const std::string& needle, const fs::path& out) {
  const CliResult r = run(args + " --out " + out.string());
  EXPECT_NE(r.code, 0) << args;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << " -> " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out)) << args;
  // No temporary file left behind either.
  if (fs::is_directory(out.parent_path())) {
    for (const auto& e : fs::directory_iterator(out.parent_path())) {
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
  }
}

TEST(ToonScene, BadInputIsReportedWithoutOutput) {
  const fs::path d = tmpdir() / "bad";
  fs::remove_all(d);
  fs::create_directories(d);
  const fs::path out = d / "x.png";
  expect_error("--scene nosuch", "unknown scene", out);
  expect_error("--width 0", "out of range", out);
  expect_error("--adaptive", "--adaptive needs --spp", out);
  expect_error("--spp 4 --adaptive --adaptive-threshold 511", "--adaptive-threshold must be", out);
  expect_error("--height 100000", "out of range", out);
  expect_error("--time -1", "--time", out);
  expect_error("--time nan", "--time", out);
  expect_error("--time 1e308", "--time must be at most 1e9 s", out);
  expect_error("--frames 0", "--frames", out);
  expect_error("--bogus-option", "bogus", out);
  expect_error("--width abc", "width", out);
  expect_error("", "unknown extension", d / "x.bmpx");
  expect_error("", "does not exist", d / "missing" / "x.png");
}

}  // namespace
