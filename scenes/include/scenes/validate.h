// validate.h: checks of the command-line values, run before anything is written.
//
// Each check throws std::runtime_error with a one-line message naming the option,
// the allowed values and the value given.
#pragma once

#include <glm/vec3.hpp>
#include <string>

namespace scenes {

/// --threads: 0 = all cores, else 1..kMaxThreads worker threads.
inline constexpr int kMaxThreads = 1024;
/// --cube-size: env's reflection cube-map faces, 1..kMaxCubeSize (6 bordered faces
/// of 4096^2 with mips are 537 MB).
inline constexpr int kMaxCubeSize = 4096;
/// --texture-size: the procedural textures (bricks need 16), kMinTextureSize..kMaxProceduralTextureSize.
inline constexpr int kMinTextureSize = 16;
inline constexpr int kMaxProceduralTextureSize = 4096;
/// --spp: a square up to kMaxSpp.
inline constexpr int kMaxSpp = 4096;

/// Checks --threads.
void check_threads(int threads);
/// Checks an --spp the user gave: a square 1, 4, 9, ... up to kMaxSpp.
void check_spp(int spp);
/// Checks that an integer option lies in lo..hi.
void check_range(const std::string& option, int value, int lo, int hi);
/// Checks an input file option (empty: not given): it exists and is not a directory.
/// Its contents are checked when it is loaded, which also happens before anything
/// is written.
void check_input_file(const std::string& option, const std::string& path);
/// Checks an input directory option (empty: not given): it exists and is a directory.
void check_input_dir(const std::string& option, const std::string& path);

/// A float as the shortest text that reads back as the same float ("0.8").
std::string number_text(float value);
/// Checks lo < value < hi (NaN fails).
void check_open_range(const std::string& key, float value, float lo, float hi);
/// Checks lo <= value <= hi (NaN fails).
void check_closed_range(const std::string& key, float value, float lo, float hi);
/// Checks 0 <= value <= 1, a colour channel or a ratio.
inline void check_unit(const std::string& key, float value) { check_closed_range(key, value, 0.f, 1.f); }
/// Checks that every component is finite.
void check_finite_vec(const std::string& key, const glm::vec3& v);
/// Checks that v is finite and not zero (a direction).
void check_direction(const std::string& key, const glm::vec3& v);

}  // namespace scenes
