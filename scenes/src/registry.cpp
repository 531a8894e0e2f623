// The scene registry (see registry.h): the one list of scenes, lookup by name, and
// the textures of --dump-textures.
#include "scenes/registry.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "scenes/output.h"
#include "scenes/textures_option.h"
#include "scenes/validate.h"

namespace scenes {

namespace fs = std::filesystem;

// Each scene's file defines its SceneType.
SceneType toon_scene_type();
SceneType bump_scene_type();
SceneType env_scene_type();
SceneType texture_scene_type();
SceneType normal_scene_type();
SceneType parallax_scene_type();

const std::vector<SceneType>& scene_types() {
  static const std::vector<SceneType> types = {toon_scene_type(),    bump_scene_type(),   env_scene_type(),
                                               texture_scene_type(), normal_scene_type(), parallax_scene_type()};
  return types;
}

std::vector<std::string> scene_names() {
  std::vector<std::string> names;
  for (const SceneType& t : scene_types()) names.push_back(t.name);
  return names;
}

const SceneType& scene_type(std::string_view name) {
  for (const SceneType& t : scene_types())
    if (t.name == name) return t;
  std::string known;
  for (const auto& n : scene_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown scene '" + std::string(name) + "' (known: " + known + ")");
}

void set_param(SceneConfig& c, const std::string& name, const std::string& text) {
  const ParamList list = c.params();
  if (const Param* k = list.find_key(name)) {
    k->from_text(text);
    return;
  }
  const Param* p = list.find(name);
  if (!p) throw std::invalid_argument("the scene has no parameter '" + name + "'");
  if (auto* b = std::get_if<bool*>(&p->field)) {
    if (text.empty() || text == "true")
      **b = p->flag_value;
    else if (text == "false")
      **b = !p->flag_value;
    else
      throw std::invalid_argument("--" + name + " is a flag (true or false), not '" + text + "'");
  } else if (auto* i = std::get_if<int*>(&p->field)) {
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size())
      throw std::invalid_argument("--" + name + " needs a whole number, not '" + text + "'");
    **i = v;
  } else if (auto* str = std::get_if<std::string*>(&p->field)) {
    **str = text;
  } else {
    p->from_text(text);
  }
}

nlohmann::ordered_json scene_document(const std::string& scene, SceneConfig& c) {
  nlohmann::ordered_json doc;
  doc["scene"] = scene;
  const ParamList list = c.params();
  for (const Param& p : list.params())
    if (!p.key.empty()) doc[p.key] = p.to_json();
  return doc;
}

namespace {

/// The document's values by full key: nested objects joined with '.'.
void flatten(const nlohmann::json& j, const std::string& prefix,
             std::vector<std::pair<std::string, nlohmann::json>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      flatten(*it, key, out);
    else
      out.emplace_back(key, *it);
  }
}

}  // namespace

void apply_scene_document(SceneConfig& c, const nlohmann::json& doc, const std::string& source) {
  if (!doc.is_object()) throw std::invalid_argument(source + ": a scene document is a JSON object");
  std::vector<std::pair<std::string, nlohmann::json>> values;
  flatten(doc, "", values);
  const ParamList list = c.params();
  // every key known before any value is set (a value error may leave earlier keys
  // set: the caller does not use c after an error)
  for (const auto& [key, value] : values) {
    if (key == "scene") continue;
    const Param* p = list.find_key(key);
    if (!p)
      throw std::invalid_argument(source + ": the scene has no key '" + key + "' (its keys: " + list.key_list() + ")");
  }
  for (const auto& [key, value] : values) {
    if (key == "scene") continue;
    try {
      list.find_key(key)->from_json(value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(source + ": " + e.what());
    }
  }
}

nlohmann::json read_scene_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error("--scene-file '" + path + "': file does not exist");
  if (fs::is_directory(path, ec)) throw std::runtime_error("--scene-file '" + path + "': is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("--scene-file '" + path + "': cannot be read");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error("--scene-file '" + path + "': not valid JSON (at byte " + std::to_string(e.byte) + ")");
  }
  if (!doc.is_object()) throw std::runtime_error("--scene-file '" + path + "': not a JSON object");
  return doc;
}

