// Mesh files (scenes/mesh_io.h): OBJ and glTF read back exactly what was written
// (the toon torus through write_obj / write_gltf, hand-written files for transforms,
// strides, strips, sparse and normalized accessors, a Draco-compressed .glb made with
// Draco's encoder), every bad file gives one line naming it, and the normal and
// tangent generation match values computed by hand on small meshes.
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "scenes/geometry.h"
#include "scenes/mesh_io.h"

using namespace scenes;
namespace fs = std::filesystem;

namespace {

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("mesh_io_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(file(name), std::ios::binary) << bytes;
    return file(name);
  }

 private:
  fs::path path_;
};

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// load_mesh must throw one line that names the file and contains `what`
void expect_error(const std::string& path, const std::string& what) {
  try {
    load_mesh(path);
    ADD_FAILURE() << path << ": no error, expected '" << what << "'";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << "'" << msg << "' lacks '" << what << "'";
  }
}

void expect_near3(glm::vec3 a, glm::vec3 b, float eps = 1e-6f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}
void expect_near4(glm::vec4 a, glm::vec4 b, float eps = 1e-6f) {
  expect_near3(glm::vec3(a), glm::vec3(b), eps);
  EXPECT_EQ(a.w, b.w);
}

// ---- a tiny glTF writer for hand-made files ----------------------------------------

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint8_t(in[i]) << 16;
    if (i + 1 < in.size()) v |= uint8_t(in[i + 1]) << 8;
    if (i + 2 < in.size()) v |= uint8_t(in[i + 2]);
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += i + 1 < in.size() ? k[v >> 6 & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

template <class T>
void put(std::string& bin, std::initializer_list<T> values) {
  for (T v : values) bin.append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string data_uri(const std::string& bin) { return "data:application/octet-stream;base64," + base64(bin); }

std::string make_glb(std::string json, std::string bin) {
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string out = "glTF";
  auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(uint32_t(28 + json.size() + bin.size()));
  u32(uint32_t(json.size()));
  u32(0x4E4F534Au);
  out += json;
  u32(uint32_t(bin.size()));
  u32(0x004E4942u);
  out += bin;
  return out;
}

// One triangle (0,0,0) (1,0,0) (0,1,0) with normals +Z, in a buffer of 36 bytes
// positions + 36 normals + 6 indices (uint16), and a node JSON fragment.
std::string triangle_bin() {
  std::string bin;
  put<float>(bin, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  put<float>(bin, {0, 0, 1, 0, 0, 1, 0, 0, 1});
  put<uint16_t>(bin, {0, 1, 2});
  return bin;
}
std::string triangle_gltf(const std::string& nodes, const std::string& uri, const std::string& extra = "",
                          int index_count = 3, std::size_t byte_length = 78) {
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":)" + nodes +
         R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2}]}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"},)"
         R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC3"},)"
         R"({"bufferView":2,"componentType":5123,"count":)" +
         std::to_string(index_count) +
         R"(,"type":"SCALAR"}],)"
         R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":36},)"
         R"({"buffer":0,"byteOffset":72,"byteLength":6}],)"
         R"("buffers":[{"byteLength":)" +
         std::to_string(byte_length) + R"(,"uri":")" + uri + R"("}])" + extra + "}";
}

// per triangle corner: the same position, normal and uv (vertex order may differ)
void expect_same_corners(const MeshData& a, const MeshData& b) {
  ASSERT_EQ(a.indices.size(), b.indices.size());
  for (std::size_t k = 0; k < a.indices.size(); ++k) {
    const uint32_t i = a.indices[k], j = b.indices[k];
    ASSERT_EQ(a.positions[i], b.positions[j]) << "corner " << k;
    ASSERT_EQ(a.normals[i], b.normals[j]) << "corner " << k;
    ASSERT_EQ(a.uvs[i], b.uvs[j]) << "corner " << k;
  }
}

}  // namespace

// ---- normals ------------------------------------------------------------------------

