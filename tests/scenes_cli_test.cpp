// The command line (raster-render) as a render farm and a script use it: frame
// ranges and output name patterns, a frame rendered alone being the same bytes as
// inside a sequence, --stats' JSON, --version, --list-scenes, --quiet, the summary
// line, and options that do not apply to the chosen mode.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "lanes/lanes.h"
#include "scenes/output.h"
#include "scenes/registry.h"

namespace {

namespace fs = std::filesystem;

using cli_test::CliResult;
using cli_test::expect_rejected;
using cli_test::fresh_dir;
using cli_test::lines;
using cli_test::run;
using cli_test::slurp;

/// The names in d, sorted.
std::vector<std::string> files(const fs::path& d) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(d)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

const char* const kSmall = "--width 64 --height 36 --threads 2";

// Every run of '#' is a zero-padded frame number; one %d, %Nd or %0Nd conversion;
// %% is a literal '%'; other conversions and a second %d are errors.
TEST(CliPatterns, HashRunsAndPrintfConversions) {
  EXPECT_EQ(scenes::frame_path("f_###.png", 7), "f_007.png");
  EXPECT_EQ(scenes::frame_path("f_#.png", 123), "f_123.png");
  EXPECT_EQ(scenes::frame_path("a##/f_####.png", 12), "a12/f_0012.png");
  EXPECT_EQ(scenes::frame_path("f_%04d.png", 5), "f_0005.png");
  EXPECT_EQ(scenes::frame_path("f_%d.png", 42), "f_42.png");
  EXPECT_EQ(scenes::frame_path("f_%3d.png", 4), "f_  4.png");
  EXPECT_EQ(scenes::frame_path("100%%_%02d.exr", 3), "100%_03.exr");
  EXPECT_EQ(scenes::frame_path("plain.png", 3), "plain.png");
  EXPECT_EQ(scenes::frame_fields("plain.png"), 0);
  EXPECT_EQ(scenes::frame_fields("100%%.png"), 0);
  EXPECT_EQ(scenes::frame_fields("a##_b###.png"), 2);
  EXPECT_EQ(scenes::frame_fields("f_%04d.png"), 1);
  for (const char* bad : {"f_%s.png", "f_%.png", "f_%x.png", "f_%-4d.png", "f_%.png%", "f_%100d.png"})
    EXPECT_THROW(scenes::frame_fields(bad), std::invalid_argument) << bad;
  try {
    scenes::frame_path("f_%d_%d.png", 1);
    ADD_FAILURE() << "two %d accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than one %d"), std::string::npos) << e.what();
  }
  try {
    scenes::frame_fields("f_%s.png");
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "output 'f_%s.png': '%s' is not a frame number (use %d, %04d, a run of '#', or %% for a literal '%')");
  }
}

// The same through the command line: the files named, a bad pattern rejected.
TEST(CliPatterns, WrittenNames) {
  const fs::path d = fresh_dir("patterns");
  ASSERT_EQ(run(std::string(kSmall) + " --frames 2 --out 'a_##_b_###.png'", d).code, 0);
  ASSERT_EQ(run(std::string(kSmall) + " --frames 2 --out 'c_%04d.png'", d).code, 0);
  ASSERT_EQ(run(std::string(kSmall) + " --frames 2 --out 'd_%d.png'", d).code, 0);
  EXPECT_EQ(files(d), (std::vector<std::string>{"a_00_b_000.png", "a_01_b_001.png", "c_0000.png", "c_0001.png",
                                                "d_0.png", "d_1.png"}));
  const fs::path e = fresh_dir("patterns_bad");
  expect_rejected(std::string(kSmall) + " --out 'f_%s.png'", "'%s' is not a frame number", e);
  expect_rejected(std::string(kSmall) + " --frames 2 --out 'f_%d_%02d.png'", "more than one %d conversion", e);
  fs::remove_all(d);
  fs::remove_all(e);
}

// A range is numbered by its frame numbers: 3, 5, 7 of --frame-start 3 --frame-end 8
// --frame-step 2; --frames N by 0..N-1.
TEST(CliRanges, NumberedByFrame) {
  const fs::path d = fresh_dir("range");
  const CliResult r = run(std::string(kSmall) + " --frame-start 3 --frame-end 8 --frame-step 2 --out f_###.png", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files(d), (std::vector<std::string>{"f_003.png", "f_005.png", "f_007.png"}));
  fs::remove_all(d);
}

