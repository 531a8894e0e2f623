// Tests of the scene registry (scenes/registry.h) and of the command line's scene
// parameters taken from it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>

#include "scenes/env.h"
#include "scenes/output.h"
#include "scenes/registry.h"

namespace {

TEST(SceneRegistry, NamesAreUniqueAndToonIsTheDefault) {
  const auto names = scenes::scene_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "toon");
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (const auto& t : scenes::scene_types()) EXPECT_FALSE(t.description.empty()) << t.name;
}

TEST(SceneRegistry, EveryParameterIsNamedOnceAndHasHelp) {
  for (const auto& t : scenes::scene_types()) {
    const auto config = t.config();
    const scenes::ParamList list = config->params();
    std::set<std::string> names, keys;
    for (const scenes::Param& p : list.params()) {
      EXPECT_FALSE(p.key.empty() && p.name.empty()) << t.name << ": a parameter with neither key nor option";
      if (!p.name.empty()) EXPECT_TRUE(names.insert(p.name).second) << t.name << ": --" << p.name << " twice";
      if (!p.key.empty()) EXPECT_TRUE(keys.insert(p.key).second) << t.name << ": " << p.key << " twice";
      EXPECT_FALSE(p.help.empty()) << t.name << ": " << p.label();
      EXPECT_EQ(p.name.find_first_of(" =_."), std::string::npos) << p.name;
      // keys: lower_snake words joined by '.'
      EXPECT_EQ(p.key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_."), std::string::npos) << p.key;
    }
  }
}

// Every registered scene renders through make_scene, and the same name twice gives
// the same bytes.
TEST(SceneRegistry, EverySceneRenders) {
  raster::Renderer r(2);
  for (const auto& name : scenes::scene_names()) {
    scenes::FrameImage a(96, 54, false), b(96, 54, false);
    scenes::make_scene(name, {{"texture-size", "64"}, {"cube-size", "32"}}, true)->render(r, a.target(), 1.0);
    scenes::make_scene(name, {{"texture-size", "64"}, {"cube-size", "32"}}, true)->render(r, b.target(), 1.0);
    EXPECT_EQ(a.rgba8, b.rgba8) << name;
    EXPECT_EQ(scenes::make_scene(name)->name(), name);
  }
  EXPECT_THROW(scenes::make_scene("nope"), std::invalid_argument);
}

TEST(SceneRegistry, ParametersSetByNameReachTheOptions) {
  auto c = scenes::scene_type("env").config();
  scenes::set_param(*c, "cube-size", "64");
  scenes::set_param(*c, "no-sky-reuse", "");
  scenes::set_param(*c, "no-helpers", "false");
  scenes::set_param(*c, "filter", "bilinear");
  const auto& o = static_cast<scenes::ConfigOf<scenes::EnvOptions>&>(*c).options;
  EXPECT_EQ(o.cube_size, 64);
  EXPECT_FALSE(o.skips.reuse_sky);  // a "no-" flag clears its field
  EXPECT_TRUE(o.helpers);           // "false": the flag not given
  EXPECT_EQ(o.filter, "bilinear");
  EXPECT_THROW(scenes::set_param(*c, "albedo", "x.png"), std::invalid_argument);  // bump's
  EXPECT_THROW(scenes::set_param(*c, "cube-size", "12x"), std::invalid_argument);
  EXPECT_THROW(scenes::set_param(*c, "line-aa", "yes"), std::invalid_argument);
  EXPECT_THROW(scenes::make_scene("toon", {{"cube-size", "64"}}), std::invalid_argument);
  EXPECT_NO_THROW(scenes::make_scene("toon", {{"cube-size", "64"}}, true));
}

// The command line: an option of another scene is an error naming the scenes that
// have it; nothing is written.
TEST(SceneRegistry, CliRejectsAnOptionTheSceneDoesNotHave) {
  const std::string out = ::testing::TempDir() + "registry_cli_toon.png";
  std::remove(out.c_str());
  const std::string cmd = std::string(RASTER_RENDER_EXE) +
                          " --scene toon --width 32 --height 18 --cube-size 64 --out " + out + " 2> " + out + ".err";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  FILE* f = std::fopen((out + ".err").c_str(), "r");
  ASSERT_NE(f, nullptr);
  char line[512] = {};
  ASSERT_NE(std::fgets(line, sizeof line, f), nullptr);
  std::fclose(f);
  EXPECT_NE(std::string(line).find("--cube-size does not apply to --scene toon (only to env)"), std::string::npos)
      << line;
  EXPECT_EQ(std::fopen(out.c_str(), "r"), nullptr);
  std::remove((out + ".err").c_str());
}

}  // namespace