TEST(MeshNormals, RightTriangleFacesPlusZ) {
  MeshData m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.indices = {0, 1, 2};
  compute_normals(m);
  for (const glm::vec3& n : m.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
}

TEST(MeshNormals, CubeCornerIsAngleWeighted) {
  // the corner of [0,1]^3 at the origin, outward faces -X, -Y, -Z; -Z is split into two
  // triangles of 45 degrees each at the corner, the others are one 90-degree triangle:
  // angle weighting gives -(1,1,1)/sqrt(3) (area weighting alone would give -(1,1,2)/sqrt(6))
  MeshData m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}};
  m.indices = {0, 2, 3, 0, 3, 1, 0, 1, 4, 0, 4, 2};
  compute_normals(m);
  const float s = 1 / std::sqrt(3.f);
  expect_near3(m.normals[0], {-s, -s, -s});
  expect_near3(m.normals[3], {0, 0, -1});  // only in the -Z face
}

TEST(MeshNormals, CreaseIsAreaWeighted) {
  // two right triangles meeting at the origin at 90 degrees each: area 1/2 facing +Z,
  // area 2 facing +Y: normal (0, 4, 1) / sqrt(17) at the shared corner
  MeshData m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 2}, {2, 0, 0}};
  m.indices = {0, 1, 2, 0, 3, 4};
  compute_normals(m);
  expect_near3(m.normals[0], glm::vec3(0, 4, 1) / std::sqrt(17.f));
  expect_near3(m.normals[2], {0, 0, 1});
  expect_near3(m.normals[3], {0, 1, 0});
}

TEST(MeshNormals, DegenerateTrianglesAddNothing) {
  MeshData m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 0, -1}, {2, 0, 0}, {3, 0, 0}};
  m.indices = {0, 1, 2, 0, 3, 4};  // the second is collinear
  compute_normals(m);
  EXPECT_EQ(m.normals[0], glm::vec3(0, 1, 0));
  EXPECT_EQ(m.normals[3], glm::vec3(0, 0, 1));  // no contribution: the fallback
  EXPECT_EQ(m.normals[4], glm::vec3(0, 0, 1));
}

// ---- tangents -----------------------------------------------------------------------

namespace {
MeshData uv_triangle(glm::vec2 uv0, glm::vec2 uv1, glm::vec2 uv2) {
  MeshData m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals.assign(3, glm::vec3(0, 0, 1));
  m.uvs = {uv0, uv1, uv2};
  m.indices = {0, 1, 2};
  return m;
}
}  // namespace

TEST(MeshTangents, UvAlongXyGivesPlusXRightHanded) {
  MeshData m = uv_triangle({0, 0}, {1, 0}, {0, 1});
  compute_tangents(m);
  for (const glm::vec4& t : m.tangents) expect_near4(t, {1, 0, 0, 1});
}

TEST(MeshTangents, MirroredUGivesMinusXLeftHanded) {
  MeshData m = uv_triangle({1, 0}, {0, 0}, {1, 1});  // u = 1 - x, v = y
  compute_tangents(m);
  for (const glm::vec4& t : m.tangents) expect_near4(t, {-1, 0, 0, -1});
}

TEST(MeshTangents, RotatedUvs) {
  MeshData m = uv_triangle({0, 0}, {0, -1}, {1, 0});  // u = y, v = -x: dP/du = +Y, dP/dv = -X
  compute_tangents(m);
  for (const glm::vec4& t : m.tangents) expect_near4(t, {0, 1, 0, 1});
}

TEST(MeshTangents, GramSchmidtAgainstTheNormal) {
  MeshData m = uv_triangle({0, 0}, {1, 0}, {0, 1});
  m.normals.assign(3, glm::normalize(glm::vec3(1, 0, 1)));
  compute_tangents(m);
  const float s = 1 / std::sqrt(2.f);
  for (const glm::vec4& t : m.tangents) expect_near4(t, {s, 0, -s, 1});
}

