// The user's mesh in the scenes (--mesh, the "mesh" and "mesh.fit" keys): a scene's
// own object written to a file and read back renders as the built-in one; uvs are
// required where a scene samples textures; bad files are refused with one line and
// nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "metrics/compare.h"
#include "raster/pipeline.h"
#include "scenes/geometry.h"
#include "scenes/mesh_io.h"
#include "scenes/registry.h"

namespace {

namespace fs = std::filesystem;
using cli_test::expect_rejected;
using cli_test::fresh_dir;
using cli_test::run;
using cli_test::slurp;

/// The RGBA8 image of scene `name` with the given parameters at t.
std::vector<uint32_t> render(const std::string& name, const scenes::ParamValues& values, double t = 0.7, int w = 160,
                             int h = 90) {
  std::vector<uint32_t> px(size_t(w) * h);
  std::vector<float> depth(px.size());
  raster::Renderer r(2);
  scenes::make_scene(name, values)->render(r, raster::RenderTarget{w, h, px.data(), nullptr, depth.data()}, t);
  return px;
}

/// Fraction of pixels whose channels all differ by at most 1/255.
double within_1(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  size_t ok = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    bool near = true;
    for (int c = 0; c < 4; ++c) {
      const int d = int((a[i] >> (8 * c)) & 255u) - int((b[i] >> (8 * c)) & 255u);
      near = near && d >= -1 && d <= 1;
    }
    ok += near;
  }
  return double(ok) / double(a.size());
}

// The torus of the toon scene written by the generator, read back as OBJ, glTF and
// GLB, renders within 1/255 on 99.9 % of pixels (in fact the same bytes: the files
// hold the same floats and fitting a mesh already on its target changes nothing).
TEST(SceneMesh, TheToonTorusFromAFileRendersAsTheBuiltInOne) {
  const fs::path d = fresh_dir("mesh_torus");
  const scenes::MeshData torus = scenes::torus_geometry(2.f, 0.5f, 16, 50);
  const std::vector<uint32_t> built_in = render("toon", {});
  for (const char* file : {"torus.obj", "torus.gltf", "torus.glb"}) {
    const std::string path = (d / file).string();
    file == std::string("torus.obj") ? scenes::write_obj(torus, path) : scenes::write_gltf(torus, path);
    const std::vector<uint32_t> img = render("toon", {{"mesh", path}});
    EXPECT_GE(within_1(img, built_in), 0.999) << file;
    EXPECT_EQ(img, built_in) << file;
    // mesh.fit=false keeps the file's coordinates: the torus already has them
    EXPECT_EQ(render("toon", {{"mesh", path}, {"mesh.fit", "false"}}), built_in) << file;
  }
}

TEST(SceneMesh, ThePlaneAndTheSphereFromFilesRenderAsTheBuiltInOnes) {
  const fs::path d = fresh_dir("mesh_plane");
  const std::string plane = (d / "plane.glb").string(), sphere = (d / "sphere.obj").string();
  scenes::write_gltf(scenes::plane_geometry(15.f, 15.f, 100, 100), plane);
  scenes::write_obj(scenes::sphere_geometry(5.f, 64, 64), sphere);
  for (const char* s : {"texture", "normal", "parallax"}) EXPECT_EQ(render(s, {{"mesh", plane}}), render(s, {})) << s;
  const scenes::ParamValues small = {{"cube-size", "32"}, {"texture-size", "64"}};
  scenes::ParamValues with_mesh = small;
  with_mesh.push_back({"mesh", sphere});
  EXPECT_GE(within_1(render("env", with_mesh), render("env", small)), 0.999);
}

TEST(SceneMesh, FitScalesAndCentresOntoTheReplacedObject) {
  const fs::path d = fresh_dir("mesh_fit");
  // the torus 10x larger and moved: fitted, it lands on the built-in torus
  scenes::MeshData big = scenes::torus_geometry(2.f, 0.5f, 16, 50);
  for (auto& p : big.positions) p = p * 10.f + glm::vec3(30.f, -4.f, 2.f);
  const std::string path = (d / "big.obj").string();
  scenes::write_obj(big, path);
  EXPECT_GE(within_1(render("toon", {{"mesh", path}}), render("toon", {})), 0.999);
  // unfitted it fills the view differently
  EXPECT_NE(render("toon", {{"mesh", path}, {"mesh.fit", "false"}}), render("toon", {}));
}

TEST(SceneMesh, TexturedScenesNeedUvs) {
  const fs::path d = fresh_dir("mesh_uvs");
  const std::string path = (d / "no_uv.obj").string();
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_NO_THROW(render("toon", {{"mesh", path}}, 0.0, 16, 9));
  for (const char* s : {"texture", "normal", "parallax", "bump"}) {
    try {
      render(s, {{"mesh", path}}, 0.0, 16, 9);
      ADD_FAILURE() << s << ": a mesh without uvs was taken";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("no texture coordinates"), std::string::npos) << e.what();
    }
  }
}

TEST(SceneMesh, CliTakesTheMeshAndRefusesBadFiles) {
  const fs::path d = fresh_dir("mesh_cli"), files = fresh_dir("mesh_cli_files");
  const std::string torus = (files / "torus.glb").string();
  scenes::write_gltf(scenes::torus_geometry(2.f, 0.5f, 16, 50), torus);
  const std::string small = "--width 64 --height 36 --threads 2";
  ASSERT_EQ(run("--scene toon " + small + " --out a.png", d).code, 0);
  const auto r = run("--scene toon --mesh " + torus + " " + small + " --out b.png", d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(d / "a.png"), slurp(d / "b.png"));
  const auto p = run("--scene toon --mesh " + torus + " --print-scene", d);
  EXPECT_NE(p.out.find("\"mesh\": \"" + torus + "\""), std::string::npos) << p.out;
  fs::remove(d / "a.png"), fs::remove(d / "b.png");

  std::ofstream(files / "empty.obj");
  std::ofstream(files / "text.glb") << "not a mesh at all";
  std::ofstream(files / "nan.obj") << "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(files / "range.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  std::ofstream(files / "no_uv.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::string out = " " + small + " --out x.png";
  expect_rejected("--scene toon --mesh " + (files / "missing.obj").string() + out, "does not exist", d);
  expect_rejected("--scene toon --mesh " + (files / "empty.obj").string() + out, "empty.obj", d);
  expect_rejected("--scene toon --mesh " + (files / "text.glb").string() + out, "text.glb", d);
  expect_rejected("--scene toon --mesh " + (files / "nan.obj").string() + out, "nan.obj", d);
  expect_rejected("--scene toon --mesh " + (files / "range.obj").string() + out, "range.obj", d);
  expect_rejected("--scene normal --mesh " + (files / "no_uv.obj").string() + out, "no texture coordinates", d);
  expect_rejected("--scene toon --set mesh.fit=1" + out, "mesh.fit takes true or false", d);
}

}  // namespace
