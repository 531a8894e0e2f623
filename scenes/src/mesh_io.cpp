// load_mesh and the writers (mesh_io.h). OBJ goes through tinyobjloader (polygons
// triangulated, every shape merged) and is re-indexed by its (position, normal, uv)
// index triples. glTF goes through tinygltf (compiled in: tinygltf_local.h) with image
// decoding switched off (the scenes use their own textures); tinygltf without Draco, so
// KHR_draco_mesh_compression primitives are decoded here with draco::Decoder. uvs are
// kept as the file has them in both formats, as three.js's OBJLoader and GLTFLoader
// give them to a material: the scene's textures are sampled at those uvs with the
// convention of docs/scenes.md (v = 0 the bottom row of the picture). Every failure is
// one line "PATH: problem"; the libraries' multi-line messages are cut to their first
// line.
#include "scenes/mesh_io.h"

#include <draco/compression/decode.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "mesh_normals.h"
#include "tinygltf_local.h"

namespace scenes {
namespace {

// The largest index count accepted: 2^31, so every index and count fits an int.
constexpr std::size_t kMaxIndices = std::size_t(1) << 31;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

// the first non-blank line of a library's message, trimmed
std::string first_line(const std::string& s) {
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const auto e = line.find_last_not_of(" \t\r");
    return line.substr(b, e - b + 1);
  }
  return "unknown error";
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// missing, not a regular file, empty or unreadable: one line each
void check_readable(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(st)) fail(path, "not a regular file");
  if (std::filesystem::file_size(path, ec) == 0 || ec) fail(path, "empty file, not a mesh");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be read");
}

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// What every loaded mesh must satisfy, whatever the format.
void check_mesh(const MeshData& m, const std::string& path) {
  if (m.indices.size() > kMaxIndices) fail(path, "more than 2^31 indices (" + std::to_string(m.indices.size()) + ")");
  if (m.triangle_count() == 0) fail(path, "no triangles (not a mesh?)");
  const std::size_t n = m.positions.size();
  for (std::size_t k = 0; k < m.indices.size(); ++k)
    if (m.indices[k] >= n)
      fail(path, "index " + std::to_string(m.indices[k]) + " (at " + std::to_string(k) +
                     ") out of range: " + std::to_string(n) + " vertices");
  for (std::size_t v = 0; v < n; ++v) {
    if (!finite3(m.positions[v])) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "vertex %zu has a non-finite position (%g, %g, %g)", v, m.positions[v].x,
                    m.positions[v].y, m.positions[v].z);
      fail(path, buf);
    }
  }
}

// ---- OBJ ----------------------------------------------------------------------------

// One output vertex of an OBJ file: its index triple, and for computed normals the
// smoothing key (vertices of different smoothing groups are not merged).
struct ObjKey {
  int v, vn, vt;
  int64_t smooth;
  bool operator==(const ObjKey&) const = default;
};
struct ObjKeyHash {
  std::size_t operator()(const ObjKey& k) const {
    std::size_t h = std::hash<int64_t>()(int64_t(k.v) * 1000003 + k.vn);
    h ^= std::hash<int64_t>()(int64_t(k.vt) * 998244353 + k.smooth) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    return h;
  }
};

/// tinyobjloader reads a number it cannot parse ("nan", "inf", "1.2.3") as 0: the
/// vertex lines are checked here first, every value a finite number.
void check_obj_numbers(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int64_t n = 1; std::getline(in, line); ++n) {
    std::size_t k = line.find_first_not_of(" \t");
    if (k == std::string::npos || line[k] != 'v') continue;
    std::size_t e = line.find_first_of(" \t", k);
    const std::string tag = line.substr(k, e == std::string::npos ? std::string::npos : e - k);
    if (tag != "v" && tag != "vn" && tag != "vt") continue;
    std::istringstream words(line.substr(e == std::string::npos ? line.size() : e));
    std::string w;
    while (words >> w) {
      if (w[0] == '#') break;
      char* end = nullptr;
      const double v = std::strtod(w.c_str(), &end);
      if (end != w.c_str() + w.size() || !std::isfinite(v))
        fail(path,
             "line " + std::to_string(n) + ": '" + tag + "' value '" + w.substr(0, 32) + "' is not a finite number");
    }
  }
}