std::unique_ptr<Scene> make_scene(std::string_view name, const ParamValues& values, bool skip_unknown) {
  const std::unique_ptr<SceneConfig> c = scene_type(name).config();
  const ParamList list = c->params();
  for (const auto& [k, v] : values)
    if (!skip_unknown || list.find(k) || list.find_key(k)) set_param(*c, k, v);
  return c->make();
}

void CommonOptions::describe(ParamList& p) {
  p.key("camera.position", camera.position, "Camera position (world)");
  p.key("camera.target", camera.target, "Point the camera looks at");
  p.key("camera.up", camera.up, "Camera up vector");
  p.key("camera.fov", camera.fovy_deg, "Vertical field of view in degrees, in (0, 180)");
  p.key("camera.near", camera.near, "Near plane distance, > 0");
  p.key("camera.far", camera.far, "Far plane distance, > camera.near");
  p.key("clear_color", clear_color, "Background colour, RGBA in 0..1");
  p.key("helpers", helpers, "Draw the grid and axes helpers").option("no-helpers", false);
  p.key("mesh", mesh, "Triangle mesh file (.obj, .gltf, .glb) replacing the scene's object").option("mesh");
  p.key("mesh.fit", mesh_fit, "Scale and centre the mesh onto the replaced object's bounding sphere");
  p.key("model.rotation_speed", rotation_speed,
        "Rotation of the scene's object in radians per second about x, y, z (Euler XYZ angles = speed * t)");
  p.flag("line-aa", line_aa,
         "Box-filtered helper lines (two pixels per step, blended by coverage) instead of aliased 1-pixel lines: "
         "about what supersampling converges to, at no extra samples; changes the image (quality knob)");
  p.flag("fast-rsqrt", fast_rsqrt,
         "Normalize with the hardware 1/sqrt estimate + one Newton step (relative error < 5e-7)");
}

void CommonOptions::validate() const {
  check_finite_vec("camera.position", camera.position);
  check_finite_vec("camera.target", camera.target);
  check_direction("camera.up", camera.up);
  check_open_range("camera.fov", camera.fovy_deg, 0.f, 180.f);
  if (!(camera.near > 0.f)) throw std::runtime_error("camera.near must be > 0, not " + number_text(camera.near));
  if (!(camera.far > camera.near))
    throw std::runtime_error("camera.far must be > camera.near (" + number_text(camera.near) + "), not " +
                             number_text(camera.far));
  for (int c = 0; c < 4; ++c) check_unit("clear_color", clear_color[c]);
  check_input_file("mesh (--mesh)", mesh);
}

raster::ClearValues CommonOptions::clear_values() const {
  raster::ClearValues cv;
  for (int c = 0; c < 4; ++c) cv.colour[c] = clear_color[c];
  cv.depth = 1.f;
  return cv;
}

void TextureOptions::describe(ParamList& p) {
  p.value("texture-size", texture_size,
          "Size of the procedural textures (" + std::to_string(kMinTextureSize) + ".." +
              std::to_string(kMaxProceduralTextureSize) + ")");
  p.value("filter", filter, "Texture filter: nearest, bilinear, trilinear");
  p.flag("fast-pow", fast_pow, "Specular power by repeated squaring instead of pow");
  p.flag("fast-log2", fast_log2, "Texture LOD with a polynomial log2 (lambda off by < 1e-4)");
}

void TextureOptions::validate() const {
  check_range("--texture-size", texture_size, kMinTextureSize, kMaxProceduralTextureSize);
  try {
    parse_filter(filter);
  } catch (const std::invalid_argument&) {
    throw std::runtime_error("--filter must be nearest, bilinear or trilinear, not '" + filter + "'");
  }
}

void dump_textures(const std::string& dir, const std::vector<const SceneConfig*>& configs) {
  // everything loaded and encoded first: a bad input leaves nothing behind
  std::vector<TextureImage> images;
  for (const SceneConfig* c : configs) c->textures(images);
  std::vector<std::pair<std::string, std::vector<unsigned char>>> files;
  for (const TextureImage& t : images) {
    const std::string path = (fs::path(dir) / t.name).string();
    files.emplace_back(path, encode_png_rgba8(path, t.width, t.height, t.texels.data()));
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw std::runtime_error("--dump-textures: cannot create directory '" + dir + "'");
  for (const auto& [path, bytes] : files) write_file_atomic(path, bytes.data(), bytes.size());
}

}  // namespace scenes