TEST(MeshTangents, NoUvGradientGivesAPerpendicular) {
  MeshData m = uv_triangle({0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f});
  m.normals[2] = {1, 0, 0};
  compute_tangents(m);
  expect_near4(m.tangents[0], {1, 0, 0, 1});
  expect_near4(m.tangents[2], {0, 1, 0, 1});
}

TEST(MeshTangents, PlaneMatchesTheGenerator) {
  MeshData m = plane_geometry(2, 3, 3, 2);
  const std::vector<glm::vec4> generated = m.tangents;
  compute_tangents(m);
  ASSERT_EQ(m.tangents.size(), generated.size());
  for (std::size_t v = 0; v < generated.size(); ++v) expect_near4(m.tangents[v], generated[v]);
}

// ---- bounding sphere and fit --------------------------------------------------------

TEST(MeshFit, BoundingSphereIsBoxCentreAndFarthestUsedVertex) {
  MeshData m;
  m.positions = {{-1, 0, 0}, {3, 0, 0}, {1, 2, 0}, {100, 100, 100}};  // the last is unused
  m.normals.assign(4, glm::vec3(0, 0, 1));
  m.indices = {0, 1, 2};
  const BoundingSphere s = bounding_sphere(m);
  EXPECT_EQ(s.centre, glm::vec3(1, 1, 0));
  EXPECT_FLOAT_EQ(s.radius, std::sqrt(5.f));

  fit_mesh(m, {{0, 0, 5}, 1});
  const BoundingSphere f = bounding_sphere(m);
  expect_near3(f.centre, {0, 0, 5});
  EXPECT_NEAR(f.radius, 1.f, 1e-6f);
  expect_near3(m.positions[0], glm::vec3(-2, -1, 0) / std::sqrt(5.f) + glm::vec3(0, 0, 5));
  EXPECT_EQ(m.normals[0], glm::vec3(0, 0, 1));
}

TEST(MeshFit, MeshOnItsTargetIsUnchanged) {
  const MeshData torus = torus_geometry(2.f, 0.5f, 16, 50);
  MeshData m = torus;
  fit_mesh(m, bounding_sphere(torus));
  EXPECT_EQ(m.positions, torus.positions);
}

// ---- OBJ ----------------------------------------------------------------------------

TEST(MeshObj, TorusRoundTripsExactly) {
  TempDir dir;
  const MeshData torus = torus_geometry(2.f, 0.5f, 16, 50);
  write_obj(torus, dir.file("torus.obj"));
  MeshLoadInfo info;
  const MeshData m = load_mesh(dir.file("torus.obj"), &info);
  EXPECT_TRUE(info.had_normals && info.had_uvs && !info.had_tangents);
  EXPECT_EQ(info.primitives, 1u);
  EXPECT_EQ(m.vertex_count(), torus.vertex_count());  // every vertex used, none merged
  expect_same_corners(m, torus);
  EXPECT_TRUE(m.tangents.empty());
}

// Without normals or uvs the file has none either, and the reader computes normals.
TEST(MeshObj, WrittenWithoutNormalsOrUvs) {
  TempDir dir;
  MeshData torus = torus_geometry(2.f, 0.5f, 16, 50);
  torus.normals.clear();
  torus.uvs.clear();
  write_obj(torus, dir.file("bare.obj"));
  const std::string text = read_all(dir.file("bare.obj"));
  EXPECT_EQ(text.find("\nvn "), std::string::npos);
  EXPECT_EQ(text.find("\nvt "), std::string::npos);
  MeshLoadInfo info;
  const MeshData m = load_mesh(dir.file("bare.obj"), &info);
  EXPECT_FALSE(info.had_normals || info.had_uvs);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  // a computed normal of a torus points away from its tube's centre line
  for (size_t v = 0; v < m.positions.size(); ++v) {
    const glm::vec3 p = m.positions[v];
    const glm::vec3 ring = 2.f * glm::normalize(glm::vec3(p.x, p.y, 0.f));
    EXPECT_GT(glm::dot(m.normals[v], glm::normalize(p - ring)), 0.9f) << v;
  }
}