MeshData load_obj(const std::string& path, MeshLoadInfo& info) {
  check_obj_numbers(path);
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, cfg)) fail(path, first_line(reader.Error()));
  const tinyobj::attrib_t& a = reader.GetAttrib();
  const int nv = int(a.vertices.size() / 3), nn = int(a.normals.size() / 3), nt = int(a.texcoords.size() / 2);

  // Normals are computed for the corners that have none. Smoothing: a file that uses
  // smoothing groups ("s N", N > 0) gets smooth normals within each group and flat
  // ones for faces outside any group ("s off"); a file without any "s N" (the usual
  // case, tinyobjloader reports it as group 0 like "s off") is smoothed across shared
  // positions.
  bool uses_groups = false;
  std::size_t corners = 0;
  for (const tinyobj::shape_t& s : reader.GetShapes()) {
    corners += s.mesh.indices.size();
    for (unsigned g : s.mesh.smoothing_group_ids) uses_groups = uses_groups || g != 0;
  }
  if (corners > kMaxIndices) fail(path, "more than 2^31 indices (" + std::to_string(corners) + ")");

  MeshData m;
  std::unordered_map<ObjKey, uint32_t, ObjKeyHash> vertex_of;
  std::vector<ObjKey> keys;  // per output vertex
  bool all_normals = true, all_uvs = true;
  int64_t face_id = 0;
  for (const tinyobj::shape_t& s : reader.GetShapes()) {
    const tinyobj::mesh_t& sm = s.mesh;
    if (sm.indices.empty()) continue;
    ++info.primitives;
    std::size_t corner = 0;
    for (std::size_t f = 0; f < sm.num_face_vertices.size(); ++f, ++face_id) {
      const unsigned fv = sm.num_face_vertices[f];
      const unsigned group = f < sm.smoothing_group_ids.size() ? sm.smoothing_group_ids[f] : 0;
      // flat faces get a key of their own: -1 - face number (groups are >= 0)
      const int64_t smooth = uses_groups && group == 0 ? -1 - face_id : int64_t(group);
      for (unsigned c = 0; c < fv; ++c, ++corner) {
        const tinyobj::index_t& idx = sm.indices[corner];
        if (idx.vertex_index < 0 || idx.vertex_index >= nv)
          fail(path, "triangle " + std::to_string(face_id + 1) + " refers to vertex " +
                         std::to_string(idx.vertex_index + 1) + ", the file has " + std::to_string(nv));
        if (idx.normal_index >= nn)
          fail(path, "triangle " + std::to_string(face_id + 1) + " refers to normal " +
                         std::to_string(idx.normal_index + 1) + ", the file has " + std::to_string(nn));
        if (idx.texcoord_index >= nt)
          fail(path, "triangle " + std::to_string(face_id + 1) + " refers to texture coordinate " +
                         std::to_string(idx.texcoord_index + 1) + ", the file has " + std::to_string(nt));
        const int vn = std::max(idx.normal_index, -1), vt = std::max(idx.texcoord_index, -1);
        all_normals = all_normals && vn >= 0;
        all_uvs = all_uvs && vt >= 0;
        const ObjKey key{idx.vertex_index, vn, vt, vn >= 0 ? 0 : smooth};
        auto [it, added] = vertex_of.try_emplace(key, uint32_t(keys.size()));
        if (added) {
          keys.push_back(key);
          const int v = idx.vertex_index;
          m.positions.emplace_back(a.vertices[3 * v], a.vertices[3 * v + 1], a.vertices[3 * v + 2]);
          m.normals.push_back(vn >= 0 ? glm::vec3(a.normals[3 * vn], a.normals[3 * vn + 1], a.normals[3 * vn + 2])
                                      : glm::vec3(0));
          m.uvs.push_back(vt >= 0 ? glm::vec2(a.texcoords[2 * vt], a.texcoords[2 * vt + 1]) : glm::vec2(0));
        }
        m.indices.push_back(it->second);
      }
      if (fv != 3)
        fail(path,
             "triangle " + std::to_string(face_id + 1) + " has " + std::to_string(fv) + " corners after triangulation");
    }
  }
  info.had_normals = all_normals && !keys.empty();
  info.had_uvs = all_uvs && !keys.empty();
  check_mesh(m, path);

  if (!all_normals) {
    // one group per (position, smoothing key) among the vertices without a file normal
    std::map<std::pair<int, int64_t>, uint32_t> group_of;
    std::vector<uint32_t> group(keys.size(), kNoGroup);
    for (std::size_t v = 0; v < keys.size(); ++v) {
      if (keys[v].vn >= 0) continue;
      group[v] = group_of.try_emplace({keys[v].v, keys[v].smooth}, uint32_t(group_of.size())).first->second;
    }
    compute_normals_grouped(m, group, group_of.size());
  }
  return m;
}

// ---- glTF ---------------------------------------------------------------------------

// tinygltf's image hook: images are not decoded (nor needed) and never fail the load
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

const char* mode_name(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "POINTS";
    case TINYGLTF_MODE_LINE:
      return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
      return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
      return "LINE_STRIP";
    default:
      return "unknown";
  }
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    default:
      return "a matrix type";
  }
}

