// Scene parameters by key (params.h, registry.h): each kind of value parsed and
// refused, the ranges the scenes check, the scene document's round trip, and the
// command line's --set, --print-scene and --scene-file, including the one-plane
// scenes "texture", "normal" and "parallax".
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "raster/pipeline.h"
#include "scenes/bump.h"
#include "scenes/registry.h"
#include "scenes/toon.h"

namespace {

namespace fs = std::filesystem;
using cli_test::expect_rejected;
using cli_test::fresh_dir;
using cli_test::run;
using cli_test::slurp;

std::unique_ptr<scenes::SceneConfig> config_of(const std::string& scene) { return scenes::scene_type(scene).config(); }

/// The message of what f throws (std::exception), or "" if it does not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

/// Sets key on a fresh config of scene and validates it; the error message or "".
std::string set_error(const std::string& scene, const std::string& key, const std::string& value) {
  auto c = config_of(scene);
  return error_of([&] {
    scenes::set_param(*c, key, value);
    c->validate();
  });
}

/// The RGBA8 image of a scene config at t, 96x54, 2 threads.
std::vector<uint32_t> render(const scenes::SceneConfig& c, double t = 0.5, int w = 96, int h = 54) {
  std::vector<uint32_t> px(size_t(w) * h);
  std::vector<float> depth(px.size());
  raster::Renderer r(2);
  c.make()->render(r, raster::RenderTarget{w, h, px.data(), nullptr, depth.data()}, t);
  return px;
}

const std::vector<std::string> kCommonKeys = {
    "camera.position", "camera.target", "camera.up", "camera.fov", "camera.near",         "camera.far",
    "clear_color",     "helpers",       "mesh",      "mesh.fit",   "model.rotation_speed"};
const std::vector<std::string> kToonKeys = {"toon.light", "toon.thresholds", "toon.colors"};
const std::vector<std::string> kBumpKeys = {
    "bump.light_position", "bump.ambient",       "bump.diffuse", "bump.specular",   "bump.shininess",
    "bump.parallax_scale", "bump.parallax_bias", "bump.albedo",  "bump.normal_map", "bump.height_map"};
const std::vector<std::string> kEnvKeys = {"env.mix",       "env.base_color",   "env.light_direction",
                                           "env.cube_size", "env.orbit_radius", "env.sky"};

std::set<std::string> keys_of(const std::string& scene) {
  auto c = config_of(scene);
  std::set<std::string> keys;
  const scenes::ParamList list = c->params();
  for (const scenes::Param& p : list.params())
    if (!p.key.empty()) keys.insert(p.key);
  return keys;
}

TEST(SceneKeys, EachSceneHasTheLabKeysOfItsKindOnly) {
  const auto expect = [](const std::string& scene, const std::vector<std::vector<std::string>>& groups) {
    std::set<std::string> want;
    for (const auto& g : groups) want.insert(g.begin(), g.end());
    EXPECT_EQ(keys_of(scene), want) << scene;
  };
  expect("toon", {kCommonKeys, kToonKeys});
  for (const char* s : {"bump", "texture", "normal", "parallax"}) expect(s, {kCommonKeys, kBumpKeys});
  expect("env", {kCommonKeys, kEnvKeys});
}

TEST(SceneKeys, NumbersParseAndWrongTypesAreRefusedNamingTheKey) {
  auto c = config_of("toon");
  scenes::set_param(*c, "camera.fov", "60");
  scenes::set_param(*c, "camera.fov", "60.5");
  EXPECT_EQ(scenes::scene_document("toon", *c)["camera.fov"], 60.5);
  for (const char* bad : {"abc", "[60]", "\"60\"", "true", "NaN", "Infinity", "1e39", ""}) {
    const std::string e = set_error("toon", "camera.fov", bad);
    EXPECT_NE(e.find("camera.fov"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("number"), std::string::npos) << bad << ": " << e;
  }
}

TEST(SceneKeys, ArraysNeedTheirShape) {
  EXPECT_EQ(set_error("toon", "camera.position", "[0, 1, 5]"), "");
  for (const char* bad : {"[0, 1]", "[0, 1, 2, 3]", "5", "[0, \"a\", 1]", "[[0, 1, 2]]"}) {
    const std::string e = set_error("toon", "camera.position", bad);
    EXPECT_NE(e.find("camera.position takes an array of 3 numbers"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_EQ(set_error("toon", "toon.colors", "[[1,1,1,1],[0.5,0.5,0.5,1],[0.2,0.2,0.2,1],[0,0,0,1]]"), "");
  const std::string e = set_error("toon", "toon.colors", "[[1,1,1,1],[0.5,0.5,0.5,1],[0.2,0.2,0.2,1]]");
  EXPECT_NE(e.find("toon.colors takes an array of 4 arrays of 4 numbers"), std::string::npos) << e;
}

TEST(SceneKeys, WholeNumbersBooleansAndStrings) {
  EXPECT_EQ(set_error("env", "env.cube_size", "64"), "");
  EXPECT_EQ(set_error("env", "env.cube_size", "64.0"), "");  // a whole number written as a float
  EXPECT_NE(set_error("env", "env.cube_size", "64.5").find("env.cube_size takes a whole number"), std::string::npos);
  EXPECT_NE(set_error("env", "env.cube_size", "1e12").find("env.cube_size"), std::string::npos);
  EXPECT_EQ(set_error("toon", "helpers", "false"), "");
  EXPECT_NE(set_error("toon", "helpers", "0").find("helpers takes true or false"), std::string::npos);
  // a path need not be quoted; a quoted one is a JSON string
  auto c = config_of("bump");
  scenes::set_param(*c, "bump.albedo", "my bricks.png");
  EXPECT_EQ(scenes::scene_document("bump", *c)["bump.albedo"], "my bricks.png");
  scenes::set_param(*c, "bump.albedo", "\"q.png\"");
  EXPECT_EQ(scenes::scene_document("bump", *c)["bump.albedo"], "q.png");
}

TEST(SceneKeys, RangesAreCheckedNamingKeyAllowedAndGiven) {
  struct Case {
    const char *scene, *key, *value, *message;
  };
  for (const Case& k : std::vector<Case>{
           {"toon", "camera.fov", "0", "camera.fov must be in (0, 180), not 0"},
           {"toon", "camera.fov", "180", "camera.fov must be in (0, 180), not 180"},
           {"toon", "camera.near", "0", "camera.near must be > 0, not 0"},
           {"toon", "camera.far", "0.05", "camera.far must be > camera.near (0.1), not 0.05"},
           {"toon", "camera.up", "[0,0,0]", "camera.up must be a direction (not all zero), not [0, 0, 0]"},
           {"toon", "clear_color", "[1.5,0,0,1]", "clear_color must be in [0, 1], not 1.5"},
           {"toon", "toon.thresholds", "[0.3,0.6,0.8]", "toon.thresholds must be three descending numbers"},
           {"toon", "toon.thresholds", "[0.8,0.8,0.3]", "toon.thresholds must be three descending numbers"},
           {"toon", "toon.colors", "[[1,1,1,1],[2,0,0,1],[0,0,0,1],[0,0,0,1]]", "toon.colors must be in [0, 1]"},
           {"toon", "toon.light", "[0,0,0]", "toon.light must be a direction"},
           {"bump", "bump.shininess", "0", "bump.shininess must be in (0, 10000), not 0"},
           {"normal", "bump.ambient", "-0.5", "bump.ambient must be in [0, 1000], not -0.5"},
           {"env", "env.mix", "1.25", "env.mix must be in [0, 1], not 1.25"},
           {"env", "env.cube_size", "0", "env.cube_size (--cube-size) must be in 1..4096, not 0"},
           {"env", "env.orbit_radius", "-1", "env.orbit_radius must be in [0, 10000], not -1"},
           {"env", "env.sky", "/nonexistent/sky", "env.sky (--sky) '/nonexistent/sky': directory does not exist"},
           {"texture", "mesh", "/nonexistent.obj", "mesh (--mesh) '/nonexistent.obj': file does not exist"},
       }) {
    const std::string e = set_error(k.scene, k.key, k.value);
    EXPECT_NE(e.find(k.message), std::string::npos) << k.scene << " " << k.key << "=" << k.value << ": '" << e << "'";
  }
}

TEST(SceneKeys, UnknownKeysAreRefused) {
  EXPECT_NE(set_error("toon", "bump.ambient", "0.5").find("bump.ambient"), std::string::npos);
  EXPECT_NE(set_error("env", "camera.zoom", "2").find("camera.zoom"), std::string::npos);
}

TEST(SceneDocument, RoundTripGivesTheSameOptionsAndImage) {
  for (const std::string scene : {"toon", "bump", "env", "texture", "normal", "parallax"}) {
    auto changed = config_of(scene);
    // some keys moved off their defaults, including ones whose floats print inexactly
    scenes::set_param(*changed, "camera.position", "[0.1, 2.3, 14.7]");
    scenes::set_param(*changed, "camera.fov", "61.3");
    scenes::set_param(*changed, "clear_color", "[0.1, 0.2, 0.3, 1]");
    scenes::set_param(*changed, "model.rotation_speed", "[0.3, -0.7, 0.11]");
    if (scene == "env") scenes::set_param(*changed, "env.cube_size", "32");
    const nlohmann::ordered_json doc = scenes::scene_document(scene, *changed);
    EXPECT_EQ(doc["scene"], scene);
    // through text, as a file carries it
    const nlohmann::json read = nlohmann::json::parse(doc.dump(2));
    auto fresh = config_of(scene);
    scenes::apply_scene_document(*fresh, read, "test");
    EXPECT_EQ(scenes::scene_document(scene, *fresh), doc) << scene;
    EXPECT_EQ(render(*fresh), render(*changed)) << scene;
    // the defaults' document applied to the defaults changes nothing
    auto defaults = config_of(scene), again = config_of(scene);
    scenes::apply_scene_document(*again, nlohmann::json::parse(scenes::scene_document(scene, *defaults).dump()), "t");
    EXPECT_EQ(render(*again), render(*defaults)) << scene;
  }
}

TEST(SceneDocument, NestedObjectsNameTheSameKeys) {
  auto flat = config_of("toon"), nested = config_of("toon");
  scenes::apply_scene_document(*flat, nlohmann::json::parse(R"({"camera.fov": 50, "toon.light": [0, 1, 0]})"), "t");
  scenes::apply_scene_document(*nested,
                               nlohmann::json::parse(R"({"camera": {"fov": 50}, "toon": {"light": [0, 1, 0]}})"), "t");
  EXPECT_EQ(scenes::scene_document("toon", *flat), scenes::scene_document("toon", *nested));
  EXPECT_EQ(scenes::scene_document("toon", *flat)["camera.fov"], 50);
  const std::string e = error_of(
      [&] { scenes::apply_scene_document(*flat, nlohmann::json::parse(R"({"camera": {"zoom": 2}})"), "f.json"); });
  EXPECT_NE(e.find("f.json: the scene has no key 'camera.zoom'"), std::string::npos) << e;
}

TEST(SceneDocument, DefaultsAreTheLabsValues) {
  auto toon = config_of("toon");
  const auto t = scenes::scene_document("toon", *toon);
  EXPECT_EQ(t["camera.position"], nlohmann::json::parse("[0, 0, 5]"));
  EXPECT_EQ(t["camera.fov"], 75);
  EXPECT_EQ(t["toon.thresholds"], nlohmann::json::parse("[0.8, 0.6, 0.3]"));
  EXPECT_EQ(t["model.rotation_speed"], nlohmann::json::parse("[-0.5, 0.5, 0]"));
  EXPECT_EQ(t["clear_color"][3], 1);
  EXPECT_EQ(std::lround(t["clear_color"][0].get<double>() * 255), 0xEE);
  auto env = config_of("env");
  const auto e = scenes::scene_document("env", *env);
  EXPECT_EQ(e["env.mix"], 0.1);
  EXPECT_EQ(e["env.orbit_radius"], 25);
  EXPECT_EQ(e["env.cube_size"], 512);
  EXPECT_EQ(e["camera.position"], nlohmann::json::parse("[-10, 20, 30]"));
  auto bump = config_of("bump"), one = config_of("parallax");
  EXPECT_EQ(scenes::scene_document("bump", *bump)["camera.position"], nlohmann::json::parse("[0, 0, 40]"));
  EXPECT_EQ(scenes::scene_document("parallax", *one)["camera.position"], nlohmann::json::parse("[0, 0, 12]"));
  EXPECT_EQ(scenes::scene_document("parallax", *one)["bump.parallax_scale"], 0.04);
}

// The normal-mapped plane alone ("normal") is the bump scene's middle plane seen from
// (0, 0, 12): in a square frame the side planes are out of view.
TEST(OnePlaneScenes, NormalIsTheBumpScenesMiddlePlane) {
  auto normal = config_of("normal"), bump = config_of("bump");
  scenes::set_param(*bump, "camera.position", "[0, 0, 12]");
  EXPECT_EQ(render(*normal, 0.0, 64, 64), render(*bump, 0.0, 64, 64));
}

TEST(OnePlaneScenes, ThePlaneFillsMostOfTheFrameAndTheStepsDiffer) {
  std::vector<std::vector<uint32_t>> images;
  for (const char* s : {"texture", "normal", "parallax"}) {
    auto c = config_of(s);
    scenes::set_param(*c, "helpers", "false");
    images.push_back(render(*c, 0.0, 160, 90));
    // 15 x 15 of the 18.4 x 32.7 in view at distance 12: 82 % of the height, 37 % of the frame
    const std::vector<uint32_t>& img = images.back();
    const uint32_t clear = img[0];  // a corner: background
    size_t plane = 0, column = 0;
    for (uint32_t p : img) plane += p != clear;
    for (int y = 0; y < 90; ++y) column += img[size_t(y) * 160 + 80] != clear;
    EXPECT_GT(double(plane) / img.size(), 0.35) << s;
    EXPECT_GE(column, 72u) << s;
    EXPECT_EQ(c->make()->name(), s);
  }
  EXPECT_NE(images[0], images[1]);
  EXPECT_NE(images[1], images[2]);
}

// --parallax-lod analytic: the dependent lookups at uv's derivatives, a speed knob; it
// changes only the parallax plane, and other values are refused.
TEST(OnePlaneScenes, ParallaxLodKnob) {
  auto quad = config_of("parallax"), analytic = config_of("parallax"), normal = config_of("normal"),
       normal_analytic = config_of("normal");
  scenes::set_param(*analytic, "parallax-lod", "analytic");
  scenes::set_param(*normal_analytic, "parallax-lod", "analytic");
  EXPECT_NE(render(*quad, 0.0, 160, 90), render(*analytic, 0.0, 160, 90));
  EXPECT_EQ(render(*normal, 0.0, 160, 90), render(*normal_analytic, 0.0, 160, 90));
  EXPECT_NE(set_error("parallax", "parallax-lod", "fine").find("--parallax-lod must be quad or analytic, not 'fine'"),
            std::string::npos);
}

// ---- the command line ----

const char* const kSmall = "--width 64 --height 36 --threads 2";

TEST(SceneCli, PrintSceneIsOneDocumentWithEveryKey) {
  const fs::path d = fresh_dir("print_scene");
  for (const std::string scene : {"toon", "bump", "env", "texture", "normal", "parallax"}) {
    const auto r = run("--scene " + scene + " --print-scene", d);
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json doc = nlohmann::json::parse(r.out);
    EXPECT_EQ(doc["scene"], scene);
    for (const std::string& k : keys_of(scene)) EXPECT_TRUE(doc.contains(k)) << scene << ": " << k;
    EXPECT_TRUE(fs::is_empty(d));
  }
  // shorthands and --set show in the document
  const auto r = run("--scene env --cube-size 64 --set env.mix=0.5 --print-scene", d);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["env.cube_size"], 64);
  EXPECT_EQ(doc["env.mix"], 0.5);
}

TEST(SceneCli, ThePrintedDocumentRendersTheSameBytes) {
  const fs::path d = fresh_dir("scene_file");
  for (const std::string scene : {"toon", "normal", "env"}) {
    // knobs (--texture-size) are not in the document: given to both
    const std::string knob = scene == "env" ? " --texture-size 64" : "";
    const auto p = run("--scene " + scene + knob + (scene == "env" ? " --cube-size 32" : "") + " --print-scene", d);
    ASSERT_EQ(p.code, 0) << p.err;
    std::ofstream(d / "s.json") << p.out;
    ASSERT_EQ(run("--scene " + scene + knob + (scene == "env" ? " --cube-size 32 " : " ") + kSmall +
                      " --time 1.5 --out a.png",
                  d)
                  .code,
              0);
    // the file names the scene: no --scene needed
    const auto b = run("--scene-file s.json" + knob + " " + kSmall + " --time 1.5 --out b.png", d);
    ASSERT_EQ(b.code, 0) << b.err;
    EXPECT_EQ(slurp(d / "a.png"), slurp(d / "b.png")) << scene;
    fs::remove(d / "a.png"), fs::remove(d / "b.png"), fs::remove(d / "s.json");
  }
}

TEST(SceneCli, OverridesEqualToTheDefaultsGiveTheSameBytes) {
  const fs::path d = fresh_dir("defaults");
  ASSERT_EQ(run(std::string("--scene toon ") + kSmall + " --time 2 --out a.png", d).code, 0);
  const auto b = run(std::string("--scene toon ") + kSmall +
                         " --time 2 --set 'camera.position=[0,0,5]' --set camera.fov=75 --set 'toon.light=[1,1,1]'"
                         " --set 'toon.thresholds=[0.8,0.6,0.3]' --set 'model.rotation_speed=[-0.5,0.5,0]'"
                         " --set helpers=true --out b.png",
                     d);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(slurp(d / "a.png"), slurp(d / "b.png"));
  // a shorthand and its key are one parameter
  ASSERT_EQ(run(std::string("--scene env --cube-size 32 --texture-size 64 ") + kSmall + " --out c.png", d).code, 0);
  ASSERT_EQ(run(std::string("--scene env --set env.cube_size=32 --texture-size 64 ") + kSmall + " --out e.png", d).code,
            0);
  EXPECT_EQ(slurp(d / "c.png"), slurp(d / "e.png"));
  // and a changed key changes the image
  ASSERT_EQ(run(std::string("--scene toon ") + kSmall + " --time 2 --set camera.fov=60 --out f.png", d).code, 0);
  EXPECT_NE(slurp(d / "a.png"), slurp(d / "f.png"));
}

TEST(SceneCli, BadKeysAndFilesExitWithOneLineAndWriteNothing) {
  const fs::path d = fresh_dir("bad_keys");
  const std::string out = std::string(kSmall) + " --out x.png";
  expect_rejected("--scene toon --set bump.ambient=0.5 " + out, "--set bump.ambient: --scene toon has no such key", d);
  expect_rejected("--scene toon --set camera.fov " + out, "--set takes KEY=VALUE", d);
  expect_rejected("--scene toon --set camera.fov=abc " + out, "camera.fov takes a number, not 'abc'", d);
  expect_rejected("--scene toon --set camera.fov=NaN " + out, "camera.fov takes a number", d);
  expect_rejected("--scene toon --set camera.fov=200 " + out, "camera.fov must be in (0, 180), not 200", d);
  expect_rejected("--scene toon --set 'toon.thresholds=[0.3,0.6,0.8]' " + out, "toon.thresholds must be", d);
  expect_rejected("--scene env --set env.cube_size=0.5 " + out, "env.cube_size takes a whole number", d);
  expect_rejected("--scene toon --scene-file /nonexistent.json " + out, "file does not exist", d);
  const fs::path files = fresh_dir("bad_key_files");
  std::ofstream(files / "broken.json") << "{\"camera.fov\": ";
  std::ofstream(files / "list.json") << "[1, 2]";
  std::ofstream(files / "bump.json") << R"({"scene": "bump", "bump.ambient": 0.3})";
  std::ofstream(files / "wrong.json") << R"({"camera.fov": "wide"})";
  expect_rejected("--scene-file " + (files / "broken.json").string() + " " + out, "not valid JSON", d);
  expect_rejected("--scene-file " + (files / "list.json").string() + " " + out, "not a JSON object", d);
  expect_rejected("--scene toon --scene-file " + (files / "bump.json").string() + " " + out,
                  "is for scene 'bump', not --scene toon", d);
  expect_rejected("--scene-file " + (files / "wrong.json").string() + " " + out, "camera.fov takes a number", d);
  expect_rejected("--print-scene --width 64", "--width does not apply to --print-scene", d);
}

}  // namespace
