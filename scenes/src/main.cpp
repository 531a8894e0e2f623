// raster-render: renders the scenes of docs/scenes.md to image files.
//
// Errors in the input (options, files) are reported in one line on stderr with a
// non-zero exit code; no partial output file is ever left behind.
#include <tbb/info.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <list>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "lanes/lanes.h"
#include "metrics/compare.h"
#include "raster/fixed_point.h"
#include "scenes/output.h"
#include "scenes/quality.h"
#include "scenes/registry.h"
#include "scenes/scene.h"
#include "scenes/validate.h"

namespace {

struct Options {
  std::string scene = "toon";
  int width = 1920;
  int height = 1080;
  double time = 0.0;
  int threads = 0;
  std::string out;
  int frames = 1;
  int frame_start = 0;
  int frame_end = 0;
  int frame_step = 1;
  double fps = 60.0;
  bool range = false;  // --frame-start/--frame-end given
  int warmup = 0;
  bool stats = false;
  bool quiet = false;
  std::string shading = "auto";
  std::string quality = "seed";
  int spp = 0;  // 0: 1 for seed, 64 for reference
  bool spp_given = false;
  bool adaptive = false;
  int adaptive_threshold = 4;
  std::string dump_textures;
  bool exr_window_depth = false;
  bool scene_given = false;  // --scene given (else the scene file's or the default)
  std::string scene_file;
  std::vector<std::string> sets;  // --set KEY=VALUE
  bool print_scene = false;
};

/// The scene parameters of the command line: one option per parameter name over all
/// scenes (registry.h), each bound to a value of its type, applied after parsing to
/// the chosen scene's options.
class SceneParams {
 public:
  explicit SceneParams(CLI::App& app) {
    for (const auto& type : scenes::scene_types()) configs_.push_back(type.config());
    for (size_t k = 0; k < configs_.size(); ++k) {
      const scenes::ParamList list = configs_[k]->params();
      for (const scenes::Param& p : list.params()) {
        if (p.name.empty()) continue;  // a key without a shorthand: --set and --scene-file only
        Entry* e = find(p.name);
        if (!e) {
          entries_.push_back({p.name, p, {}, nullptr, "", 0, false});
          e = &entries_.back();
        } else if (e->param.field.index() != p.field.index()) {
          throw std::logic_error("scene parameter --" + p.name + " has two types");
        }
        e->scenes.push_back(scenes::scene_types()[k].name);
      }
    }
    const size_t all = configs_.size();
    for (Entry& e : entries_) {
      std::string help = e.param.help;
      if (e.scenes.size() < all) {
        std::string list;
        for (const auto& n : e.scenes) list += (list.empty() ? "" : ", ") + n;
        help = list + ": " + help;
      }
      const std::string flag = "--" + e.name;
      if (e.param.is_flag()) {
        e.option = app.add_flag(flag, e.flag, help);
      } else if (std::holds_alternative<int*>(e.param.field)) {
        e.integer = *std::get<int*>(e.param.field);
        e.option = app.add_option(flag, e.integer, help)->capture_default_str();
      } else {
        e.text = *std::get<std::string*>(e.param.field);
        e.option = app.add_option(flag, e.text, help);
        if (!e.text.empty()) e.option->capture_default_str();
      }
    }
  }

  /// The scene document of --scene-file (null: none) and the --set KEY=VALUE list.
  void set_overrides(nlohmann::json document, std::string document_path, std::vector<std::string> sets) {
    document_ = std::move(document);
    document_path_ = std::move(document_path);
    sets_ = std::move(sets);
  }