// one component of type component_type at p, as float (normalized integers mapped
// to [0, 1] / [-1, 1] as the glTF specification says)
bool read_component(const unsigned char* p, int component_type, bool normalized, float& out) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      std::memcpy(&out, p, 4);
      return true;
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const int8_t c = int8_t(p[0]);
      out = normalized ? std::max(float(c) / 127.f, -1.f) : float(c);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      out = normalized ? float(p[0]) / 255.f : float(p[0]);
      return true;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t c;
      std::memcpy(&c, p, 2);
      out = normalized ? std::max(float(c) / 32767.f, -1.f) : float(c);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t c;
      std::memcpy(&c, p, 2);
      out = normalized ? float(c) / 65535.f : float(c);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t c;
      std::memcpy(&c, p, 4);
      out = float(c);
      return !normalized;
    }
    default:
      return false;
  }
}

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, const std::string& path) : model_(model), path_(path) {}

  // the bytes of buffer view bv, bounds-checked
  const unsigned char* view_bytes(int bv, std::size_t& length, const std::string& what) const {
    if (bv < 0 || std::size_t(bv) >= model_.bufferViews.size())
      fail(path_, what + " refers to buffer view " + std::to_string(bv) + ", the file has " +
                      std::to_string(model_.bufferViews.size()));
    const tinygltf::BufferView& view = model_.bufferViews[bv];
    if (view.buffer < 0 || std::size_t(view.buffer) >= model_.buffers.size())
      fail(path_, "buffer view " + std::to_string(bv) + " refers to buffer " + std::to_string(view.buffer) +
                      ", the file has " + std::to_string(model_.buffers.size()));
    const std::vector<unsigned char>& data = model_.buffers[view.buffer].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
      fail(path_, "buffer view " + std::to_string(bv) + " reads past the end of buffer " + std::to_string(view.buffer) +
                      " (" + std::to_string(data.size()) + " bytes; truncated file?)");
    length = view.byteLength;
    return data.data() + view.byteOffset;
  }

  // accessor index as count x components floats (what: "POSITION" etc., for errors)
  std::vector<float> floats(int index, int components, const std::string& what) const {
    const tinygltf::Accessor& acc = accessor(index, what);
    if (tinygltf::GetNumComponentsInType(uint32_t(acc.type)) != components)
      fail(path_, what + " accessor " + std::to_string(index) + " is " + type_name(acc.type) + ", expected " +
                      type_name(components == 1 ? TINYGLTF_TYPE_SCALAR : TINYGLTF_TYPE_VEC2 + components - 2));
    std::vector<float> out;
    auto read = [&](const unsigned char* base, std::size_t stride, std::size_t element, float* dst) {
      for (int c = 0; c < components; ++c)
        if (!read_component(base + stride * element + c * component_size(acc, what), acc.componentType, acc.normalized,
                            dst[c]))
          fail(path_, what + " accessor " + std::to_string(index) + " has an unsupported component type " +
                          std::to_string(acc.componentType));
    };
    const std::size_t elem = std::size_t(component_size(acc, what)) * components;
    if (acc.bufferView >= 0) {
      std::size_t len = 0;
      const unsigned char* bytes = view_bytes(acc.bufferView, len, what + " accessor " + std::to_string(index));
      const std::size_t stride =
          model_.bufferViews[acc.bufferView].byteStride ? model_.bufferViews[acc.bufferView].byteStride : elem;
      check_range(acc.byteOffset, stride, acc.count, elem, len, what + " accessor " + std::to_string(index));
      out.assign(acc.count * components, 0.f);  // (the count is bounded by the buffer's size now)
      for (std::size_t e = 0; e < acc.count; ++e) read(bytes + acc.byteOffset, stride, e, &out[e * components]);
    }
    if (acc.bufferView < 0) {
      // zeros (then the sparse values), as many as the accessor says: within reason
      if (acc.count > kMaxIndices)
        fail(path_, what + " accessor " + std::to_string(index) + " has " + std::to_string(acc.count) +
                        " elements without a buffer view (more than 2^31)");
      out.assign(acc.count * components, 0.f);
    }
    if (acc.sparse.isSparse) {
      // the listed elements replace the base values (zeros without a buffer view)
      const std::size_t count = std::size_t(std::max(acc.sparse.count, 0));
      const std::vector<uint32_t> idx = integers(acc.sparse.indices.bufferView, acc.sparse.indices.byteOffset,
                                                 acc.sparse.indices.componentType, count, what + " sparse indices");
      std::size_t len = 0;
      const unsigned char* vals = view_bytes(acc.sparse.values.bufferView, len, what + " sparse values");
      check_range(std::size_t(acc.sparse.values.byteOffset), elem, count, elem, len,
                  what + " accessor " + std::to_string(index) + " sparse values");
      for (std::size_t k = 0; k < count; ++k) {
        if (idx[k] >= acc.count)
          fail(path_, what + " sparse index " + std::to_string(idx[k]) + " out of range: " + std::to_string(acc.count) +
                          " elements");
        read(vals + acc.sparse.values.byteOffset, elem, k, &out[std::size_t(idx[k]) * components]);
      }
    }
    return out;
  }

  // an index accessor (unsigned byte, short or int scalars)
  std::vector<uint32_t> indices(int index) const {
    const tinygltf::Accessor& acc = accessor(index, "indices");
    if (acc.count > kMaxIndices) fail(path_, "more than 2^31 indices (" + std::to_string(acc.count) + ")");
    if (acc.type != TINYGLTF_TYPE_SCALAR)
      fail(path_, "indices accessor " + std::to_string(index) + " is " + type_name(acc.type) + ", expected SCALAR");
    if (acc.bufferView < 0 || acc.sparse.isSparse)
      fail(path_, "indices accessor " + std::to_string(index) + " has no buffer view or is sparse (not supported)");
    // (index buffer views have no byteStride: the indices are packed)
    return integers(acc.bufferView, acc.byteOffset, acc.componentType, acc.count,
                    "indices accessor " + std::to_string(index));
  }

  const tinygltf::Accessor& accessor(int index, const std::string& what) const {
    if (index < 0 || std::size_t(index) >= model_.accessors.size())
      fail(path_, what + " refers to accessor " + std::to_string(index) + ", the file has " +
                      std::to_string(model_.accessors.size()));
    return model_.accessors[index];
  }

 private:
  int component_size(const tinygltf::Accessor& acc, const std::string& what) const {
    const int s = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    if (s <= 0) fail(path_, what + " accessor has an unknown component type " + std::to_string(acc.componentType));
    return s;
  }

  // offset + stride * (count - 1) + elem <= len (what: "POSITION accessor 3" etc.)
  void check_range(std::size_t offset, std::size_t stride, std::size_t count, std::size_t elem, std::size_t len,
                   const std::string& what) const {
    if (count == 0) return;
    const bool ok = offset <= len && elem <= len - offset &&
                    (count - 1) <= (len - offset - elem) / std::max<std::size_t>(stride, 1);
    if (!ok)
      fail(path_,
           what + " (" + std::to_string(count) + " elements) reads past the end of its buffer view (truncated file?)");
  }

  std::vector<uint32_t> integers(int bv, std::size_t offset, int component_type, std::size_t count,
                                 const std::string& what) const {
    const int size = component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                     : component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                     : component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                                : 0;
    if (size == 0)
      fail(path_,
           what + " has component type " + std::to_string(component_type) + ", expected unsigned byte, short or int");
    std::size_t len = 0;
    const unsigned char* bytes = view_bytes(bv, len, what);
    const std::size_t stride = std::size_t(size);
    check_range(offset, stride, count, std::size_t(size), len, what);
    std::vector<uint32_t> out(count);
    for (std::size_t k = 0; k < count; ++k) {
      const unsigned char* p = bytes + offset + k * stride;
      if (size == 1) {
        out[k] = p[0];
      } else if (size == 2) {
        uint16_t v;
        std::memcpy(&v, p, 2);
        out[k] = v;
      } else {
        std::memcpy(&out[k], p, 4);
      }
    }
    return out;
  }

  const tinygltf::Model& model_;
  const std::string& path_;
};