// A frame rendered alone is the same bytes as inside a sequence (--frames, a range)
// and as the same time given by --time, in every scene: no state carried from frame
// to frame (env's kept sky and cube map) changes a frame.
TEST(CliRanges, FrameAloneIsTheSameBytesAsInASequence) {
  for (const std::string scene : {"toon", "bump", "env"}) {
    const fs::path d = fresh_dir("alone_" + scene);
    const std::string base = std::string(kSmall) + " --scene " + scene + (scene == "env" ? " --cube-size 64" : "");
    char t4[64];
    std::snprintf(t4, sizeof t4, "%.17g", 4 / 60.0);
    for (const std::string& args :
         {base + " --frames 5 --out n_#.png", base + " --frame-start 3 --frame-end 5 --out r_#.png",
          base + " --frame-start 4 --frame-end 4 --out a_#.png", base + " --time " + t4 + " --out t.png"}) {
      const CliResult r = run(args, d);
      ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    }
    const std::string alone = slurp(d / "a_4.png");
    ASSERT_FALSE(alone.empty()) << scene;
    EXPECT_TRUE(slurp(d / "n_4.png") == alone) << scene << ": frame 4 of --frames 5 differs";
    EXPECT_TRUE(slurp(d / "r_4.png") == alone) << scene << ": frame 4 of 3..5 differs";
    EXPECT_TRUE(slurp(d / "t.png") == alone) << scene << ": --time 4/60 differs";
    // the frames do differ (bump is a still scene)
    if (scene != "bump") {
      EXPECT_FALSE(slurp(d / "r_3.png") == alone) << scene << ": frames 3 and 4 are the same";
    }
    fs::remove_all(d);
  }
}

// More than one frame needs a numbered --out (or --stats); --frames and a range
// exclude each other; a range needs both ends.
TEST(CliRanges, SequenceErrors) {
  const fs::path d = fresh_dir("seqerr");
  expect_rejected(std::string(kSmall) + " --frames 3 --out x.png",
                  "--frames 3 renders 3 frames: --out 'x.png' needs a frame number ('#' or %d", d);
  expect_rejected(std::string(kSmall) + " --frames 2", "needs a frame number", d);  // the default toon.png
  expect_rejected(std::string(kSmall) + " --frame-start 0 --frame-end 1 --out x.png",
                  "--frame-start 0 --frame-end 1 renders 2 frames", d);
  expect_rejected(std::string(kSmall) + " --frames 3 --frame-start 0 --frame-end 2 --out f_#.png",
                  "--frames does not apply with --frame-start/--frame-end", d);
  expect_rejected(std::string(kSmall) + " --frame-start 2 --out f_#.png", "--frame-start needs --frame-end", d);
  expect_rejected(std::string(kSmall) + " --frame-end 2 --out f_#.png", "--frame-end needs --frame-start", d);
  expect_rejected(std::string(kSmall) + " --frame-start 5 --frame-end 2 --out f_#.png",
                  "--frame-end (2) must be >= --frame-start (5)", d);
  expect_rejected(std::string(kSmall) + " --frame-start 0 --frame-end 2 --frame-step 0 --out f_#.png",
                  "--frame-step must be at least 1", d);
  expect_rejected(std::string(kSmall) + " --frame-start -1 --frame-end 2 --out f_#.png", "--frame-start must be >= 0",
                  d);
  expect_rejected(std::string(kSmall) + " --fps 0 --out x.png", "--fps must be a finite number > 0", d);
  // frame times beyond 1e9 s, by --time or by the last frame (a tiny --fps)
  expect_rejected(std::string(kSmall) + " --time 2e9 --out x.png", "--time must be at most 1e9 s (the range in", d);
  expect_rejected(
      std::string(kSmall) + " --time 1e9 --frames 2 --out f_#.png",
      "frame 1 of --frames 2 is at t = --time + 1 / --fps = 1000000000.01667 s: frame times must be at most 1e9 s", d);
  expect_rejected(std::string(kSmall) + " --frame-start 0 --frame-end 1 --fps 1e-300 --out f_#.png",
                  "= 1e+300 s: frame times must be at most 1e9 s", d);
  fs::remove_all(d);
}