  /// The options of scene `name`: its defaults, then the scene file, then the
  /// command-line shorthands, then --set. Throws for a parameter or key the scene does
  /// not have, or a value of the wrong type.
  scenes::SceneConfig& config(const std::string& name) {
    scenes::SceneConfig& c = *configs_[index(name)];
    if (!document_.is_null()) scenes::apply_scene_document(c, document_, "--scene-file '" + document_path_ + "'");
    const scenes::ParamList list = c.params();
    for (const Entry& e : entries_) {
      if (e.option->count() == 0) continue;
      const scenes::Param* p = list.find(e.name);
      if (!p) {
        std::string where;
        for (const auto& n : e.scenes) where += (where.empty() ? "" : ", ") + n;
        throw std::runtime_error("--" + e.name + " does not apply to --scene " + name + " (only to " + where + ")");
      }
      apply(e, *p);
    }
    for (const std::string& s : sets_) {
      const auto [key, value] = split_set(s);
      const scenes::Param* p = list.find_key(key);
      if (!p)
        throw std::runtime_error("--set " + key + ": --scene " + name +
                                 " has no such key (its keys: " + list.key_list() + ")");
      p->from_text(value);
    }
    return c;
  }

  /// Whether flag ("--cube-size") is a scene parameter of some scene.
  bool is_param(const std::string& flag) const {
    for (const Entry& e : entries_)
      if ("--" + e.name == flag) return true;
    return false;
  }

  /// Every scene's options with those of the given parameters and --set keys it has
  /// (--dump-textures); a key no scene has is an error.
  std::vector<const scenes::SceneConfig*> all_configs() {
    std::vector<const scenes::SceneConfig*> out;
    std::vector<bool> used(sets_.size(), false);
    for (auto& c : configs_) {
      const scenes::ParamList list = c->params();
      for (const Entry& e : entries_)
        if (e.option->count() > 0)
          if (const scenes::Param* p = list.find(e.name)) apply(e, *p);
      for (size_t k = 0; k < sets_.size(); ++k) {
        const auto [key, value] = split_set(sets_[k]);
        if (const scenes::Param* p = list.find_key(key)) {
          p->from_text(value);
          used[k] = true;
        }
      }
      out.push_back(c.get());
    }
    for (size_t k = 0; k < sets_.size(); ++k)
      if (!used[k]) throw std::runtime_error("--set " + split_set(sets_[k]).first + ": no scene has such a key");
    return out;
  }

  /// KEY and VALUE of "KEY=VALUE"; throws without '=' or without a key.
  static std::pair<std::string, std::string> split_set(const std::string& s) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::runtime_error("--set takes KEY=VALUE (e.g. camera.fov=60), not '" + s + "'");
    return {s.substr(0, eq), s.substr(eq + 1)};
  }

 private:
  struct Entry {
    std::string name;
    scenes::Param param;  // the first scene's, for its type and help
    std::vector<std::string> scenes;
    CLI::Option* option;
    std::string text;
    int integer;
    bool flag;
  };
  Entry* find(const std::string& name) {
    for (Entry& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }
  size_t index(const std::string& name) const {
    const auto& types = scenes::scene_types();
    for (size_t k = 0; k < types.size(); ++k)
      if (types[k].name == name) return k;
    scenes::scene_type(name);  // throws, naming the known scenes
    return 0;
  }
  static void apply(const Entry& e, const scenes::Param& p) {
    if (auto* b = std::get_if<bool*>(&p.field))
      **b = p.flag_value;
    else if (auto* i = std::get_if<int*>(&p.field))
      **i = e.integer;
    else
      *std::get<std::string*>(p.field) = e.text;
  }
  std::vector<std::unique_ptr<scenes::SceneConfig>> configs_;
  std::list<Entry> entries_;
  nlohmann::json document_;
  std::string document_path_;
  std::vector<std::string> sets_;  // stable addresses: CLI11 keeps pointers to their values
};

/// The build: project version and git commit (configure time), the lane
/// architecture and width of the packets, the instruction set compiled for.
struct BuildInfo {
  static constexpr const char* version = RASTER_VERSION;
  static constexpr const char* commit = RASTER_GIT_COMMIT;
  static constexpr const char* simd_arch = lanes::ArchOf<lanes::kLanes>::name;
  static constexpr int lanes = lanes::kLanes;
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__) && defined(__AVX512DQ__)
  static constexpr const char* isa = "x86-64-v4 (AVX-512)";
#elif defined(__AVX2__) && defined(__FMA__)
  static constexpr const char* isa = "x86-64-v3 (AVX2, FMA)";
#elif defined(__SSE4_2__)
  static constexpr const char* isa = "x86-64-v2 (SSE4.2)";
#elif defined(__x86_64__)
  static constexpr const char* isa = "x86-64 (SSE2)";
#else
  static constexpr const char* isa = "generic";
#endif
};