// One primitive's vertices before the node transform.
struct Primitive {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  std::vector<glm::vec4> tangents;
  std::vector<uint32_t> indices;
};

template <class V, int N>
std::vector<V> to_vectors(const std::vector<float>& f) {
  std::vector<V> out(f.size() / N);
  for (std::size_t k = 0; k < out.size(); ++k)
    for (int c = 0; c < N; ++c) out[k][c] = f[k * N + c];
  return out;
}

Primitive decode_draco(const tinygltf::Value& ext, const GltfReader& reader, const std::string& path) {
  if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsNumber())
    fail(path, "KHR_draco_mesh_compression without a bufferView");
  std::size_t len = 0;
  const unsigned char* bytes =
      reader.view_bytes(ext.Get("bufferView").GetNumberAsInt(), len, "KHR_draco_mesh_compression");
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes), len);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) fail(path, "Draco decoding failed: " + first_line(decoded.status().error_msg_string()));
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) fail(path, "Draco decoding gave no mesh");

  Primitive p;
  const std::size_t n = mesh->num_points();
  const tinygltf::Value& attrs = ext.Get("attributes");
  // an attribute of the extension's "attributes" by its unique id, as n x N floats
  auto attribute = [&](const char* name, int components, std::vector<float>& out) {
    if (!attrs.IsObject() || !attrs.Has(name)) return false;
    const draco::PointAttribute* pa = mesh->GetAttributeByUniqueId(uint32_t(attrs.Get(name).GetNumberAsInt()));
    if (!pa)
      fail(path, std::string("Draco attribute ") + name + " (id " + std::to_string(attrs.Get(name).GetNumberAsInt()) +
                     ") not in the compressed mesh");
    if (pa->num_components() < components)
      fail(path, std::string("Draco attribute ") + name + " has " + std::to_string(pa->num_components()) +
                     " components, expected " + std::to_string(components));
    out.assign(n * components, 0.f);
    for (std::size_t v = 0; v < n; ++v)
      if (!pa->ConvertValue<float>(pa->mapped_index(draco::PointIndex(uint32_t(v))), int8_t(components),
                                   &out[v * components]))
        fail(path, std::string("Draco attribute ") + name + " cannot be converted to float");
    return true;
  };
  std::vector<float> f;
  if (!attribute("POSITION", 3, f)) fail(path, "Draco-compressed primitive without POSITION");
  p.positions = to_vectors<glm::vec3, 3>(f);
  if (attribute("NORMAL", 3, f)) p.normals = to_vectors<glm::vec3, 3>(f);
  if (attribute("TEXCOORD_0", 2, f)) p.uvs = to_vectors<glm::vec2, 2>(f);
  if (attribute("TANGENT", 4, f)) p.tangents = to_vectors<glm::vec4, 4>(f);
  p.indices.reserve(std::size_t(mesh->num_faces()) * 3);
  if (std::size_t(mesh->num_faces()) * 3 > kMaxIndices) fail(path, "more than 2^31 indices");
  for (draco::FaceIndex fi(0); fi < mesh->num_faces(); ++fi)
    for (int k = 0; k < 3; ++k) p.indices.push_back(mesh->face(fi)[k].value());
  return p;
}