// --stats: no image without --out; the first frame only where --out names one file;
// every frame where it numbers them.
TEST(CliStats, WritesAsOutSays) {
  const fs::path d = fresh_dir("stats");
  CliResult r = run(std::string(kSmall) + " --frames 3 --stats", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_empty(d));
  EXPECT_EQ(lines(r.out), 1) << r.out;
  r = run(std::string(kSmall) + " --frames 3 --stats --out one.png", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files(d), std::vector<std::string>{"one.png"});
  r = run(std::string(kSmall) + " --frame-start 1 --frame-end 2 --stats --out f_#.png", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files(d), (std::vector<std::string>{"f_1.png", "f_2.png", "one.png"}));
  fs::remove_all(d);
}

// --stats' line is JSON (nlohmann parses it) with the whole configuration beside the
// figures, the scene's parameters with their values.
TEST(CliStats, JsonCarriesTheConfiguration) {
  const fs::path d = fresh_dir("statsjson");
  const CliResult r =
      run("--scene env --width 64 --height 36 --threads 1 --cube-size 32 --fast-pow --spp 4 --adaptive "
          "--adaptive-threshold 9 --shading forward --frame-start 2 --frame-end 4 --stats --quiet",
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(lines(r.out), 1) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("scene"), "env");
  EXPECT_EQ(j.at("width"), 64);
  EXPECT_EQ(j.at("height"), 36);
  EXPECT_EQ(j.at("threads"), 1);
  EXPECT_EQ(j.at("frames"), 3);
  EXPECT_EQ(j.at("frame_start"), 2);
  EXPECT_EQ(j.at("frame_end"), 4);
  EXPECT_EQ(j.at("frame_step"), 1);
  EXPECT_EQ(j.at("fps"), 60.0);
  EXPECT_EQ(j.at("spp"), 4);
  EXPECT_EQ(j.at("quality"), "seed");
  EXPECT_EQ(j.at("adaptive"), true);
  EXPECT_EQ(j.at("adaptive_threshold"), 9);
  EXPECT_EQ(j.at("shading"), "forward");
  const nlohmann::json& p = j.at("params");
  EXPECT_EQ(p.at("env.cube_size"), 32);  // a key, given by its shorthand --cube-size
  EXPECT_EQ(p.at("fast-pow"), true);
  EXPECT_EQ(p.at("fast-rsqrt"), false);
  EXPECT_EQ(p.at("filter"), "trilinear");
  // every parameter of the scene, and no other scene's
  std::set<std::string> names;
  for (auto it = p.begin(); it != p.end(); ++it) names.insert(it.key());
  std::set<std::string> expected;
  auto config = scenes::scene_type("env").config();
  const scenes::ParamList list = config->params();
  for (const scenes::Param& q : list.params()) expected.insert(q.key.empty() ? q.name : q.key);
  EXPECT_EQ(names, expected);
  for (const char* key : {"version", "commit", "simd_arch", "isa"})
    EXPECT_TRUE(j.at(key).is_string() && !j.at(key).get<std::string>().empty()) << key;
  EXPECT_EQ(j.at("lanes"), lanes::kLanes);
  for (const char* key : {"ms_median", "ms_min", "ms_max"}) {
    ASSERT_TRUE(j.at(key).is_number()) << key;
    EXPECT_GE(j.at(key).get<double>(), 0.0) << key;
  }
  EXPECT_LE(j.at("ms_min").get<double>(), j.at("ms_median").get<double>());
  EXPECT_LE(j.at("ms_median").get<double>(), j.at("ms_max").get<double>());
  EXPECT_TRUE(fs::is_empty(d));
  fs::remove_all(d);
}

