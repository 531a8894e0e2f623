// Parameters as JSON and text (params.h). A value is checked for its type and shape
// here; its range is the options struct's validate()'s (it knows how values relate,
// e.g. near < far).
#include "scenes/params.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace scenes {

namespace {

/// The float as the double of its shortest decimal form: 0.8f is written 0.8, not
/// 0.800000011920929, and reads back as 0.8f.
double shortest(float f) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf - 1, f);
  *r.ptr = '\0';
  return std::strtod(buf, nullptr);
}

/// A JSON value shown in a message, shortened.
std::string shown(const nlohmann::json& v) {
  std::string s = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

[[noreturn]] void wrong(const Param& p, const nlohmann::json& v) {
  throw std::invalid_argument(p.label() + " takes " + p.type_text() + ", not " + shown(v));
}

float number(const Param& p, const nlohmann::json& v, const nlohmann::json& whole) {
  if (!v.is_number()) wrong(p, whole);
  const double d = v.get<double>();
  if (!std::isfinite(d) || std::abs(d) > std::numeric_limits<float>::max())
    throw std::invalid_argument(p.label() + " takes finite numbers within float range, not " + shown(whole));
  return float(d);
}

}  // namespace

std::string Param::type_text() const {
  if (std::holds_alternative<bool*>(field)) return "true or false";
  if (std::holds_alternative<int*>(field)) return "a whole number";
  if (std::holds_alternative<std::string*>(field)) return "a string";
  const FloatBlock& b = std::get<FloatBlock>(field);
  if (b.rows == 0 && b.cols == 1) return "a number";
  if (b.rows == 0) return "an array of " + std::to_string(b.cols) + " numbers";
  return "an array of " + std::to_string(b.rows) + " arrays of " + std::to_string(b.cols) + " numbers";
}

std::string Param::value_text() const {
  if (const auto* b = std::get_if<bool*>(&field)) return (**b == flag_value) ? "true" : "false";
  if (const auto* i = std::get_if<int*>(&field)) return std::to_string(**i);
  if (const auto* s = std::get_if<std::string*>(&field)) return **s;
  return to_json().dump();
}

nlohmann::ordered_json Param::to_json() const {
  if (const auto* b = std::get_if<bool*>(&field)) return **b;
  if (const auto* i = std::get_if<int*>(&field)) return **i;
  if (const auto* s = std::get_if<std::string*>(&field)) return **s;
  const FloatBlock& b = std::get<FloatBlock>(field);
  if (b.rows == 0 && b.cols == 1) return shortest(*b.data);
  const auto row = [&](const float* d) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (int c = 0; c < b.cols; ++c) a.push_back(shortest(d[c]));
    return a;
  };
  if (b.rows == 0) return row(b.data);
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int r = 0; r < b.rows; ++r) a.push_back(row(b.data + r * b.cols));
  return a;
}

void Param::from_json(const nlohmann::json& v) const {
  if (auto* b = std::get_if<bool*>(&field)) {
    if (!v.is_boolean()) wrong(*this, v);
    **b = v.get<bool>();
  } else if (auto* i = std::get_if<int*>(&field)) {
    if (!v.is_number_integer()) {
      // 64.0 is a whole number too; 64.5 and 1e10 are not
      if (!v.is_number_float() || v.get<double>() != std::floor(v.get<double>())) wrong(*this, v);
    }
    const double d = v.get<double>();
    if (d < std::numeric_limits<int>::min() || d > std::numeric_limits<int>::max())
      throw std::invalid_argument(label() + " takes a whole number within 32 bits, not " + shown(v));
    **i = int(v.get<int64_t>());
  } else if (auto* s = std::get_if<std::string*>(&field)) {
    if (!v.is_string()) wrong(*this, v);
    **s = v.get<std::string>();
  } else {
    const FloatBlock& b = std::get<FloatBlock>(field);
    if (b.rows == 0 && b.cols == 1) {
      *b.data = number(*this, v, v);
      return;
    }
    const auto row = [&](const nlohmann::json& a, float* out) {
      if (!a.is_array() || int(a.size()) != b.cols) wrong(*this, v);
      for (int c = 0; c < b.cols; ++c) out[c] = number(*this, a[c], v);
    };
    // everything parsed before the field changes
    std::vector<float> values(size_t(b.size()));
    if (b.rows == 0) {
      row(v, values.data());
    } else {
      if (!v.is_array() || int(v.size()) != b.rows) wrong(*this, v);
      for (int r = 0; r < b.rows; ++r) row(v[r], values.data() + r * b.cols);
    }
    std::copy(values.begin(), values.end(), b.data);
  }
}

void Param::from_text(const std::string& text) const {
  // NaN and Infinity are not JSON: they fail to parse and are refused below
  nlohmann::json v = nlohmann::json::parse(text, nullptr, false);
  if (std::holds_alternative<std::string*>(field) && (v.is_discarded() || !v.is_string())) {
    *std::get<std::string*>(field) = text;
    return;
  }
  if (v.is_discarded()) {
    std::string t = text.size() > 60 ? text.substr(0, 57) + "..." : text;
    throw std::invalid_argument(label() + " takes " + type_text() + ", not '" + t + "' (not a JSON value)");
  }
  from_json(v);
}

}  // namespace scenes