class GltfLoader {
 public:
  GltfLoader(const tinygltf::Model& model, const std::string& path, MeshLoadInfo& info)
      : model_(model), path_(path), info_(info), reader_(model, path) {}

  MeshData load() {
    for (const std::string& ext : model_.extensionsRequired)
      if (ext != "KHR_draco_mesh_compression" && ext != "KHR_mesh_quantization")
        fail(path_, "requires the glTF extension " + ext +
                        ", which is not supported (supported: KHR_draco_mesh_compression, KHR_mesh_quantization)");
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      const int s =
          model_.defaultScene >= 0 && std::size_t(model_.defaultScene) < model_.scenes.size() ? model_.defaultScene : 0;
      roots = model_.scenes[s].nodes;
    } else {
      // no scene: every node that is nobody's child
      std::vector<bool> child(model_.nodes.size(), false);
      for (const tinygltf::Node& nd : model_.nodes)
        for (int c : nd.children)
          if (c >= 0 && std::size_t(c) < child.size()) child[c] = true;
      for (std::size_t k = 0; k < model_.nodes.size(); ++k)
        if (!child[k]) roots.push_back(int(k));
    }
    all_normals_ = all_uvs_ = all_tangents_ = true;
    for (int r : roots) visit(r, glm::dmat4(1), 0);
    if (model_.nodes.empty() && model_.scenes.empty())
      for (const tinygltf::Mesh& mesh : model_.meshes) add_mesh(mesh, glm::dmat4(1));  // meshes without nodes
    info_.had_normals = all_normals_ && info_.primitives > 0;
    info_.had_uvs = all_uvs_ && info_.primitives > 0;
    info_.had_tangents = all_tangents_ && info_.primitives > 0;
    if (!info_.had_tangents) out_.tangents.clear();
    check_mesh(out_, path_);
    return std::move(out_);
  }

 private:
  static glm::dmat4 local_matrix(const tinygltf::Node& nd) {
    if (nd.matrix.size() == 16) return glm::make_mat4(nd.matrix.data());  // column-major, as glm
    glm::dmat4 m(1);
    if (nd.translation.size() == 3)
      m = glm::translate(m, glm::dvec3(nd.translation[0], nd.translation[1], nd.translation[2]));
    if (nd.rotation.size() == 4)
      m = m * glm::mat4_cast(glm::dquat(nd.rotation[3], nd.rotation[0], nd.rotation[1], nd.rotation[2]));
    if (nd.scale.size() == 3) m = glm::scale(m, glm::dvec3(nd.scale[0], nd.scale[1], nd.scale[2]));
    return m;
  }

  void visit(int node, const glm::dmat4& parent, int depth) {
    if (node < 0 || std::size_t(node) >= model_.nodes.size())
      fail(path_,
           "a scene refers to node " + std::to_string(node) + ", the file has " + std::to_string(model_.nodes.size()));
    // a tree has at most one level per node: deeper means a cycle
    if (std::size_t(depth) > model_.nodes.size()) fail(path_, "the node hierarchy has a cycle");
    const tinygltf::Node& nd = model_.nodes[node];
    const glm::dmat4 world = parent * local_matrix(nd);
    if (nd.mesh >= 0) {
      if (std::size_t(nd.mesh) >= model_.meshes.size())
        fail(path_, "node " + std::to_string(node) + " refers to mesh " + std::to_string(nd.mesh) + ", the file has " +
                        std::to_string(model_.meshes.size()));
      add_mesh(model_.meshes[nd.mesh], world);
    }
    for (int c : nd.children) visit(c, world, depth + 1);
  }

  Primitive read_primitive(const tinygltf::Primitive& prim) {
    auto draco = prim.extensions.find("KHR_draco_mesh_compression");
    if (draco != prim.extensions.end()) {
      info_.draco = true;
      return decode_draco(draco->second, reader_, path_);
    }
    Primitive p;
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) fail(path_, "a primitive has no POSITION");
    p.positions = to_vectors<glm::vec3, 3>(reader_.floats(pos->second, 3, "POSITION"));
    const std::size_t n = p.positions.size();
    auto attribute = [&](const char* name, int components, auto& out) {
      auto it = prim.attributes.find(name);
      if (it == prim.attributes.end()) return;
      const std::vector<float> f = reader_.floats(it->second, components, name);
      if (f.size() != n * components)
        fail(path_, std::string(name) + " has " + std::to_string(f.size() / components) + " elements, POSITION " +
                        std::to_string(n));
      using V = typename std::decay_t<decltype(out)>::value_type;
      if constexpr (sizeof(V) == 8) out = to_vectors<V, 2>(f);
      if constexpr (sizeof(V) == 12) out = to_vectors<V, 3>(f);
      if constexpr (sizeof(V) == 16) out = to_vectors<V, 4>(f);
    };
    attribute("NORMAL", 3, p.normals);
    attribute("TEXCOORD_0", 2, p.uvs);
    attribute("TANGENT", 4, p.tangents);
    if (prim.indices >= 0) {
      p.indices = reader_.indices(prim.indices);
    } else {
      if (n > kMaxIndices) fail(path_, "more than 2^31 indices (" + std::to_string(n) + ")");
      p.indices.resize(n);
      for (std::size_t k = 0; k < n; ++k) p.indices[k] = uint32_t(k);
    }
    return p;
  }

  // strips and fans as triangle lists (glTF's vertex orders for them)
  void to_triangle_list(int mode, std::vector<uint32_t>& idx) {
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      idx.resize(idx.size() / 3 * 3);
      return;
    }
    std::vector<uint32_t> tri;
    for (std::size_t k = 2; k < idx.size(); ++k) {
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        if (k % 2 == 0)
          tri.insert(tri.end(), {idx[k - 2], idx[k - 1], idx[k]});
        else
          tri.insert(tri.end(), {idx[k - 1], idx[k - 2], idx[k]});
      } else {
        tri.insert(tri.end(), {idx[0], idx[k - 1], idx[k]});
      }
    }
    idx = std::move(tri);
  }

  void add_mesh(const tinygltf::Mesh& mesh, const glm::dmat4& world) {
    const glm::dmat3 linear(world);
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
    const bool mirrored = glm::determinant(linear) < 0;
    // no transform: the file's floats as they are (no renormalization)
    const bool identity = world == glm::dmat4(1);
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
        fail(path_, std::string("a primitive has mode ") + mode_name(mode) + ", only triangles are supported");
      Primitive p = read_primitive(prim);
      to_triangle_list(mode, p.indices);
      const std::size_t n = p.positions.size();
      for (uint32_t i : p.indices)
        if (i >= n) fail(path_, "index " + std::to_string(i) + " out of range: " + std::to_string(n) + " vertices");
      if (p.indices.empty()) continue;
      ++info_.primitives;

      MeshData m;
      m.positions.resize(n);
      for (std::size_t v = 0; v < n; ++v)
        m.positions[v] = identity ? p.positions[v] : glm::vec3(world * glm::dvec4(glm::dvec3(p.positions[v]), 1));
      m.indices = std::move(p.indices);
      if (mirrored)  // a mirroring transform turns the front faces around: keep them counter-clockwise
        for (std::size_t t = 0; t < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);
      if (p.normals.size() == n && identity) {
        m.normals = std::move(p.normals);
      } else if (p.normals.size() == n) {
        m.normals.resize(n);
        for (std::size_t v = 0; v < n; ++v) {
          const glm::dvec3 nw = normal_matrix * glm::dvec3(p.normals[v]);
          const double len = glm::length(nw);
          m.normals[v] = len > 0 ? glm::vec3(nw / len) : glm::vec3(0);
        }
      } else {
        all_normals_ = false;
        compute_normals(m);
      }
      if (p.uvs.size() == n) {
        m.uvs = std::move(p.uvs);
      } else {
        all_uvs_ = false;
        m.uvs.assign(n, glm::vec2(0));
      }
      if (p.tangents.size() == n && identity) {
        m.tangents = std::move(p.tangents);
      } else if (p.tangents.size() == n) {
        m.tangents.resize(n);
        for (std::size_t v = 0; v < n; ++v) {
          const glm::dvec3 tw = linear * glm::dvec3(glm::vec3(p.tangents[v]));
          const double len = glm::length(tw);
          const float w = (p.tangents[v].w < 0) != mirrored ? -1.f : 1.f;
          m.tangents[v] = glm::vec4(len > 0 ? glm::vec3(tw / len) : glm::vec3(0), w);
        }
      } else {
        all_tangents_ = false;
      }
      append(m);
    }
  }

  void append(const MeshData& m) {
    if (out_.indices.size() + m.indices.size() > kMaxIndices)
      fail(path_, "more than 2^31 indices (" + std::to_string(out_.indices.size() + m.indices.size()) + ")");
    const uint32_t base = uint32_t(out_.positions.size());
    out_.positions.insert(out_.positions.end(), m.positions.begin(), m.positions.end());
    out_.normals.insert(out_.normals.end(), m.normals.begin(), m.normals.end());
    out_.uvs.insert(out_.uvs.end(), m.uvs.begin(), m.uvs.end());
    if (m.tangents.empty())
      out_.tangents.resize(out_.positions.size(), glm::vec4(0));
    else
      out_.tangents.insert(out_.tangents.end(), m.tangents.begin(), m.tangents.end());
    for (uint32_t i : m.indices) out_.indices.push_back(base + i);
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  MeshLoadInfo& info_;
  GltfReader reader_;
  MeshData out_;
  bool all_normals_ = true, all_uvs_ = true, all_tangents_ = true;
};

