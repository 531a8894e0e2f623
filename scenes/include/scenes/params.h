// params.h: a scene's parameters by name, bound to the fields of its options struct.
//
// Each scene's options struct lists its parameters once, in its describe() member:
// key, field and help, and for some a command-line option. Keys ("camera.fov",
// "env.cube_size") are what --set, --print-scene and --scene-file speak: their values
// are JSON (numbers, arrays of numbers, strings, booleans). A command-line option
// ("--cube-size") is a shorthand for a key, or a render knob that has no key (not a
// lab parameter, so not part of the scene document). The command line takes its
// options from these lists, so a new parameter needs no edit outside its scene, and
// an option or key given for a scene that has no such parameter is an error rather
// than silently ignored.
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

namespace scenes {

/// A fixed-shape block of floats a parameter is bound to: a number (rows 0, cols 1),
/// an array of cols numbers (rows 0) or rows arrays of cols numbers.
struct FloatBlock {
  float* data;
  int rows, cols;
  int size() const { return (rows ? rows : 1) * cols; }
};

/// One parameter: a named field of an options struct.
struct Param {
  std::string key;   ///< the scene document's key, e.g. "env.cube_size"; empty: a command-line knob only
  std::string name;  ///< the command-line option without its dashes, e.g. "cube-size"; empty: no option
  std::string help;
  std::variant<bool*, int*, std::string*, FloatBlock> field;
  /// bool fields given as a command-line flag: giving the flag sets the field to this
  /// value (false for a "no-..." flag that turns something off)
  bool flag_value = true;

  bool is_flag() const { return std::holds_alternative<bool*>(field); }
  /// The field's value as text (a flag: whether it is set as the flag sets it).
  std::string value_text() const;
  /// The field's value as JSON (a bool field: its value, not the flag's sense). Floats
  /// are written with the fewest digits that read back as the same float.
  nlohmann::ordered_json to_json() const;
  /// Sets the field from JSON. Throws std::invalid_argument naming the key, what was
  /// given and what the key takes, for a value of another type or shape.
  void from_json(const nlohmann::json& value) const;
  /// Sets the field from --set's VALUE: JSON, or for a text field any text that is not
  /// a JSON string (a path need not be quoted). Throws std::invalid_argument.
  void from_text(const std::string& text) const;
  /// What the field takes, e.g. "an array of 3 numbers" (for messages and --help).
  std::string type_text() const;
  /// The key, or the option for a knob: what messages name.
  std::string label() const { return key.empty() ? "--" + name : key; }

  /// Adds a command-line shorthand to a keyed parameter (a bool field: a flag that
  /// sets it to `sets`).
  Param& option(std::string option_name, bool sets = true) {
    name = std::move(option_name);
    flag_value = sets;
    return *this;
  }
};

/// The parameters one options struct declares, in order.
class ParamList {
 public:
  /// A command-line flag without a key: given, it sets field to `sets`.
  void flag(std::string name, bool& field, std::string help, bool sets = true) {
    params_.push_back({"", std::move(name), std::move(help), &field, sets});
  }
  /// A command-line option without a key.
  void value(std::string name, int& field, std::string help) {
    params_.push_back({"", std::move(name), std::move(help), &field});
  }
  void value(std::string name, std::string& field, std::string help) {
    params_.push_back({"", std::move(name), std::move(help), &field});
  }
  /// A keyed parameter (a lab parameter of the scene document). The returned
  /// reference is valid until the next addition (for .option()).
  Param& key(std::string key, bool& field, std::string help) { return add(std::move(key), &field, std::move(help)); }
  Param& key(std::string key, int& field, std::string help) { return add(std::move(key), &field, std::move(help)); }
  Param& key(std::string key, std::string& field, std::string help) {
    return add(std::move(key), &field, std::move(help));
  }
  Param& key(std::string key, float& field, std::string help) {
    return add(std::move(key), FloatBlock{&field, 0, 1}, std::move(help));
  }
  Param& key(std::string key, glm::vec3& field, std::string help) {
    return add(std::move(key), FloatBlock{&field.x, 0, 3}, std::move(help));
  }
  Param& key(std::string key, glm::vec4& field, std::string help) {
    return add(std::move(key), FloatBlock{&field.x, 0, 4}, std::move(help));
  }
  template <size_t N>
  Param& key(std::string key, std::array<glm::vec4, N>& field, std::string help) {
    return add(std::move(key), FloatBlock{&field[0].x, int(N), 4}, std::move(help));
  }

  const std::vector<Param>& params() const { return params_; }
  /// The parameter with that command-line option name, or null.
  const Param* find(const std::string& name) const {
    for (const Param& p : params_)
      if (!p.name.empty() && p.name == name) return &p;
    return nullptr;
  }
  /// The keys, comma-separated (for messages).
  std::string key_list() const {
    std::string out;
    for (const Param& p : params_)
      if (!p.key.empty()) out += (out.empty() ? "" : ", ") + p.key;
    return out;
  }
  /// The parameter with that key, or null.
  const Param* find_key(const std::string& key) const {
    for (const Param& p : params_)
      if (!p.key.empty() && p.key == key) return &p;
    return nullptr;
  }

 private:
  template <class Field>
  Param& add(std::string key, Field field, std::string help) {
    params_.push_back({std::move(key), "", std::move(help), field});
    return params_.back();
  }
  std::vector<Param> params_;
};

}  // namespace scenes