void progress(int done, int total, const char* what = "frames") {
  const int width = 40;
  const int filled = total ? int(int64_t(done) * width / total) : width;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d %s", filled, "########################################", width - filled, "",
               done, total, what);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

/// The frames of a run: `count` frame numbers first, first + step, ...
struct FrameRange {
  int first = 0, step = 1, count = 1;
  int number(int k) const { return first + k * step; }
  int last() const { return number(count - 1); }
};

/// The frames --frames or --frame-start/--frame-end/--frame-step ask for; throws for
/// values out of range.
FrameRange frame_range(const Options& o) {
  if (!std::isfinite(o.fps) || o.fps <= 0.0) throw std::runtime_error("--fps must be a finite number > 0");
  if (!o.range) {
    if (o.frames < 1) throw std::runtime_error("--frames must be at least 1");
    return {0, 1, o.frames};
  }
  if (o.frame_start < 0) throw std::runtime_error("--frame-start must be >= 0, not " + std::to_string(o.frame_start));
  if (o.frame_end < o.frame_start)
    throw std::runtime_error("--frame-end (" + std::to_string(o.frame_end) + ") must be >= --frame-start (" +
                             std::to_string(o.frame_start) + ")");
  if (o.frame_step < 1)
    throw std::runtime_error("--frame-step must be at least 1, not " + std::to_string(o.frame_step));
  return {o.frame_start, o.frame_step, int((int64_t(o.frame_end) - o.frame_start) / o.frame_step + 1)};
}

/// The longest animation time accepted, in seconds. Up to it a frame's time (double,
/// ulp 1.2e-7 s at 1e9) resolves the frame step 1/fps and the scenes' angles are
/// reduced exactly in double (camera.h: animation_angle), so every frame is its own
/// image; beyond it that is neither tested nor, for ever larger times, true.
constexpr double kMaxTime = 1e9;

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

/// "--frames 3" or "--frame-start 0 --frame-end 7", as the range was given.
std::string range_text(const Options& o) {
  if (!o.range) return "--frames " + std::to_string(o.frames);
  std::string t = "--frame-start " + std::to_string(o.frame_start) + " --frame-end " + std::to_string(o.frame_end);
  if (o.frame_step != 1) t += " --frame-step " + std::to_string(o.frame_step);
  return t;
}

/// Throws when --time, or the time of the last frame (--time + last / --fps), is
/// beyond kMaxTime.
void check_time_range(const Options& o, const FrameRange& frames) {
  const char* why =
      " (the range in which frame times resolve the frame step and animation angles keep double precision)";
  if (o.time > kMaxTime)
    throw std::runtime_error("--time must be at most 1e9 s" + std::string(why) + ", not " + number_text(o.time));
  const double last = o.time + frames.last() / o.fps;
  if (!(last <= kMaxTime))
    throw std::runtime_error("frame " + std::to_string(frames.last()) + " of " + range_text(o) +
                             " is at t = --time + " + std::to_string(frames.last()) +
                             " / --fps = " + number_text(last) + " s: frame times must be at most 1e9 s" + why);
}