// tinygltf (without its own Draco support) rejects a Draco primitive's "indices"
// accessor, which has no bufferView. The faces come from the Draco data, so that
// reference is dropped from the JSON before tinygltf sees it. Returns false (json
// untouched) when nothing needed dropping or the JSON does not parse (tinygltf then
// reports the problem itself).
bool drop_draco_indices(std::string& json) {
  if (json.find("KHR_draco_mesh_compression") == std::string::npos) return false;
  nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("meshes") || !j["meshes"].is_array()) return false;
  bool changed = false;
  for (nlohmann::json& mesh : j["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (nlohmann::json& prim : mesh["primitives"]) {
      if (prim.is_object() && prim.contains("indices") && prim.contains("extensions") &&
          prim["extensions"].is_object() && prim["extensions"].contains("KHR_draco_mesh_compression")) {
        prim.erase("indices");
        changed = true;
      }
    }
  }
  if (!changed) return false;
  try {
    json = j.dump();
  } catch (const nlohmann::json::exception&) {
    return false;  // (invalid UTF-8 in a string: tinygltf reports the file as it is)
  }
  return true;
}

// tinygltf's first line, with what it means for the three usual cases
std::string explain_tinygltf_error(const std::string& line) {
  const std::string not_found = "File not found : ";
  if (line.rfind(not_found, 0) == 0)
    return "external buffer '" + line.substr(not_found.size()) + "' not found (next to the .gltf)";
  if (line.rfind("[json.exception", 0) == 0) return "not glTF (invalid JSON: " + line + ")";
  if (line.rfind("Invalid glTF binary", 0) == 0) return "truncated or invalid .glb (" + line + ")";
  return line;
}