TEST(MeshObj, QuadsTriangulatedShapesMergedRelativeIndices) {
  TempDir dir;
  const std::string path = dir.write("quad.OBJ",
                                     "# a unit quad and a triangle in a second object\n"
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                                     "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                                     "o second\nv 0 0 1\nv 1 0 1\nv 0 1 1\n"
                                     "f -3//1 -2//1 -1//1\n");
  MeshLoadInfo info;
  const MeshData m = load_mesh(path, &info);
  EXPECT_EQ(info.primitives, 2u);
  EXPECT_TRUE(info.had_normals);
  EXPECT_FALSE(info.had_uvs);  // the triangle has none
  ASSERT_EQ(m.triangle_count(), 3u);
  ASSERT_EQ(m.vertex_count(), 7u);
  // the quad's 4 corners (in the order the triangulation first uses them) keep their uvs
  for (std::size_t v = 0; v < 4; ++v) EXPECT_EQ(glm::vec2(m.positions[v]), m.uvs[v]) << v;
  EXPECT_EQ(m.positions[m.indices[6]], glm::vec3(0, 0, 1));
  EXPECT_EQ(m.uvs[m.indices[6]], glm::vec2(0, 0));
  for (const glm::vec3& n : m.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  for (std::size_t t = 0; t < 2; ++t) {  // the quad's triangles stay counter-clockwise
    const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                    c = m.positions[m.indices[3 * t + 2]];
    EXPECT_GT(glm::cross(b - a, c - a).z, 0.f);
  }
}

TEST(MeshObj, ComputedNormalsSmoothAcrossUvSeams) {
  // a tent: two triangles meeting at the ridge x = 0 at 90 degrees; the ridge vertices
  // are split by their uvs but share positions, so they get the averaged normal
  TempDir dir;
  const std::string tent =
      "v 0 1 0\nv 0 1 1\nv -1 0 0\nv 1 0 0\n"
      "vt 0 0\nvt 0 1\nvt 1 0\nvt 0.5 0\nvt 0.5 1\nvt 1 1\n";
  MeshLoadInfo info;
  const MeshData m = load_mesh(dir.write("tent.obj", tent + "f 1/1 3/3 2/2\nf 1/4 2/5 4/6\n"), &info);
  EXPECT_FALSE(info.had_normals);
  ASSERT_EQ(m.vertex_count(), 6u);
  const float s = 1 / std::sqrt(2.f);
  expect_near3(m.normals[0], {0, 1, 0});   // ridge, first triangle
  expect_near3(m.normals[3], {0, 1, 0});   // ridge, second triangle (uv 0.5 0)
  expect_near3(m.normals[1], {-s, s, 0});  // eave vertex 3 only in the first

  // smoothing groups: different groups, or "s off" in a file that uses groups, are flat
  const MeshData g = load_mesh(dir.write("groups.obj", tent + "s 1\nf 1/1 3/3 2/2\ns 2\nf 1/4 2/5 4/6\n"));
  expect_near3(g.normals[0], {-s, s, 0});
  expect_near3(g.normals[3], {s, s, 0});
  const MeshData off = load_mesh(dir.write("off.obj", tent + "s 1\nf 1/1 3/3 2/2\ns off\nf 1/4 2/5 4/6\n"));
  expect_near3(off.normals[0], {-s, s, 0});
  expect_near3(off.normals[3], {s, s, 0});
  // one shared group: smooth again
  const MeshData same = load_mesh(dir.write("same.obj", tent + "s 1\nf 1/1 3/3 2/2\nf 1/4 2/5 4/6\n"));
  expect_near3(same.normals[3], {0, 1, 0});
}

TEST(MeshObj, BadFilesOneLineEach) {
  TempDir dir;
  expect_error(dir.file("missing.obj"), "no such file");
  expect_error(dir.write("empty.obj", ""), "empty file");
  expect_error(dir.write("text.obj", "hello, this is not a mesh\n"), "no triangles");
  expect_error(dir.write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "no triangles");
  expect_error(dir.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
               "triangle 1 refers to vertex 9, the file has 3");
  expect_error(dir.write("nrange.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n"),
               "triangle 1 refers to normal 2, the file has 1");
  expect_error(dir.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), "Failed parse `f' line");
  // numbers tinyobjloader would read as 0: refused with their line
  expect_error(dir.write("inf.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n"),
               "line 2: 'v' value '1e999' is not a finite number");
  expect_error(dir.write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
               "line 2: 'v' value 'nan' is not a finite number");
  expect_error(dir.write("word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 x\nf 1 2 3\n"),
               "line 4: 'vt' value 'x' is not a finite number");
  expect_error(dir.write("mesh.stl", "solid\n"), "unknown mesh format '.stl' (allowed: .obj, .gltf, .glb)");
  fs::create_directories(dir.file("dir.obj"));
  expect_error(dir.file("dir.obj"), "not a regular file");
  // truncated: cut before the faces (OBJ has no length to check beyond that)
  write_obj(torus_geometry(2.f, 0.5f, 16, 50), dir.file("torus.obj"));
  const std::string full = read_all(dir.file("torus.obj"));
  expect_error(dir.write("cut.obj", full.substr(0, full.size() / 3)), "no triangles");
}