/// The scene --scene-file names, if any, and the document set on params; throws for
/// a file that cannot be read, or a scene that contradicts --scene.
void load_scene_file(Options& o, SceneParams& params) {
  nlohmann::json doc;
  if (!o.scene_file.empty()) {
    doc = scenes::read_scene_file(o.scene_file);
    if (const auto it = doc.find("scene"); it != doc.end()) {
      if (!it->is_string())
        throw std::runtime_error("--scene-file '" + o.scene_file + "': \"scene\" must be a scene name (a string)");
      const std::string named = it->get<std::string>();
      if (o.scene_given && named != o.scene)
        throw std::runtime_error("--scene-file '" + o.scene_file + "' is for scene '" + named + "', not --scene " +
                                 o.scene);
      o.scene = named;
    }
  }
  params.set_overrides(std::move(doc), o.scene_file, o.sets);
}

int run(Options& o, SceneParams& params) {
  const auto start = std::chrono::steady_clock::now();
  scenes::install_interrupt_cleanup();
  load_scene_file(o, params);
  if (o.print_scene) {
    scenes::SceneConfig& config = params.config(o.scene);
    config.validate();
    std::printf("%s\n", scenes::scene_document(o.scene, config)
                            .dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace)
                            .c_str());
    return 0;
  }
  if (o.width < 1 || o.width > raster::kMaxImageSize || o.height < 1 || o.height > raster::kMaxImageSize)
    throw std::runtime_error("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                             " is out of range (1.." + std::to_string(raster::kMaxImageSize) + " per side)");
  if (!std::isfinite(o.time) || o.time < 0.0) throw std::runtime_error("--time must be a finite number >= 0");
  const FrameRange frames = frame_range(o);
  check_time_range(o, frames);
  if (o.warmup < 0) throw std::runtime_error("--warmup must be >= 0");
  scenes::check_threads(o.threads);
  if (o.spp_given) scenes::check_spp(o.spp);
  if (!o.dump_textures.empty()) {
    // only the textures: each scene's, with the parameters given that it has; all
    // checked and loaded before anything is written
    const auto configs = params.all_configs();
    for (const scenes::SceneConfig* c : configs) c->validate();
    scenes::dump_textures(o.dump_textures, configs);
    return 0;
  }
  // what is written: every frame where --out numbers frames; else the one frame, or
  // with --stats the first one where --out names a file and none without --out
  const std::string out = o.out.empty() ? o.scene + ".png" : o.out;
  const bool sequence = scenes::frame_fields(out) > 0;
  const bool write = !(o.stats && o.out.empty());
  if (frames.count > 1 && !sequence && !o.stats)
    throw std::runtime_error(range_text(o) + " renders " + std::to_string(frames.count) + " frames: --out '" + out +
                             "' needs a frame number ('#' or %d, e.g. frame_####.png), or --stats to time them");
  if (write) {
    scenes::check_writable(scenes::frame_path(out, frames.first));
    if (sequence) scenes::check_writable(scenes::frame_path(out, frames.last()));
  }
  scenes::SceneConfig& config = params.config(o.scene);
  config.validate();
  const bool exr = scenes::output_format(out) == "exr";
  if (o.exr_window_depth && !exr) throw std::runtime_error("--exr-window-depth applies to an .exr --out only");

  auto scene = config.make();
  scenes::QualitySettings q;
  using Shading = raster::FrameOptions::Shading;
  if (o.shading == "auto")
    q.shading = Shading::kAuto;
  else if (o.shading == "forward")
    q.shading = Shading::kForward;
  else if (o.shading == "deferred")
    q.shading = Shading::kDeferred;
  else
    throw std::runtime_error("--shading must be auto, forward or deferred");
  if (o.quality != "seed" && o.quality != "reference") throw std::runtime_error("--quality must be seed or reference");
  q.reference = o.quality == "reference";
  q.spp = o.spp > 0 ? o.spp : (q.reference ? 64 : 1);
  if (!scenes::valid_spp(q.spp)) throw std::runtime_error("--spp must be a square (1, 4, 9, 16, ...) up to 4096");
  if (o.adaptive_threshold < 0 || o.adaptive_threshold > 510)
    throw std::runtime_error("--adaptive-threshold must be in 0..510");
  if (o.adaptive && q.spp == 1) throw std::runtime_error("--adaptive needs --spp > 1 (the samples of refined pixels)");
  q.adaptive = o.adaptive;
  q.adaptive_threshold = o.adaptive_threshold;
  raster::Renderer renderer(o.threads);
  scenes::FrameImage img(o.width, o.height, exr);
  img.exr_window_depth = o.exr_window_depth;

  // frame f at t + f/fps (in double: --frames' frame i at t + i/60 as always)
  const auto time_of = [&](int f) { return o.time + f / o.fps; };
  for (int i = 0; i < o.warmup; ++i) scenes::render_quality(*scene, renderer, img, time_of(frames.first), q);

  const bool tty = isatty(STDERR_FILENO) && !o.quiet;
  const bool show_progress = frames.count > 1 && tty;
  // one long frame (many samples): a bar over its samples instead
  if (frames.count == 1 && o.warmup == 0 && q.spp > 16 && tty)
    q.progress = [](int done, int total) { progress(done, total, "samples"); };
  std::vector<double> ms;
  std::string first_written, last_written;
  for (int k = 0; k < frames.count; ++k) {
    const int f = frames.number(k);
    const auto t0 = std::chrono::steady_clock::now();
    scenes::render_quality(*scene, renderer, img, time_of(f), q);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (write && (k == 0 || sequence)) {
      last_written = scenes::frame_path(out, f);
      scenes::write_image(last_written, img);
      if (k == 0) first_written = last_written;
    }
    if (show_progress) progress(k + 1, frames.count);
  }
  const auto c = scene->counters();
  if (c.non_finite > 0 && !o.quiet)
    std::fprintf(stderr, "warning: %lld triangles with non-finite vertices were dropped\n",
                 static_cast<long long>(c.non_finite));
  if (o.stats) {
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    const size_t n = s.size();
    const double median = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
    // the whole configuration that affects the time, then the figures
    nlohmann::ordered_json j;
    j["scene"] = scene->name();
    j["width"] = o.width;
    j["height"] = o.height;
    j["threads"] = renderer.threads();
    j["frames"] = frames.count;
    j["frame_start"] = frames.first;
    j["frame_end"] = frames.last();
    j["frame_step"] = frames.step;
    j["fps"] = o.fps;
    j["time"] = o.time;
    j["warmup"] = o.warmup;
    j["quality"] = o.quality;
    j["spp"] = q.spp;
    j["adaptive"] = q.adaptive;
    j["adaptive_threshold"] = q.adaptive_threshold;
    j["shading"] = o.shading;
    // the scene's keys with their values (as --print-scene), then its knobs by option name
    nlohmann::ordered_json scene_params = nlohmann::ordered_json::object();
    const scenes::ParamList list = config.params();
    for (const scenes::Param& p : list.params()) {
      if (!p.key.empty())
        scene_params[p.key] = p.to_json();
      else if (p.is_flag())
        scene_params[p.name] = p.value_text() == "true";
      else
        scene_params[p.name] = p.to_json();
    }
    j["params"] = std::move(scene_params);
    j["version"] = BuildInfo::version;
    j["commit"] = BuildInfo::commit;
    j["simd_arch"] = BuildInfo::simd_arch;
    j["lanes"] = BuildInfo::lanes;
    j["isa"] = BuildInfo::isa;
    j["ms_median"] = median;
    j["ms_min"] = s.front();
    j["ms_max"] = s.back();
    // bytes that are not UTF-8 (a --sky path) as U+FFFD: dump() would throw
    std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
  }
  if (!o.quiet) {
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string n = std::to_string(frames.count) + (frames.count == 1 ? " frame" : " frames");
    if (!write)
      std::fprintf(stderr, "raster-render: rendered %s, no image written (%.2f s)\n", n.c_str(), secs);
    else if (sequence && first_written != last_written)
      std::fprintf(stderr, "raster-render: wrote %s .. %s (%s, %.2f s)\n", first_written.c_str(), last_written.c_str(),
                   n.c_str(), secs);
    else if (frames.count > 1)
      std::fprintf(stderr, "raster-render: wrote %s (the first of %s, %.2f s)\n", first_written.c_str(), n.c_str(),
                   secs);
    else
      std::fprintf(stderr, "raster-render: wrote %s (%s, %.2f s)\n", first_written.c_str(), n.c_str(), secs);
  }
  return 0;
}

