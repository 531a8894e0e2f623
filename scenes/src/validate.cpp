// Checks of the command-line values (see validate.h).
#include "scenes/validate.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "scenes/quality.h"

namespace scenes {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void bad(const std::string& option, const std::string& allowed, const std::string& given) {
  throw std::runtime_error(option + " must be " + allowed + ", not " + given);
}

void check_file(const char* option, const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw std::runtime_error(std::string(option) + " '" + path + "': file does not exist");
  if (fs::is_directory(st)) throw std::runtime_error(std::string(option) + " '" + path + "': is a directory");
}

}  // namespace

void check_threads(int threads) {
  if (threads < 0 || threads > kMaxThreads)
    bad("--threads", "0 (all cores) or 1.." + std::to_string(kMaxThreads), std::to_string(threads));
}

void check_spp(int spp) {
  if (spp < 1 || spp > kMaxSpp || !valid_spp(spp))
    bad("--spp", "a square (1, 4, 9, 16, ...) up to " + std::to_string(kMaxSpp), std::to_string(spp));
}

void check_range(const std::string& option, int value, int lo, int hi) {
  if (value < lo || value > hi)
    bad(option, "in " + std::to_string(lo) + ".." + std::to_string(hi), std::to_string(value));
}

void check_input_file(const std::string& option, const std::string& path) { check_file(option.c_str(), path); }

void check_input_dir(const std::string& option, const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw std::runtime_error(option + " '" + path + "': directory does not exist");
  if (!fs::is_directory(st)) throw std::runtime_error(option + " '" + path + "': not a directory");
}

std::string number_text(float value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

void check_open_range(const std::string& key, float value, float lo, float hi) {
  if (!(value > lo && value < hi))
    bad(key, "in (" + number_text(lo) + ", " + number_text(hi) + ")", number_text(value));
}

void check_closed_range(const std::string& key, float value, float lo, float hi) {
  if (!(value >= lo && value <= hi))
    bad(key, "in [" + number_text(lo) + ", " + number_text(hi) + "]", number_text(value));
}

namespace {
std::string vec_text(const glm::vec3& v) {
  return "[" + number_text(v.x) + ", " + number_text(v.y) + ", " + number_text(v.z) + "]";
}
}  // namespace

void check_finite_vec(const std::string& key, const glm::vec3& v) {
  if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) bad(key, "finite", vec_text(v));
}

void check_direction(const std::string& key, const glm::vec3& v) {
  check_finite_vec(key, v);
  if (v == glm::vec3(0.f)) bad(key, "a direction (not all zero)", vec_text(v));
}

}  // namespace scenes