// ---- glTF ---------------------------------------------------------------------------

TEST(MeshGltf, TorusRoundTripsExactlyInEveryContainer) {
  TempDir dir;
  MeshData torus = torus_geometry(2.f, 0.5f, 16, 50);
  compute_tangents(torus);
  for (const char* name : {"torus.gltf", "torus_ext.gltf", "torus.glb", "torus_upper.GLB"}) {
    SCOPED_TRACE(name);
    write_gltf(torus, dir.file(name), std::string(name) == "torus_ext.gltf");
    MeshLoadInfo info;
    const MeshData m = load_mesh(dir.file(name), &info);
    EXPECT_TRUE(info.had_normals && info.had_uvs && info.had_tangents);
    EXPECT_EQ(m.positions, torus.positions);
    EXPECT_EQ(m.normals, torus.normals);
    EXPECT_EQ(m.uvs, torus.uvs);
    EXPECT_EQ(m.tangents, torus.tangents);
    EXPECT_EQ(m.indices, torus.indices);
  }
  EXPECT_TRUE(fs::exists(dir.file("torus_ext.bin")));
  // the external buffer missing: one line naming it
  fs::remove(dir.file("torus_ext.bin"));
  expect_error(dir.file("torus_ext.gltf"), "external buffer 'torus_ext.bin' not found");
}

TEST(MeshGltf, NodeTransformsApplied) {
  TempDir dir;
  const std::string uri = data_uri(triangle_bin());
  // TRS: translate (1,2,3), rotate 90 degrees about Z, scale (2,1,1); normals get the
  // inverse transpose (unchanged here: +Z stays +Z under the rotation and x-scale)
  const float h = std::sqrt(0.5f);
  const std::string trs = R"([{"translation":[1,2,3],"rotation":[0,0,)" + std::to_string(h) + "," + std::to_string(h) +
                          R"(],"scale":[2,1,1],"mesh":0}])";
  MeshData m = load_mesh(dir.write("trs.gltf", triangle_gltf(trs, uri)));
  expect_near3(m.positions[0], {1, 2, 3});
  expect_near3(m.positions[1], {1, 4, 3}, 1e-5f);  // x 1 -> scaled 2 -> rotated to +Y
  expect_near3(m.positions[2], {0, 2, 3}, 1e-5f);  // y 1 -> rotated to -X
  expect_near3(m.normals[0], {0, 0, 1});

  // a matrix on a parent (non-uniform scale in z, x) and a child translation
  const std::string nested =
      R"([{"matrix":[1,0,0,0, 0,1,0,0, 0,0,4,0, 10,0,0,1],"children":[1]},{"translation":[0,0,1],"mesh":0}])";
  const std::string two_roots = triangle_gltf(nested, uri);
  m = load_mesh(dir.write("nested.gltf", two_roots));
  EXPECT_EQ(m.positions[0], glm::vec3(10, 0, 4));
  EXPECT_EQ(m.positions[1], glm::vec3(11, 0, 4));
  EXPECT_EQ(m.normals[0], glm::vec3(0, 0, 1));

  // a mirror (scale -1 in x) keeps the front faces counter-clockwise seen from the normal
  m = load_mesh(dir.write("mirror.gltf", triangle_gltf(R"([{"scale":[-1,1,1],"mesh":0}])", uri)));
  const glm::vec3 c = glm::cross(m.positions[m.indices[1]] - m.positions[m.indices[0]],
                                 m.positions[m.indices[2]] - m.positions[m.indices[0]]);
  EXPECT_GT(glm::dot(c, m.normals[0]), 0.f);

  // the same mesh instanced by two nodes: both copies
  m = load_mesh(dir.write("twice.gltf",
                          triangle_gltf(R"([{"children":[1,2]},{"mesh":0},{"mesh":0,"translation":[0,0,5]}])", uri)));
  EXPECT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.positions[3], glm::vec3(0, 0, 5));
}