// --version: version, commit, lanes and ISA; --list-scenes: each scene and its
// description; both print and exit beside any other option.
TEST(CliInfo, VersionAndListScenes) {
  const fs::path d = fresh_dir("info");
  CliResult r = run("--version --width 10 --out x.png", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("raster-render " RASTER_TEST_VERSION " (commit ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(std::to_string(lanes::kLanes) + " lanes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("xsimd::"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  r = run("--list-scenes", d);
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  size_t k = 0;
  for (; std::getline(in, line); ++k) {
    ASSERT_LT(k, scenes::scene_types().size()) << r.out;
    const scenes::SceneType& t = scenes::scene_types()[k];
    EXPECT_EQ(line.rfind(t.name + " ", 0), 0u) << line;
    EXPECT_FALSE(t.description.empty());
    EXPECT_NE(line.find(t.description), std::string::npos) << line;
  }
  EXPECT_EQ(k, scenes::scene_types().size());
  EXPECT_TRUE(fs::is_empty(d));
  fs::remove_all(d);
}

// A render says what it wrote in one stderr line; --quiet says nothing.
TEST(CliInfo, SummaryLineAndQuiet) {
  const fs::path d = fresh_dir("summary");
  CliResult r = run(std::string(kSmall) + " --out one.png", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("raster-render: wrote one.png (1 frame, ", 0), 0u) << r.err;
  r = run(std::string(kSmall) + " --frame-start 2 --frame-end 4 --out f_%02d.png", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("raster-render: wrote f_02.png .. f_04.png (3 frames, ", 0), 0u) << r.err;
  r = run(std::string(kSmall) + " --frames 2 --stats", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("raster-render: rendered 2 frames, no image written (", 0), 0u) << r.err;
  for (const char* args :
       {" --out q.png --quiet", " --frames 3 --out q_#.png --quiet", " --frames 2 --stats --quiet"}) {
    r = run(std::string(kSmall) + args, d);
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    EXPECT_TRUE(r.err.empty()) << args << ": " << r.err;
  }
  EXPECT_TRUE(fs::exists(d / "q.png") && fs::exists(d / "q_2.png"));
  // errors still reach stderr
  const CliResult e = run("--quiet --width 0 --out z.png", d);
  EXPECT_NE(e.code, 0);
  EXPECT_EQ(lines(e.err), 1) << e.err;
  fs::remove_all(d);
}

// Options that do not apply to the chosen mode are one-line errors, not ignored.
TEST(CliModes, InapplicableOptionsAreErrors) {
  const fs::path d = fresh_dir("modes");
  const fs::path img = fs::temp_directory_path() / ("rr_cli_modes_img_" + std::to_string(::getpid()) + ".png");
  ASSERT_EQ(run("--width 16 --height 16 --quiet --out " + img.string()).code, 0);
  const std::string cmp = " --compare " + img.string() + " " + img.string();
  expect_rejected(cmp + " --width 10", "raster-render: --width does not apply to --compare", d);
  expect_rejected(cmp + " --cube-size 64", "--cube-size does not apply to --compare", d);
  expect_rejected(cmp + " --out x.png", "--out does not apply to --compare", d);
  expect_rejected(cmp + " --dump-textures tex", "--dump-textures does not apply to --compare", d);
  expect_rejected("--dump-textures tex --width 10", "--width does not apply to --dump-textures", d);
  expect_rejected("--dump-textures tex --out x.png", "--out does not apply to --dump-textures", d);
  expect_rejected("--dump-textures tex --scene env", "--scene does not apply to --dump-textures", d);
  expect_rejected("--dump-textures tex --stats", "--stats does not apply to --dump-textures", d);
  expect_rejected(std::string(kSmall) + " --adaptive-threshold 8 --out x.png",
                  "--adaptive-threshold does not apply without --adaptive", d);
  expect_rejected(std::string(kSmall) + " --frame-step 2 --out f_#.png",
                  "--frame-step does not apply without --frame-start/--frame-end", d);
  // what does apply: --compare with --quiet, --dump-textures with scene parameters
  const CliResult c = run(cmp + " --quiet", d);
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("\"psnr\":\"inf\""), std::string::npos) << c.out;
  const CliResult t = run("--dump-textures tex --texture-size 16 --cube-size 64 --no-helpers --quiet", d);
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_TRUE(fs::exists(d / "tex" / "albedo.png"));
  fs::remove(img);
  fs::remove_all(d);
}

}  // namespace