uint32_t get_u32(const std::string& b, std::size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

MeshData load_gltf(const std::string& path, MeshLoadInfo& info) {
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
    if (!in && !in.eof()) fail(path, "cannot be read");
  }
  // binary or JSON by the content (a .glb starts with "glTF"), whatever the extension says
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  if (binary) {
    // header (magic, version, length), then the JSON chunk (length, type, data)
    if (bytes.size() >= 20 && get_u32(bytes, 16) == 0x4E4F534Au) {
      const std::size_t json_len = get_u32(bytes, 12);
      if (json_len <= bytes.size() - 20) {
        std::string json = bytes.substr(20, json_len);
        if (drop_draco_indices(json)) {
          while (json.size() % 4) json += ' ';
          std::string rebuilt = bytes.substr(0, 12) + std::string(8, '\0') + json + bytes.substr(20 + json_len);
          const uint32_t total = uint32_t(rebuilt.size()), jl = uint32_t(json.size());
          std::memcpy(&rebuilt[8], &total, 4);
          std::memcpy(&rebuilt[12], &jl, 4);
          std::memcpy(&rebuilt[16], "JSON", 4);
          bytes = std::move(rebuilt);
        }
      }
    }
  } else {
    drop_draco_indices(bytes);
  }
  std::string base_dir = std::filesystem::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) fail(path, "file larger than 4 GiB");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skip_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                           unsigned(bytes.size()), base_dir)
             : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base_dir);
  if (!ok) fail(path, explain_tinygltf_error(first_line(err.empty() ? warn : err)));
  return GltfLoader(model, path, info).load();
}

// ---- writers ------------------------------------------------------------------------

std::string g9(float f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", double(f));
  return buf;
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  if (!out) fail(path, "cannot be written");
}

std::string base64(const std::string& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t k = 0; k < in.size(); k += 3) {
    const uint32_t b0 = uint8_t(in[k]), b1 = k + 1 < in.size() ? uint8_t(in[k + 1]) : 0,
                   b2 = k + 2 < in.size() ? uint8_t(in[k + 2]) : 0;
    const uint32_t v = b0 << 16 | b1 << 8 | b2;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += k + 1 < in.size() ? kAlphabet[v >> 6 & 63] : '=';
    out += k + 2 < in.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

template <class T>
void append_bytes(std::string& buf, const std::vector<T>& v) {
  buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

}  // namespace

MeshData load_mesh(const std::string& path, MeshLoadInfo* info) {
  MeshLoadInfo local;
  MeshLoadInfo& in = info ? *info : local;
  in = MeshLoadInfo{};
  in.path = path;
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".gltf" && ext != ".glb")
    fail(path, "unknown mesh format '" + ext + "' (allowed: .obj, .gltf, .glb)");
  check_readable(path);
  return ext == ".obj" ? load_obj(path, in) : load_gltf(path, in);
}

void require_uvs(const MeshLoadInfo& info, const std::string& scene) {
  if (info.had_uvs) return;
  throw std::runtime_error(info.path + ": the mesh has no texture coordinates (OBJ vt / glTF TEXCOORD_0), which the " +
                           scene + " scene needs");
}