TEST(MeshGltf, NonUniformScaleUsesInverseTranspose) {
  // a 45-degree face normal under scale (2, 1, 1): n' ~ (1/2, 1, 0) normalized
  TempDir dir;
  std::string bin;
  put<float>(bin, {0, 0, 0, 1, -1, 0, 0, 0, 1});
  const float s = std::sqrt(0.5f);
  put<float>(bin, {s, s, 0, s, s, 0, s, s, 0});
  put<uint16_t>(bin, {0, 1, 2});
  const MeshData m =
      load_mesh(dir.write("scale.gltf", triangle_gltf(R"([{"scale":[2,1,1],"mesh":0}])", data_uri(bin))));
  expect_near3(m.normals[0], glm::normalize(glm::vec3(0.5f, 1, 0)));
}

TEST(MeshGltf, StridesNormalizedUvsStripsSparseAndNoIndices) {
  TempDir dir;
  // interleaved position (12 bytes) + uv as normalized uint16 (4 bytes): stride 16;
  // a strip of 4 vertices (two triangles), no indices, no normals (computed)
  std::string bin;
  const float pos[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const uint16_t uv[4][2] = {{0, 0}, {65535, 0}, {0, 65535}, {65535, 65535}};
  for (int v = 0; v < 4; ++v) {
    bin.append(reinterpret_cast<const char*>(pos[v]), 12);
    bin.append(reinterpret_cast<const char*>(uv[v]), 4);
  }
  // sparse substitution for the positions: vertex 3 moves to (2, 2, 0)
  put<uint8_t>(bin, {3, 0, 0, 0});
  put<float>(bin, {2, 2, 0});
  const std::string json =
      R"({"asset":{"version":"2.0"},"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"mode":5}]}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","sparse":{"count":1,"indices":{"bufferView":1,"componentType":5121},"values":{"bufferView":2}}},)"
      R"({"bufferView":0,"byteOffset":12,"componentType":5123,"normalized":true,"count":4,"type":"VEC2"}],)"
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":64,"byteStride":16},{"buffer":0,"byteOffset":64,"byteLength":1},{"buffer":0,"byteOffset":68,"byteLength":12}],)"
      R"("buffers":[{"byteLength":80,"uri":")" +
      data_uri(bin) + R"("}]})";
  MeshLoadInfo info;
  const MeshData m = load_mesh(dir.write("strip.gltf", json), &info);  // no "scenes": the root nodes
  EXPECT_FALSE(info.had_normals);
  EXPECT_TRUE(info.had_uvs);
  ASSERT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3}));
  EXPECT_EQ(m.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(m.positions[3], glm::vec3(2, 2, 0));
  EXPECT_EQ(m.uvs[3], glm::vec2(1, 1));
  EXPECT_EQ(m.uvs[1], glm::vec2(1, 0));
  for (const glm::vec3& n : m.normals) expect_near3(n, {0, 0, 1});
}

