// registry.h: the scenes by name, each with its options and its parameters.
//
// A scene is a Scene subclass, an options struct with a describe() member listing
// its parameters (params.h), and a SceneType naming it; src/registry.cpp lists the
// SceneTypes, the one place a new scene is added (docs/extending.md). The command
// line builds its scene options from these lists.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scenes/params.h"
#include "scenes/scene.h"

namespace scenes {

/// A texture as --dump-textures writes it: RGBA8 texels, the file's top row first.
struct TextureImage {
  std::string name;  ///< file name, e.g. "albedo.png"
  int width = 0, height = 0;
  std::vector<uint32_t> texels;
};

/// One scene's options, behind an interface: what the command line fills by name.
class SceneConfig {
 public:
  virtual ~SceneConfig() = default;
  /// The parameters, bound to this config's options.
  virtual ParamList params() = 0;
  /// The scene with these options. Throws std::runtime_error for inputs that cannot
  /// be used (missing or corrupt files, sizes out of range).
  virtual std::unique_ptr<Scene> make() const = 0;
  /// Checks the options' values (ranges, that input files exist); throws
  /// std::runtime_error with one line naming the option, what is allowed and what was
  /// given.
  virtual void validate() const = 0;
  /// Appends the textures the scene would use with these options (none for a scene
  /// without textures); loads the files they come from. Throws std::runtime_error.
  virtual void textures(std::vector<TextureImage>& out) const {}
};

/// The SceneConfig of an options struct O: O::describe lists the parameters,
/// O::validate (if it has one) checks them, make_fn builds the scene, textures_fn
/// (optional) lists its textures.
template <class O>
class ConfigOf final : public SceneConfig {
 public:
  using MakeFn = std::unique_ptr<Scene> (*)(const O&);
  using TexturesFn = void (*)(const O&, std::vector<TextureImage>&);
  ConfigOf(MakeFn make_fn, TexturesFn textures_fn = nullptr) : make_(make_fn), textures_(textures_fn) {}
  ParamList params() override {
    ParamList p;
    options.describe(p);
    return p;
  }
  void validate() const override {
    if constexpr (requires(const O& o) { o.validate(); }) options.validate();
  }
  std::unique_ptr<Scene> make() const override { return make_(options); }
  void textures(std::vector<TextureImage>& out) const override {
    if (textures_) textures_(options, out);
  }
  O options;

 private:
  MakeFn make_;
  TexturesFn textures_;
};

/// A registered scene.
struct SceneType {
  std::string name;
  std::string description;                               ///< one line, for --list-scenes and --help
  std::function<std::unique_ptr<SceneConfig>()> config;  ///< its default options
};

/// Every scene, the default first.
const std::vector<SceneType>& scene_types();

/// The scene names, default first.
std::vector<std::string> scene_names();

/// The type of the scene called name. Throws std::invalid_argument naming the known
/// scenes for an unknown name.
const SceneType& scene_type(std::string_view name);

/// Scene parameters by name, values as text: {"cube-size", "128"}, {"no-helpers", ""}.
using ParamValues = std::vector<std::pair<std::string, std::string>>;

/// Sets the parameter of c with key or command-line name `name` from text: a key
/// takes JSON (Param::from_text); a flag "" or "true" (set as the flag sets it) or
/// "false"; an integer option a whole number. Throws std::invalid_argument naming the
/// parameter for a name c does not have or a value that does not parse.
void set_param(SceneConfig& c, const std::string& name, const std::string& text);

/// The scene called name with its default options and `values` set on them; with
/// skip_unknown, parameters the scene does not have are skipped instead of an error
/// (one list of knobs for several scenes).
std::unique_ptr<Scene> make_scene(std::string_view name, const ParamValues& values = {}, bool skip_unknown = false);

/// The scene document (--print-scene): {"scene": name, then every keyed parameter of
/// c in its order with its value}. Applied to the defaults of that scene
/// (apply_scene_document) it gives the same options.
nlohmann::ordered_json scene_document(const std::string& scene, SceneConfig& c);

/// Sets the keys of a scene document on c: an object whose keys are c's keys
/// ("camera.fov") or objects of them ({"camera": {"fov": 60}}), all optional; "scene"
/// is the caller's. Every key is checked before any value is set. Throws
/// std::invalid_argument naming `source`, the key and the value, for a key c does not
/// have or a value of the wrong type.
void apply_scene_document(SceneConfig& c, const nlohmann::json& doc, const std::string& source);

/// Reads a scene document from a JSON file. Throws std::runtime_error naming the file
/// for a missing or unreadable file, a JSON syntax error (with its byte offset) or a
/// document that is not an object.
nlohmann::json read_scene_file(const std::string& path);

/// Writes the textures of the given scene configs to dir (created if needed) as PNG
/// files: the union of their files (bump: albedo.png, normal.png, height.png; env:
/// px.png ... nz.png). Every texture is loaded and encoded before the directory is
/// created or anything written, and each file is written safely (write_file_atomic).
/// Throws std::runtime_error.
void dump_textures(const std::string& dir, const std::vector<const SceneConfig*>& configs);

}  // namespace scenes