/// The options of --compare.
struct CompareCli {
  std::string diff_out;
  double ppd = metrics::pixels_per_degree(0.7, 0.7, 3840.0);
  std::string mode = "auto";
};

/// --compare A B: one JSON line on stdout; with --diff-out the FLIP error map. Every
/// option is checked, and the map's file, before anything is computed.
int run_compare(const std::string& a, const std::string& b, const CompareCli& c) {
  if (!std::isfinite(c.ppd) || c.ppd <= 0.0)
    throw std::runtime_error("--flip-ppd must be a finite number > 0, not " + number_text(c.ppd));
  metrics::CompareOptions o;
  o.ppd = c.ppd;
  if (c.mode == "auto")
    o.flip_mode = metrics::FlipMode::kAuto;
  else if (c.mode == "ldr")
    o.flip_mode = metrics::FlipMode::kLdr;
  else if (c.mode == "hdr")
    o.flip_mode = metrics::FlipMode::kHdr;
  else
    throw std::runtime_error("--flip-mode must be auto, ldr or hdr, not '" + c.mode + "'");
  std::vector<float> map;
  if (!c.diff_out.empty()) {
    if (scenes::output_format(c.diff_out) != "png")
      throw std::runtime_error("--diff-out must name a .png file, not '" + c.diff_out + "'");
    scenes::check_writable(c.diff_out);
    o.error_map = &map;
  }
  const metrics::ImageDiff d = metrics::compare_images(a, b, o);
  if (!c.diff_out.empty()) {
    const std::vector<uint32_t> texels = metrics::magma_rgba8(map, d.width, d.height);
    const std::vector<unsigned char> png = scenes::encode_png_rgba8(c.diff_out, d.width, d.height, texels.data());
    scenes::write_file_atomic(c.diff_out, png.data(), png.size());
  }
  std::printf("%s\n", metrics::to_json(d).c_str());
  return 0;
}