TEST(MeshGltf, BadFilesOneLineEach) {
  TempDir dir;
  const std::string bin = triangle_bin(), uri = data_uri(bin);
  const std::string node = R"([{"mesh":0}])";
  expect_error(dir.file("missing.glb"), "no such file");
  expect_error(dir.write("empty.gltf", ""), "empty file");
  expect_error(dir.write("text.gltf", "this is not json"), "not glTF (invalid JSON: ");
  expect_error(dir.write("nomesh.gltf", R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[]}]})"), "no triangles");
  expect_error(dir.write("ext.gltf", triangle_gltf(node, uri, R"(,"extensionsRequired":["EXT_meshopt_compression"])")),
               "requires the glTF extension EXT_meshopt_compression");
  std::string bad_index = bin;
  bad_index[76] = 7;  // third index 2 -> 7
  expect_error(dir.write("range.gltf", triangle_gltf(node, data_uri(bad_index))), "index 7 out of range: 3 vertices");
  std::string nan = bin;
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan[16], &q, 4);  // vertex 1, y
  expect_error(dir.write("nan.gltf", triangle_gltf(node, data_uri(nan))), "vertex 1 has a non-finite position");
  expect_error(dir.write("over.gltf", triangle_gltf(node, uri, "", 6)), "reads past the end of its buffer view");
  expect_error(dir.write("points.gltf",
                         [&] {
                           std::string j = triangle_gltf(node, uri);
                           j.replace(j.find(R"("indices":2)"), 11, R"("indices":2,"mode":0)");
                           return j;
                         }()),
               "mode POINTS, only triangles");
  // a .glb cut in half, and one whose BIN chunk is shorter than its buffer
  std::string glb_json = triangle_gltf(node, "");
  glb_json.erase(glb_json.find(R"(,"uri":"")"), 9);
  const std::string glb = make_glb(glb_json, bin);
  EXPECT_EQ(load_mesh(dir.write("ok.glb", glb)).triangle_count(), 1u);
  expect_error(dir.write("cut.glb", glb.substr(0, glb.size() / 2)), "truncated or invalid .glb");
}

TEST(MeshGltf, ImagesAreNotLoaded) {
  // a missing external image and an undecodable embedded one do not fail the load
  TempDir dir;
  const std::string images = R"(,"images":[{"uri":"missing.png"},{"uri":"data:image/png;base64,AAAA"}],)"
                             R"("textures":[{"source":0},{"source":1}],"materials":[{"pbrMetallicRoughness":)"
                             R"({"baseColorTexture":{"index":0}}}])";
  const MeshData m =
      load_mesh(dir.write("img.gltf", triangle_gltf(R"([{"mesh":0}])", data_uri(triangle_bin()), images)));
  EXPECT_EQ(m.triangle_count(), 1u);
}

TEST(MeshGltf, MoreThan2To31IndicesRejectedBeforeReading) {
  TempDir dir;
  // the count is checked before the (much too short) buffer is looked at
  std::string json = triangle_gltf(R"([{"mesh":0}])", data_uri(triangle_bin()));
  json.replace(json.find(R"("count":3,"type":"SCALAR")"), 9, R"("count":2147483651)");
  expect_error(dir.write("huge.gltf", json), "more than 2^31 indices (2147483651)");
}