void write_obj(const MeshData& mesh, const std::string& path) {
  std::string s = "# written by scenes::write_obj\n";
  const std::size_t n = mesh.positions.size();
  // uvs and normals only where the mesh has them (one per vertex): a reader then
  // computes the normals instead of taking made-up ones
  const bool uvs = !mesh.uvs.empty() && mesh.uvs.size() == n;
  const bool normals = !mesh.normals.empty() && mesh.normals.size() == n;
  for (const glm::vec3& p : mesh.positions) s += "v " + g9(p.x) + " " + g9(p.y) + " " + g9(p.z) + "\n";
  if (uvs)
    for (const glm::vec2& uv : mesh.uvs) s += "vt " + g9(uv.x) + " " + g9(uv.y) + "\n";
  if (normals)
    for (const glm::vec3& nr : mesh.normals) s += "vn " + g9(nr.x) + " " + g9(nr.y) + " " + g9(nr.z) + "\n";
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    s += "f";
    for (int k = 0; k < 3; ++k) {
      const std::string i = std::to_string(mesh.indices[t + k] + 1);
      s += " " + i + (uvs ? "/" + i : std::string(normals ? "/" : "")) + (normals ? "/" + i : "");
    }
    s += "\n";
  }
  write_file(path, s);
}

void write_gltf(const MeshData& mesh, const std::string& path, bool external_buffer) {
  const std::string ext = lower_extension(path);
  if (ext != ".gltf" && ext != ".glb") fail(path, "write_gltf writes .gltf or .glb, not '" + ext + "'");
  const bool glb = ext == ".glb";
  const std::size_t n = mesh.positions.size();
  const bool tangents = mesh.tangents.size() == n && n > 0;
  std::vector<glm::vec3> normals = mesh.normals;
  std::vector<glm::vec2> uvs = mesh.uvs;
  normals.resize(n, glm::vec3(0, 0, 1));
  uvs.resize(n, glm::vec2(0));

  // the buffer: positions, normals, uvs, tangents, indices (every block 4-byte aligned)
  std::string bin;
  struct View {
    std::size_t offset, length;
    int target;
  };
  std::vector<View> views;
  auto add = [&](const auto& v, int target) {
    views.push_back({bin.size(), v.size() * sizeof(v[0]), target});
    append_bytes(bin, v);
  };
  add(mesh.positions, 34962);
  add(normals, 34962);
  add(uvs, 34962);
  if (tangents) add(mesh.tangents, 34962);
  add(mesh.indices, 34963);

  glm::vec3 lo(0), hi(0);
  if (n > 0) lo = hi = mesh.positions[0];
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }

  std::ostringstream j;
  j << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"scenes::write_gltf\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
    << "\"nodes\":[{\"mesh\":0}],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,"
    << "\"TEXCOORD_0\":2" << (tangents ? ",\"TANGENT\":3" : "") << "},\"indices\":" << (tangents ? 4 : 3)
    << ",\"mode\":4}]}],\"accessors\":[";
  const char* types[] = {"VEC3", "VEC3", "VEC2", "VEC4"};
  int a = 0;
  for (; a < int(views.size()) - 1; ++a) {
    j << "{\"bufferView\":" << a << ",\"componentType\":5126,\"count\":" << n << ",\"type\":\"" << types[a] << "\"";
    if (a == 0)
      j << ",\"min\":[" << g9(lo.x) << "," << g9(lo.y) << "," << g9(lo.z) << "],\"max\":[" << g9(hi.x) << ","
        << g9(hi.y) << "," << g9(hi.z) << "]";
    j << "},";
  }
  j << "{\"bufferView\":" << a << ",\"componentType\":5125,\"count\":" << mesh.indices.size()
    << ",\"type\":\"SCALAR\"}],\"bufferViews\":[";
  for (std::size_t v = 0; v < views.size(); ++v)
    j << (v ? "," : "") << "{\"buffer\":0,\"byteOffset\":" << views[v].offset << ",\"byteLength\":" << views[v].length
      << ",\"target\":" << views[v].target << "}";
  j << "],\"buffers\":[{\"byteLength\":" << bin.size();
  const std::string bin_name = std::filesystem::path(path).stem().string() + ".bin";
  if (!glb) {
    if (external_buffer)
      j << ",\"uri\":\"" << bin_name << "\"";
    else
      j << ",\"uri\":\"data:application/octet-stream;base64," << base64(bin) << "\"";
  }
  j << "}]}";
  std::string json = j.str();

  if (!glb) {
    if (external_buffer) write_file((std::filesystem::path(path).parent_path() / bin_name).string(), bin);
    write_file(path, json);
    return;
  }
  // GLB: 12-byte header, the JSON chunk padded with spaces, the BIN chunk with zeros
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string out;
  auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  out += "glTF";
  u32(2);
  u32(uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  u32(uint32_t(json.size()));
  u32(0x4E4F534Au);  // "JSON"
  out += json;
  u32(uint32_t(bin.size()));
  u32(0x004E4942u);  // "BIN\0"
  out += bin;
  write_file(path, out);
}

}  // namespace scenes