/// The options given that do not apply to the chosen mode: the first one as a
/// one-line message, or "" when all apply.
std::string inapplicable(const CLI::App& app, const SceneParams& params, const Options& o) {
  const auto given = [&](const char* name) { return app.count(name) > 0; };
  std::vector<std::string> names;
  for (const CLI::Option* opt : app.get_options())
    if (opt->count() > 0) names.push_back(opt->get_name());
  // printing modes first: they apply beside anything
  const auto compare_option = [](const std::string& n) {
    return n == "--diff-out" || n == "--flip-ppd" || n == "--flip-mode";
  };
  if (given("--compare")) {
    for (const std::string& n : names)
      if (n != "--compare" && n != "--quiet" && !compare_option(n)) return n + " does not apply to --compare";
    return "";
  }
  if (given("--print-scene")) {
    for (const std::string& n : names)
      if (n != "--print-scene" && n != "--scene" && n != "--scene-file" && n != "--set" && n != "--quiet" &&
          !params.is_param(n))
        return n + " does not apply to --print-scene";
    return "";
  }
  for (const std::string& n : names)
    if (compare_option(n)) return n + " applies to --compare only";
  if (given("--dump-textures")) {
    for (const std::string& n : names)
      if (n != "--dump-textures" && n != "--quiet" && n != "--set" && !params.is_param(n))
        return n + " does not apply to --dump-textures";
    return "";
  }
  if (given("--frames") && o.range)
    return "--frames does not apply with --frame-start/--frame-end (give one or the other)";
  if ((given("--frame-start") || given("--frame-end")) && !o.range)
    return given("--frame-start") ? "--frame-start needs --frame-end" : "--frame-end needs --frame-start";
  if (given("--frame-step") && !o.range) return "--frame-step does not apply without --frame-start/--frame-end";
  if (given("--adaptive-threshold") && !o.adaptive) return "--adaptive-threshold does not apply without --adaptive";
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"raster-render: a software rasterizer rendering the shader-lab scenes (toon, bump, env)"};
  std::string scene_list;
  for (const auto& n : scenes::scene_names()) scene_list += (scene_list.empty() ? "" : ", ") + n;
  app.add_option("--scene", o.scene, "Scene to render: " + scene_list + " (see --list-scenes)")->capture_default_str();
  app.add_option("--set", o.sets,
                 "KEY=VALUE: set a scene parameter, VALUE JSON (a number, an array, a string; a path need not be "
                 "quoted), e.g. --set camera.fov=60 --set 'toon.light=[1,2,1]'; repeatable, applied last "
                 "(--print-scene lists the keys)");
  app.add_option("--scene-file", o.scene_file,
                 "Read scene parameters from a JSON document as --print-scene prints it (every key optional; "
                 "\"scene\" names the scene); the command line applies on top");
  app.add_flag("--print-scene", o.print_scene,
               "Print the chosen scene's parameters (every key with its value) as one JSON document and exit");
  app.add_option("--width", o.width, "Image width in pixels (1.." + std::to_string(raster::kMaxImageSize) + ")")
      ->capture_default_str();
  app.add_option("--height", o.height, "Image height in pixels (1.." + std::to_string(raster::kMaxImageSize) + ")")
      ->capture_default_str();
  app.add_option("--time", o.time, "Animation time t in seconds, 0..1e9 (frame f renders t + f/fps, also at most 1e9)")
      ->capture_default_str();
  app.add_option("--threads", o.threads,
                 "Worker threads, 1.." + std::to_string(scenes::kMaxThreads) + " (default 0: all cores)");
  app.add_option("--out", o.out,
                 "Output file, .png (8-bit RGBA) or .exr (float RGBA + Z); every run of '#' or one %d / %04d is "
                 "replaced by the frame number (%% is a literal %), needed for more than one frame "
                 "(default: <scene>.png; with --stats: no image)");
  app.add_option("--frames", o.frames, "Frames 0..N-1 to render and time")->capture_default_str();
  app.add_option("--frame-start", o.frame_start, "First frame of a range (with --frame-end; not with --frames)");
  app.add_option("--frame-end", o.frame_end, "Last frame of the range, inclusive");
  app.add_option("--frame-step", o.frame_step, "Every Kth frame of the range (K >= 1)")->capture_default_str();
  app.add_option("--fps", o.fps, "Frames per second: frame f renders at --time + f/fps")->capture_default_str();
  app.add_option("--warmup", o.warmup, "Untimed frames rendered first")->capture_default_str();
  app.add_flag("--stats", o.stats,
               "Print one JSON line on stdout: the configuration and the frame times (ms_median, ms_min, ms_max); "
               "writes the first frame only where --out names one file, no image without --out");
  app.add_flag("--quiet", o.quiet, "No progress bar, summary line or warnings (errors only)");
  bool version = false, list_scenes = false;
  app.add_flag("--version", version, "Print the version, git commit and SIMD build and exit");
  app.add_flag("--list-scenes", list_scenes, "Print the scenes, one per line with a description, and exit");
  app.add_option("--quality", o.quality,
                 "seed: the lab's renderer (1 sample at the pixel centre, SIMD shading); reference: "
                 "double-precision scalar shading of --spp samples per pixel (default 64)")
      ->capture_default_str();
  app.add_option("--spp", o.spp,
                 "Samples per pixel, a square (1, 4, 9, 16, ...) up to 4096, box-filtered: a rotated "
                 "grid (reference: stratified jitter); default 1, reference 64");
  app.add_flag("--adaptive", o.adaptive,
               "Adaptive supersampling: render 1 sample per pixel, then --spp samples only where that image bends "
               "(|a + b - 2c| > --adaptive-threshold in R, G or B along a row, column or diagonal: edges, lines, "
               "band boundaries); other pixels keep their centre sample (quality knob)");
  app.add_option("--adaptive-threshold", o.adaptive_threshold,
                 "--adaptive: second difference in 1/255 steps above which a pixel is supersampled")
      ->capture_default_str();
  app.add_flag("--exr-window-depth", o.exr_window_depth,
               "EXR: also write the GL window depths in [0, 1] as channel depth.window (Z: view distance)");
  SceneParams params(app);
  app.add_option("--dump-textures", o.dump_textures,
                 "Write the textures the scenes use to DIR (albedo.png, normal.png, height.png, px.png ... nz.png), "
                 "with the scene parameters given (no other options), and exit");
  app.add_option("--shading", o.shading,
                 "forward: shade while rasterizing; deferred: shade each visible pixel once after a "
                 "visibility pass; auto: per draw, deferred for small triangles (same image in every mode)")
      ->capture_default_str();
  std::vector<std::string> compare_files;
  CompareCli compare;
  app.add_option("--compare", compare_files,
                 "Compare two images A B (.png/.exr; A is FLIP's reference): print one JSON line (mean_abs, rms, "
                 "psnr, max_abs, pixels_over_1/4, frac_within_1/4, flip_mean, flip_mode, flip_ppd, and for HDR-FLIP "
                 "flip_exposures) and exit; psnr is \"inf\" for identical images, null marks a statistic that is NaN")
      ->expected(2);
  app.add_option("--diff-out", compare.diff_out,
                 "--compare: also write the per-pixel FLIP error as a .png in the magma colour map (FLIP's)");
  app.add_option("--flip-ppd", compare.ppd,
                 "--compare: FLIP's pixels per degree (default 67.02: 0.7 m from a 0.7 m wide 3840-pixel monitor)");
  app.add_option("--flip-mode", compare.mode,
                 "--compare: auto (HDR-FLIP when both images are EXR, else LDR-FLIP), ldr (values read as sRGB, "
                 "clamped to [0, 1]) or hdr (values read as linear RGB)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
    o.spp_given = app.count("--spp") > 0;
    o.scene_given = app.count("--scene") > 0;
    o.range = app.count("--frame-start") > 0 && app.count("--frame-end") > 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "raster-render: " << e.what() << " (see --help)\n";
    return 2;
  }
  // printing modes: they print and exit, whatever else is given
  if (version) {
    std::printf("raster-render %s (commit %s)\nSIMD: %s, %d lanes, compiled for %s\n", BuildInfo::version,
                BuildInfo::commit, BuildInfo::simd_arch, BuildInfo::lanes, BuildInfo::isa);
  }
  if (list_scenes) {
    size_t w = 0;
    for (const auto& t : scenes::scene_types()) w = std::max(w, t.name.size());
    for (const auto& t : scenes::scene_types())
      std::printf("%-*s  %s\n", int(w), t.name.c_str(), t.description.c_str());
  }
  if (version || list_scenes) return 0;
  if (const std::string why = inapplicable(app, params, o); !why.empty()) {
    std::cerr << "raster-render: " << why << "\n";
    return 2;
  }
  try {
    if (!compare_files.empty()) {
      return run_compare(compare_files[0], compare_files[1], compare);
    }
    return run(o, params);
  } catch (const std::exception& e) {
    std::cerr << "raster-render: " << e.what() << "\n";
    return 1;
  }
}