TEST(MeshGltf, DracoCompressedGlb) {
  // the toon torus through Draco's encoder (14-bit positions, 12-bit uvs, 10-bit
  // normals, sequential: faces and points keep their order), in a .glb with
  // KHR_draco_mesh_compression required
  TempDir dir;
  const MeshData torus = torus_geometry(2.f, 0.5f, 16, 50);
  draco::TriangleSoupMeshBuilder builder;
  const int tris = int(torus.triangle_count());
  builder.Start(tris);
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int nrm = builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
  const int tex = builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  for (int t = 0; t < tris; ++t) {
    const uint32_t* i = &torus.indices[3 * t];
    builder.SetAttributeValuesForFace(pos, draco::FaceIndex(t), &torus.positions[i[0]], &torus.positions[i[1]],
                                      &torus.positions[i[2]]);
    builder.SetAttributeValuesForFace(nrm, draco::FaceIndex(t), &torus.normals[i[0]], &torus.normals[i[1]],
                                      &torus.normals[i[2]]);
    builder.SetAttributeValuesForFace(tex, draco::FaceIndex(t), &torus.uvs[i[0]], &torus.uvs[i[1]], &torus.uvs[i[2]]);
  }
  std::unique_ptr<draco::Mesh> dm = builder.Finalize();
  ASSERT_TRUE(dm);
  draco::Encoder enc;
  enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
  enc.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
  enc.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  draco::EncoderBuffer buf;
  ASSERT_TRUE(enc.EncodeMeshToBuffer(*dm, &buf).ok());
  const std::string bin(buf.data(), buf.size());
  const std::size_t points = dm->num_points();
  const std::string ids = R"({"POSITION":)" + std::to_string(dm->attribute(pos)->unique_id()) + R"(,"NORMAL":)" +
                          std::to_string(dm->attribute(nrm)->unique_id()) + R"(,"TEXCOORD_0":)" +
                          std::to_string(dm->attribute(tex)->unique_id()) + "}";
  auto acc = [&](const char* type, int ctype, std::size_t count) {
    return R"({"componentType":)" + std::to_string(ctype) + R"(,"count":)" + std::to_string(count) + R"(,"type":")" +
           type + R"("})";
  };
  const std::string json =
      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"],)"
      R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},"indices":3,)"
      R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":0,"attributes":)" +
      ids + R"(}}}]}],"accessors":[)" + acc("VEC3", 5126, points) + "," + acc("VEC3", 5126, points) + "," +
      acc("VEC2", 5126, points) + "," + acc("SCALAR", 5125, torus.indices.size()) +
      R"(],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" + std::to_string(bin.size()) +
      R"(}],"buffers":[{"byteLength":)" + std::to_string(bin.size()) + "}]}";
  MeshLoadInfo info;
  const MeshData m = load_mesh(dir.write("torus_draco.glb", make_glb(json, bin)), &info);
  EXPECT_TRUE(info.draco);
  EXPECT_TRUE(info.had_normals && info.had_uvs);
  ASSERT_EQ(m.indices.size(), torus.indices.size());
  // quantization steps: positions 5 / 2^14, uvs 1 / 2^12, normals ~ 2 / 2^10 (octahedral)
  for (std::size_t k = 0; k < m.indices.size(); ++k) {
    const uint32_t i = m.indices[k], j = torus.indices[k];
    ASSERT_LT(glm::length(m.positions[i] - torus.positions[j]), 5.f / (1 << 14)) << "corner " << k;
    ASSERT_LT(glm::length(m.uvs[i] - torus.uvs[j]), 1.f / (1 << 12)) << "corner " << k;
    ASSERT_LT(glm::length(m.normals[i] - torus.normals[j]), 4.f / (1 << 10)) << "corner " << k;
  }
  // a corrupt Draco payload: one line
  std::string bad = bin;
  for (std::size_t k = 8; k < bad.size(); ++k) bad[k] = char(0xA5);
  expect_error(dir.write("bad_draco.glb", make_glb(json, bad)), "Draco");
}

TEST(MeshIo, RequireUvsNamesWhatIsMissing) {
  TempDir dir;
  MeshLoadInfo info;
  load_mesh(dir.write("nouv.gltf", triangle_gltf(R"([{"mesh":0}])", data_uri(triangle_bin()))), &info);
  EXPECT_FALSE(info.had_uvs);
  try {
    require_uvs(info, "texture");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), info.path +
                                         ": the mesh has no texture coordinates (OBJ vt / glTF TEXCOORD_0), which the "
                                         "texture scene needs");
  }
  info.had_uvs = true;
  EXPECT_NO_THROW(require_uvs(info, "texture"));
}
