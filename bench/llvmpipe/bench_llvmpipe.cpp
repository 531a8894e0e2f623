// bench_llvmpipe: the scenes of docs/scenes.md rendered by Mesa's llvmpipe (OpenGL ES 3.0
// through EGL's surfaceless platform, into an RGBA8 + 24-bit depth FBO) and by the
// project's raster::Renderer, on the same number of threads; both are timed and their
// images compared.
//
// What is timed: a whole frame, from its start to a finished framebuffer. GL: the
// draws of the frame (for env: the six cube faces rendered into a GL_TEXTURE_CUBE_MAP,
// glGenerateMipmap, then the main view) followed by glFinish(). Ours: a frame of
// scenes::render_quality, as raster-render times it, for each `--ours` setting (the
// seed-equivalent default, or knobs such as adaptive supersampling). Frame i of the
// timed run is at time t + i/60, after `--warmup` untimed frames at t. By default the
// renderers take turns frame by frame, so a slow spell of this shared machine falls on
// all of them (each frame then starts with the caches the other left). `--turns N`
// takes turns by runs instead, as issue 19's table is measured: in each of N turns
// every renderer renders its warm-up and timed frames in one run, and each renderer's
// fastest turn (the lowest median) is reported (llvmpipe's frame time is bimodal from
// run to run on this machine; its fast mode is the anchor). Median, min and max in
// milliseconds are reported, with every turn's median.
// llvmpipe's worker count is LP_NUM_THREADS (set from --threads before EGL is
// touched); llvmpipe's vertex processing and binning run on the calling thread on top
// of its LP_NUM_THREADS rasterizer threads.
//
// What is compared: one more frame at exactly t from each renderer (GL rows read
// bottom-up and flipped to top-down), with metrics::compare_images. The GL side
// renders the same geometry (the project's generators), the same matrices (the
// project's cameras), the same texels (the project's procedural textures and their
// mip levels uploaded level by level) with GLSL ES versions of the project's programs
// (shading/*.h); the per-frame env cube map is mip-mapped by glGenerateMipmap, as
// three.js does. Output: one JSON line per scene and setting on stdout, recording
// the date, GL_RENDERER, GL_VERSION and the Mesa version in it, the CPUs the process
// may run on (taskset), and `--tag key=value` pairs (run_table.sh adds the commit).
// Which Mesa: the one the dynamic loader and glvnd find; fetch_mesa.sh's environment
// selects Mesa 25 of bookworm-backports, and `--expect-mesa 25.0.7` refuses any other.
#include <sched.h>
#include <tbb/info.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "gl_context.h"
#include "metrics/compare.h"
#include "raster/fixed_point.h"
#include "scenes/camera.h"
#include "scenes/env.h"
#include "scenes/geometry.h"
#include "scenes/helpers.h"
#include "scenes/output.h"
#include "scenes/quality.h"
#include "scenes/registry.h"
#include "scenes/scene.h"
#include "scenes/textures_option.h"
#include "shading/basic.h"
#include "shading/bump.h"
#include "shading/env.h"
#include "textures/procedural.h"

namespace {

using glbench::GlName;
using glbench::GlUnavailable;

struct Options {
  std::vector<std::string> scenes{"all"};
  int width = 1920;
  int height = 1080;
  double time = 0.0;  // raster-render's default
  int threads = 0;
  int frames = 30;
  int warmup = 3;
  int cube_size = 512;
  bool no_helpers = false;
  bool float_sampling = false;
  std::string out_dir;
  std::vector<std::string> ours{"seed"};  // settings of our renderer (parse_ours)
  bool sequential = false;                // time each renderer's frames in one run, not in turns
  int turns = 0;                          // > 0: turns of runs, each renderer's fastest reported
  std::string expect_mesa;                // GL_VERSION's Mesa version must start with this
  std::vector<std::string> tags;          // key=value pairs copied into every record
};

/// One setting of our renderer: a comma-separated list of raster-render's knobs,
/// "seed" (the default: none), "spp=N", "adaptive", "threshold=T", "line-aa",
/// "filter=nearest|bilinear|trilinear", "fast-pow", "fast-rsqrt", "fast-log2", and for
/// env "no-sky-reuse", "no-sky-resample" (raster-render's --no-sky-reuse, ...).
/// The scene options both renderers take, and our knobs.
struct SceneKnobs {
  bool helpers = true;
  int texture_size = 512, cube_size = 512;
  bool line_aa = false;
  std::string filter = "trilinear";
  bool fast_pow = false, fast_rsqrt = false, fast_log2 = false;
  /// As raster-render's scene parameters (scenes/registry.h), each where the scene has it.
  scenes::ParamValues params() const {
    const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
    return {{"no-helpers", flag(!helpers)},
            {"texture-size", std::to_string(texture_size)},
            {"cube-size", std::to_string(cube_size)},
            {"line-aa", flag(line_aa)},
            {"filter", filter},
            {"fast-pow", flag(fast_pow)},
            {"fast-rsqrt", flag(fast_rsqrt)},
            {"fast-log2", flag(fast_log2)}};
  }
};

struct OurSetting {
  std::string spec;
  SceneKnobs scene;
  scenes::QualitySettings quality;
  scenes::EnvSkips env_skips;
};

OurSetting parse_ours(const std::string& spec, const SceneKnobs& base) {
  OurSetting s{spec, base, {}, {}};
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("--ours '" + spec + "': " + why +
                                 " (knobs: seed, spp=N, adaptive, threshold=T, line-aa, filter=F, fast-pow, "
                                 "fast-rsqrt, fast-log2, no-sky-reuse, no-sky-resample)");
  };
  const auto number = [&](const std::string& v) {
    size_t used = 0;
    int n = 0;
    try {
      n = std::stoi(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v.size()) throw bad("'" + v + "' is not a whole number");
    return n;
  };
  size_t from = 0;
  std::vector<std::string> seen;
  bool threshold_set = false;
  while (from <= spec.size()) {
    const size_t comma = std::min(spec.find(',', from), spec.size());
    const std::string knob = spec.substr(from, comma - from);
    from = comma + 1;
    const size_t eq = knob.find('=');
    const std::string key = knob.substr(0, eq), value = eq == std::string::npos ? "" : knob.substr(eq + 1);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) throw bad("'" + key + "' given twice");
    seen.push_back(key);
    threshold_set |= key == "threshold";
    if (key == "seed" && eq == std::string::npos) continue;
    if (key == "spp" && !value.empty()) {
      s.quality.spp = number(value);
      if (!scenes::valid_spp(s.quality.spp)) throw bad("spp must be a square 1..4096");
    } else if (key == "adaptive" && eq == std::string::npos) {
      s.quality.adaptive = true;
    } else if (key == "threshold" && !value.empty()) {
      s.quality.adaptive_threshold = number(value);
      if (s.quality.adaptive_threshold < 0 || s.quality.adaptive_threshold > 510) throw bad("threshold must be 0..510");
    } else if (key == "line-aa" && eq == std::string::npos) {
      s.scene.line_aa = true;
    } else if (key == "filter" && !value.empty()) {
      try {
        (void)scenes::parse_filter(value);  // the scenes' own check of the name
      } catch (const std::invalid_argument& e) {
        throw bad(e.what());
      }
      s.scene.filter = value;
    } else if (key == "fast-pow" && eq == std::string::npos) {
      s.scene.fast_pow = true;
    } else if (key == "fast-rsqrt" && eq == std::string::npos) {
      s.scene.fast_rsqrt = true;
    } else if (key == "fast-log2" && eq == std::string::npos) {
      s.scene.fast_log2 = true;
    } else if (key == "no-sky-reuse" && eq == std::string::npos) {
      s.env_skips.reuse_sky = false;
    } else if (key == "no-sky-resample" && eq == std::string::npos) {
      s.env_skips.resample_sky = false;
    } else {
      throw bad("unknown knob '" + knob + "'");
    }
  }
  if (s.quality.adaptive && s.quality.spp == 1) throw bad("adaptive needs spp > 1");
  if (threshold_set && !s.quality.adaptive) throw bad("threshold needs adaptive");
  if (seen.size() > 1 && std::find(seen.begin(), seen.end(), "seed") != seen.end())
    throw bad("seed takes no other knob");
  return s;
}

// ---------------------------------------------------------------------------------
// GLSL ES 3.00 versions of the project's programs (shading/toon.h, bump.h, env.h,
// basic.h). Attributes: 0 position, 1 normal (or line colour), 2 uv.
// ---------------------------------------------------------------------------------

const std::string kVersion = "#version 300 es\nprecision highp float;\n";
const std::string kFragmentHeader =
    kVersion + "precision highp sampler2D;\nprecision highp samplerCube;\nout vec4 frag_color;\n";

const char* const kLinesVertex = R"(
uniform mat4 mvp;
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 colour;
out vec3 v_colour;
void main() {
  v_colour = colour;
  gl_Position = mvp * vec4(position, 1.0);
})";
const char* const kLinesFragment = R"(
in vec3 v_colour;
void main() { frag_color = vec4(v_colour, 1.0); })";

const char* const kToonVertex = R"(
uniform mat4 mvp;
uniform mat3 normal_matrix;
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
out vec3 v_normal;
void main() {
  v_normal = normal_matrix * normal;
  gl_Position = mvp * vec4(position, 1.0);
})";
const char* const kToonFragment = R"(
uniform vec3 light_direction;
in vec3 v_normal;
void main() {
  float d = dot(normalize(v_normal), light_direction);
  vec3 c = d > 0.8 ? vec3(0.8, 0.8, 1.0) : d > 0.6 ? vec3(0.3, 0.3, 0.6) : d > 0.3 ? vec3(0.2, 0.2, 0.4)
                                                                               : vec3(0.1, 0.1, 0.2);
  frag_color = vec4(c, 1.0);
})";

// bump: the texture-mapping vertex stage is the first half of the lit one
const char* const kBumpVertex = R"(
uniform mat4 model;
uniform mat3 normal_matrix;
uniform mat4 view_proj;
uniform vec3 camera_position;
uniform vec3 light_position;
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 tangent;  // xyz along u, w the handedness
out vec2 v_uv;
#ifdef LIT
out vec3 v_light;
out vec3 v_eye;
#endif
void main() {
  vec4 wp = model * vec4(position, 1.0);
  gl_Position = view_proj * wp;
  v_uv = uv;
#ifdef LIT
  // tangent frame, world space; a world vector w goes to tangent space as (w.t, w.b, w.n)
  vec3 n = normalize(normal_matrix * normal);
  vec3 t = normalize(mat3(model) * tangent.xyz);
  vec3 b = tangent.w * cross(n, t);
  vec3 l = light_position - wp.xyz;
  vec3 e = camera_position - wp.xyz;
  v_light = vec3(dot(l, t), dot(l, b), dot(l, n));
  v_eye = vec3(dot(e, t), dot(e, b), dot(e, n));
#endif
})";
const char* const kTextureMapFragment = R"(
uniform sampler2D albedo;
in vec2 v_uv;
void main() { frag_color = vec4(texture(albedo, v_uv).rgb, 1.0); })";
// Parallax reads the height map at the interpolated uv and the albedo and normal map
// at the shifted uv' with implicit derivatives: the GPU differentiates uv' over each
// 2x2 quad, so the LOD rises at the brick edges, where the height steps (the
// project's ParallaxProgram takes the same quad differences, lanes.h).
const char* const kLitFragment = R"(
uniform sampler2D albedo;
uniform sampler2D normal_map;
uniform sampler2D height_map;
uniform float ambient;
uniform vec3 diffuse;
uniform vec3 specular;
uniform float shininess;
uniform float parallax_scale;
uniform float parallax_bias;
in vec2 v_uv;
in vec3 v_light;
in vec3 v_eye;
void main() {
#ifdef PARALLAX
  float h = texture(height_map, v_uv).r;
  vec2 uv = v_uv + (h * parallax_scale + parallax_bias) * normalize(v_eye).xy;
  vec3 base = texture(albedo, uv).rgb;
  vec3 n = normalize(texture(normal_map, uv).rgb * 2.0 - 1.0);
#else
  vec3 base = texture(albedo, v_uv).rgb;
  vec3 n = normalize(texture(normal_map, v_uv).rgb * 2.0 - 1.0);
#endif
  vec3 l = normalize(v_light);
  vec3 e = normalize(v_eye);
  vec3 hv = normalize(l + e);
  float lambert = max(0.0, dot(n, l));
  float spec = pow(max(0.0, dot(n, hv)), shininess);
  frag_color = vec4(ambient * base + diffuse * lambert * base + specular * spec, 1.0);
})";

const char* const kEnvVertex = R"(
uniform mat4 model;
uniform mat3 normal_matrix;
uniform mat4 view_proj;
uniform vec3 camera_position;
uniform vec3 light_direction;
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
out vec3 v_reflect;
out float v_lambert;
void main() {
  vec4 wp = model * vec4(position, 1.0);
  gl_Position = view_proj * wp;
  vec3 n = normalize(normal_matrix * normal);
  v_reflect = reflect(wp.xyz - camera_position, n);
  v_lambert = max(0.0, dot(light_direction, n));
})";
const char* const kEnvFragment = R"(
uniform samplerCube env_map;
uniform vec3 base_color;
uniform float mix_ratio;
in vec3 v_reflect;
in float v_lambert;
void main() { frag_color = vec4(mix(texture(env_map, v_reflect).rgb, base_color * v_lambert, mix_ratio), 1.0); })";

const char* const kPhongVertex = R"(
uniform mat4 model;
uniform mat3 normal_matrix;
uniform mat4 view_proj;
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
out vec3 v_normal;
out vec3 v_world;
void main() {
  vec4 wp = model * vec4(position, 1.0);
  gl_Position = view_proj * wp;
  v_normal = normal_matrix * normal;
  v_world = wp.xyz;
})";
const char* const kPhongFragment = R"(
uniform vec3 eye;
uniform vec3 light_direction;
uniform vec3 colour;
uniform vec3 ambient;
uniform vec3 specular;
uniform float shininess;
in vec3 v_normal;
in vec3 v_world;
void main() {
  vec3 n = normalize(v_normal);
  vec3 e = normalize(eye - v_world);
  vec3 h = normalize(light_direction + e);
  float lambert = max(0.0, dot(n, light_direction));
  float nh = max(0.0, dot(n, h));
  float spec = nh > 0.0 ? pow(nh, shininess) : 0.0;
  frag_color = vec4(ambient * colour + lambert * colour + specular * spec, 1.0);
})";

// the sky box's model matrix is the identity: world position = object position
const char* const kSkyVertex = R"(
uniform mat4 view_proj;
layout(location = 0) in vec3 position;
out vec3 v_world;
void main() {
  v_world = position;
  gl_Position = view_proj * vec4(position, 1.0);
})";
const char* const kSkyFragment = R"(
uniform samplerCube sky;
in vec3 v_world;
void main() { frag_color = vec4(texture(sky, normalize(v_world)).rgb, 1.0); })";

GlName program(const char* vertex, const char* fragment, const char* name, const std::string& defines = "") {
  return glbench::link_program(kVersion + defines + vertex, kFragmentHeader + defines + fragment, name);
}

// ---------------------------------------------------------------------------------
// GL objects
// ---------------------------------------------------------------------------------

void set_uniform(GLuint p, const char* name, const glm::mat4& m) {
  glUniformMatrix4fv(glGetUniformLocation(p, name), 1, GL_FALSE, glm::value_ptr(m));
}
void set_uniform(GLuint p, const char* name, const glm::mat3& m) {
  glUniformMatrix3fv(glGetUniformLocation(p, name), 1, GL_FALSE, glm::value_ptr(m));
}
void set_uniform(GLuint p, const char* name, const glm::vec3& v) {
  glUniform3fv(glGetUniformLocation(p, name), 1, &v.x);
}
void set_uniform(GLuint p, const char* name, float v) { glUniform1f(glGetUniformLocation(p, name), v); }
void set_uniform(GLuint p, const char* name, int v) { glUniform1i(glGetUniformLocation(p, name), v); }

/// An indexed triangle mesh: interleaved MeshVertex (attributes 0, 1, 2) and indices.
struct GlMesh {
  GlName vao = glbench::gen_vertex_array(), vbo = glbench::gen_buffer(), ibo = glbench::gen_buffer();
  GLsizei count = 0;

  /// A mesh with tangents (the plane) gets them as attribute 3, vec4(tangent, 1) as
  /// the bump scene's TangentVertex.
  explicit GlMesh(const scenes::MeshData& m) {
    const std::vector<shading::MeshVertex> mv = scenes::interleave(m);
    std::vector<shading::TangentVertex> tv;
    for (size_t i = 0; i < mv.size() && !m.tangents.empty(); ++i)
      tv.push_back({mv[i].position, mv[i].normal, mv[i].uv, m.tangents[i]});
    count = GLsizei(m.indices.size());
    glBindVertexArray(vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
    if (tv.empty())
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mv.size() * sizeof mv[0]), mv.data(), GL_STATIC_DRAW);
    else
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(tv.size() * sizeof tv[0]), tv.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo.get());
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * 4), m.indices.data(), GL_STATIC_DRAW);
    const auto layout = [&](auto tag) {
      using V = decltype(tag);
      const auto attrib = [](GLuint loc, GLint n, size_t offset) {
        glEnableVertexAttribArray(loc);
        glVertexAttribPointer(loc, n, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<const void*>(offset));
      };
      attrib(0, 3, offsetof(V, position));
      attrib(1, 3, offsetof(V, normal));
      attrib(2, 2, offsetof(V, uv));
      if constexpr (std::is_same_v<V, shading::TangentVertex>) attrib(3, 4, offsetof(V, tangent));
    };
    if (tv.empty())
      layout(shading::MeshVertex{});
    else
      layout(shading::TangentVertex{});
    glBindVertexArray(0);
  }
  void draw() const {
    glBindVertexArray(vao.get());
    glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
  }
};

/// Line segments with per-vertex colours (attributes 0, 1).
struct GlLines {
  GlName vao = glbench::gen_vertex_array(), vbo = glbench::gen_buffer();
  GLsizei count = 0;

  explicit GlLines(const scenes::LineData& l) {
    std::vector<shading::LineVertex> v;
    for (size_t i = 0; i < l.positions.size(); ++i) v.push_back({l.positions[i], l.colours[i]});
    count = GLsizei(v.size());
    glBindVertexArray(vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof v[0]), v.data(), GL_STATIC_DRAW);
    using V = shading::LineVertex;
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<const void*>(offsetof(V, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<const void*>(offsetof(V, colour)));
    glBindVertexArray(0);
  }
  void draw() const {
    glBindVertexArray(vao.get());
    glDrawArrays(GL_LINES, 0, count);
  }
};

/// The grid and axes helpers (scenes/helpers.h), grid first, 1-pixel lines, depth-tested.
struct GlHelpers {
  GlName prog = program(kLinesVertex, kLinesFragment, "lines");
  GlLines grid{scenes::grid_helper(100.f, 10, 0xFFC0CB, 0x8F8F8F)};
  GlLines axes{scenes::axes_helper(50.f)};

  void draw(const glm::mat4& view_proj) const {
    glUseProgram(prog.get());
    set_uniform(prog.get(), "mvp", view_proj);
    grid.draw();
    axes.draw();
  }
};

/// Trilinear filtering over the whole chain of the bound texture of `target`.
void set_trilinear(GLenum target, int levels, GLenum wrap) {
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(target, GL_TEXTURE_WRAP_S, GLint(wrap));
  glTexParameteri(target, GL_TEXTURE_WRAP_T, GLint(wrap));
  glTexParameteri(target, GL_TEXTURE_BASE_LEVEL, 0);
  glTexParameteri(target, GL_TEXTURE_MAX_LEVEL, levels - 1);
}

/// The project's texture with its own mip levels; row 0 (v = 0, the bottom row) is
/// GL's first row. Repeat wrapping, trilinear.
GlName upload_texture2d(const textures::Texture2D& tex) {
  GlName t = glbench::gen_texture();
  glBindTexture(GL_TEXTURE_2D, t.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  for (int l = 0; l < tex.levels(); ++l) {
    const std::vector<uint32_t> texels = tex.level_rgba8(l);
    glTexImage2D(GL_TEXTURE_2D, l, GL_RGBA8, tex.width(l), tex.height(l), 0, GL_RGBA, GL_UNSIGNED_BYTE, texels.data());
  }
  set_trilinear(GL_TEXTURE_2D, tex.levels(), GL_REPEAT);
  glbench::check_gl("uploading a 2D texture");
  return t;
}

/// The project's cube map with its own mip levels: face f is GL_TEXTURE_CUBE_MAP_POSITIVE_X
/// + f (the same face order), row 0 = t = 0 (not flipped); the border texels are skipped.
GlName upload_cube_map(const textures::CubeMap& cube) {
  GlName t = glbench::gen_texture();
  glBindTexture(GL_TEXTURE_CUBE_MAP, t.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  for (int l = 0; l < cube.levels(); ++l) {
    glPixelStorei(GL_UNPACK_ROW_LENGTH, cube.row_stride(l));
    for (int f = 0; f < 6; ++f)
      glTexImage2D(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), l, GL_RGBA8, cube.size(l), cube.size(l), 0, GL_RGBA,
                   GL_UNSIGNED_BYTE, cube.face_texels(f, l));
  }
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  set_trilinear(GL_TEXTURE_CUBE_MAP, cube.levels(), GL_CLAMP_TO_EDGE);
  glbench::check_gl("uploading a cube map");
  return t;
}

/// Clears the bound framebuffer to scenes::clear_values() and sets the default state
/// of docs/scenes.md (Draw state and order): depth test LEQUAL with writes, back faces
/// (counter-clockwise front) culled.
void begin_pass(GLuint fbo, int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, width, height);
  const raster::ClearValues cv = scenes::clear_values();
  glClearColor(cv.colour[0], cv.colour[1], cv.colour[2], cv.colour[3]);
  glClearDepthf(cv.depth);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
}

/// The main view's framebuffer: RGBA8 colour and 24-bit depth renderbuffers.
class GlTarget {
 public:
  GlTarget(int width, int height) : width_(width), height_(height) {
    glBindRenderbuffer(GL_RENDERBUFFER, colour_.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_.get());
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw GlUnavailable("GL: the RGBA8 + DEPTH24 framebuffer is incomplete");
    glbench::check_gl("creating the framebuffer");
  }
  int width() const { return width_; }
  int height() const { return height_; }
  float aspect() const { return float(width_) / float(height_); }
  GLuint fbo() const { return fbo_.get(); }

  /// The colour buffer as packed RGBA8 (textures::pack_rgba8 layout), row 0 on top.
  std::vector<uint32_t> read_top_down() const {
    std::vector<uint32_t> bottom_up(size_t(width_) * height_), out(bottom_up.size());
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
    glbench::check_gl("glReadPixels");
    for (int y = 0; y < height_; ++y)
      std::copy_n(bottom_up.data() + size_t(height_ - 1 - y) * width_, width_, out.data() + size_t(y) * width_);
    return out;
  }

 private:
  int width_, height_;
  GlName fbo_ = glbench::gen_framebuffer(), colour_ = glbench::gen_renderbuffer(), depth_ = glbench::gen_renderbuffer();
};

// ---------------------------------------------------------------------------------
// The scenes through GL (cameras, positions and animation as scenes/src/*.cpp)
// ---------------------------------------------------------------------------------

/// One scene of docs/scenes.md drawn with GL.
class GlScene {
 public:
  virtual ~GlScene() = default;
  /// Issues every draw of the frame at time t into target (does not wait for GL).
  virtual void render(const GlTarget& target, double t) = 0;
};

scenes::Camera camera_at(glm::vec3 position) {
  scenes::Camera c;
  c.position = position;
  c.target = glm::vec3(0.f);
  return c;
}

/// "toon": the rotating torus with the four-band shader, then the helpers.
class GlToon final : public GlScene {
 public:
  explicit GlToon(bool helpers) : helpers_(helpers) {}
  void render(const GlTarget& target, double t) override {
    begin_pass(target.fbo(), target.width(), target.height());
    const glm::mat4 vp = camera_.proj(target.aspect()) * camera_.view();
    const float a = float(0.5 * t);
    const glm::mat4 model = scenes::model_matrix(glm::vec3(0.f), glm::vec3(-a, a, 0.f));
    glUseProgram(prog_.get());
    set_uniform(prog_.get(), "mvp", vp * model);
    set_uniform(prog_.get(), "normal_matrix", scenes::normal_matrix(model));
    set_uniform(prog_.get(), "light_direction", glm::normalize(glm::vec3(1.f, 1.f, 1.f)));
    torus_.draw();
    if (helpers_) helper_layer_.draw(vp);
  }

 private:
  bool helpers_;
  scenes::Camera camera_ = camera_at({0.f, 0.f, 5.f});
  GlName prog_ = program(kToonVertex, kToonFragment, "toon");
  GlMesh torus_{scenes::torus_geometry(2.f, 0.5f, 16, 50)};
  GlHelpers helper_layer_;
};

/// "bump": texture mapping, normal mapping and parallax mapping on three planes.
class GlBump final : public GlScene {
 public:
  GlBump(bool helpers, int textureSize) : helpers_(helpers) {
    const textures::BrickTextures bricks = textures::make_brick_textures(textureSize);
    albedo_ = upload_texture2d(bricks.albedo);
    normal_ = upload_texture2d(bricks.normal);
    height_ = upload_texture2d(bricks.height);
  }
  void render(const GlTarget& target, double) override {
    begin_pass(target.fbo(), target.width(), target.height());
    const glm::mat4 vp = camera_.proj(target.aspect()) * camera_.view();
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, albedo_.get());
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, normal_.get());
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, height_.get());
    // left to right: texture mapping, normal mapping, parallax mapping (static scene)
    const GLuint progs[3] = {texture_map_.get(), normal_map_.get(), parallax_.get()};
    for (int k = 0; k < 3; ++k) {
      const GLuint p = progs[k];
      const glm::mat4 model = scenes::model_matrix(glm::vec3(-20.f + 20.f * float(k), 0.f, 0.f), glm::vec3(0.f));
      glUseProgram(p);
      set_uniform(p, "model", model);
      set_uniform(p, "normal_matrix", scenes::normal_matrix(model));
      set_uniform(p, "view_proj", vp);
      set_uniform(p, "camera_position", camera_.position);
      set_uniform(p, "light_position", u_.light_position);
      set_uniform(p, "ambient", u_.ambient);
      set_uniform(p, "diffuse", u_.diffuse);
      set_uniform(p, "specular", u_.specular);
      set_uniform(p, "shininess", u_.shininess);
      set_uniform(p, "parallax_scale", u_.parallax_scale);
      set_uniform(p, "parallax_bias", u_.parallax_bias);
      set_uniform(p, "albedo", 0);
      set_uniform(p, "normal_map", 1);
      set_uniform(p, "height_map", 2);
      plane_.draw();
    }
    if (helpers_) helper_layer_.draw(vp);
  }

 private:
  bool helpers_;
  scenes::Camera camera_ = camera_at({0.f, 0.f, 40.f});
  shading::BumpUniforms u_;  // the defaults of docs/scenes.md
  GlName texture_map_ = program(kBumpVertex, kTextureMapFragment, "texture mapping");
  GlName normal_map_ = program(kBumpVertex, kLitFragment, "normal mapping", "#define LIT\n");
  GlName parallax_ = program(kBumpVertex, kLitFragment, "parallax mapping", "#define LIT\n#define PARALLAX\n");
  GlName albedo_, normal_, height_;
  GlMesh plane_{scenes::plane_geometry(15.f, 15.f, 100, 100)};
  GlHelpers helper_layer_;
};

/// "env": the cube pass into a GL cube map, then the mirrored sphere and the world.
class GlEnv final : public GlScene {
 public:
  GlEnv(bool helpers, int textureSize, int cube_size) : helpers_(helpers), cube_size_(cube_size) {
    sky_ = upload_cube_map(textures::make_desert_sky_cube(textureSize));
    // the reflection cube map: RGBA8, full chain, one FBO per face (level 0) sharing a depth buffer
    const int levels = textures::mip_level_count(cube_size, cube_size);
    glBindTexture(GL_TEXTURE_CUBE_MAP, env_map_.get());
    glTexStorage2D(GL_TEXTURE_CUBE_MAP, levels, GL_RGBA8, cube_size, cube_size);
    set_trilinear(GL_TEXTURE_CUBE_MAP, levels, GL_CLAMP_TO_EDGE);
    glBindRenderbuffer(GL_RENDERBUFFER, cube_depth_.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, cube_size, cube_size);
    for (int f = 0; f < 6; ++f) {
      face_fbo_[f] = glbench::gen_framebuffer();
      glBindFramebuffer(GL_FRAMEBUFFER, face_fbo_[f].get());
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f),
                             env_map_.get(), 0);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, cube_depth_.get());
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GlUnavailable("GL: the cube-face framebuffer is incomplete");
    }
    glbench::check_gl("creating the env cube map");
  }

  void render(const GlTarget& target, double t) override {
    const glm::vec3 centre(float(25.0 * std::sin(t / 2)), 5.f, float(25.0 * std::cos(t / 2)));

    // the cube pass: every face, a plain GL 90-degree camera with the face's look-at and
    // up vectors; NDC y = 2t - 1 and GL's window row 0 is row 0 (t = 0) of the face, so
    // nothing is mirrored and back faces stay back faces
    const glm::mat4 face_proj = scenes::cube_face_proj_gl(0.1f, 1000.f);
    for (int f = 0; f < 6; ++f) {
      begin_pass(face_fbo_[f].get(), cube_size_, cube_size_);
      draw_world(face_proj * scenes::cube_face_view(f, centre), centre);
    }
    glBindTexture(GL_TEXTURE_CUBE_MAP, env_map_.get());
    glGenerateMipmap(GL_TEXTURE_CUBE_MAP);

    // the main pass: sphere first, then the world
    begin_pass(target.fbo(), target.width(), target.height());
    const glm::mat4 vp = camera_.proj(target.aspect()) * camera_.view();
    const glm::mat4 sphere_model = glm::translate(glm::mat4(1.f), centre);
    const shading::EnvProgram e;  // the defaults of docs/scenes.md
    glUseProgram(env_.get());
    set_uniform(env_.get(), "model", sphere_model);
    set_uniform(env_.get(), "normal_matrix", scenes::normal_matrix(sphere_model));
    set_uniform(env_.get(), "view_proj", vp);
    set_uniform(env_.get(), "camera_position", camera_.position);
    set_uniform(env_.get(), "light_direction", e.light_direction);
    set_uniform(env_.get(), "base_color", e.base_color);
    set_uniform(env_.get(), "mix_ratio", e.mix_ratio);
    set_uniform(env_.get(), "env_map", 1);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_CUBE_MAP, env_map_.get());
    sphere_.draw();
    glBindTexture(GL_TEXTURE_CUBE_MAP, 0);  // unbound again before the next cube pass writes it
    glActiveTexture(GL_TEXTURE0);
    draw_world(vp, camera_.position);
  }

 private:
  /// Knot, cylinder, sky box and helpers, seen from eye through view_proj.
  void draw_world(const glm::mat4& view_proj, glm::vec3 eye) const {
    const shading::PhongProgram ph;  // the defaults of docs/scenes.md
    glUseProgram(phong_.get());
    set_uniform(phong_.get(), "view_proj", view_proj);
    set_uniform(phong_.get(), "eye", eye);
    set_uniform(phong_.get(), "light_direction", ph.light_direction);
    set_uniform(phong_.get(), "ambient", ph.ambient);
    set_uniform(phong_.get(), "specular", ph.specular);
    set_uniform(phong_.get(), "shininess", ph.shininess);
    const auto solid = [&](const GlMesh& mesh, glm::vec3 position, unsigned colour) {
      const glm::mat4 model = glm::translate(glm::mat4(1.f), position);
      set_uniform(phong_.get(), "model", model);
      set_uniform(phong_.get(), "normal_matrix", scenes::normal_matrix(model));
      set_uniform(phong_.get(), "colour", scenes::colour_from_hex(colour));
      mesh.draw();
    };
    solid(knot_, {15.f, 0.f, 0.f}, 0xFF0000);
    solid(cylinder_, {-15.f, -5.f, 0.f}, 0x00FF00);
    // sky box: seen from inside (front faces culled), depth-tested, never written
    glUseProgram(sky_prog_.get());
    set_uniform(sky_prog_.get(), "view_proj", view_proj);
    set_uniform(sky_prog_.get(), "sky", 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_CUBE_MAP, sky_.get());
    glCullFace(GL_FRONT);
    glDepthMask(GL_FALSE);
    box_.draw();
    glDepthMask(GL_TRUE);
    glCullFace(GL_BACK);
    if (helpers_) helper_layer_.draw(view_proj);
  }

  bool helpers_;
  int cube_size_;
  scenes::Camera camera_ = camera_at({-10.f, 20.f, 30.f});
  GlName env_ = program(kEnvVertex, kEnvFragment, "env");
  GlName phong_ = program(kPhongVertex, kPhongFragment, "phong");
  GlName sky_prog_ = program(kSkyVertex, kSkyFragment, "skybox");
  GlMesh sphere_{scenes::sphere_geometry(5.f, 64, 64)};
  GlMesh knot_{scenes::torus_knot_geometry(10.f, 3.f, 100, 16)};
  GlMesh cylinder_{scenes::cylinder_geometry(5.f, 5.f, 20.f, 32)};
  GlMesh box_{scenes::box_geometry(1000.f, 1000.f, 1000.f)};
  GlHelpers helper_layer_;
  GlName sky_, env_map_ = glbench::gen_texture(), cube_depth_ = glbench::gen_renderbuffer();
  GlName face_fbo_[6];
};

std::unique_ptr<GlScene> make_gl_scene(const std::string& name, const SceneKnobs& so) {
  std::unique_ptr<GlScene> s;
  if (name == "toon") s = std::make_unique<GlToon>(so.helpers);
  if (name == "bump") s = std::make_unique<GlBump>(so.helpers, so.texture_size);
  if (name == "env") s = std::make_unique<GlEnv>(so.helpers, so.texture_size, so.cube_size);
  if (!s) throw std::invalid_argument("no GL version of scene '" + name + "'");
  glbench::check_gl(("setting up scene " + name).c_str());
  return s;
}

// ---------------------------------------------------------------------------------
// Timing, comparison, output
// ---------------------------------------------------------------------------------

struct FrameTimes {
  double median = 0, min = 0, max = 0;  // of the fastest turn when taking turns by runs
  std::vector<double> turn_medians;     // every turn's median, in order (one without turns)
};

/// Median, min and max of `ms` (sorted in place).
FrameTimes summarize(std::vector<double>& ms) {
  std::sort(ms.begin(), ms.end());
  const size_t n = ms.size();
  const double median = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
  return {median, ms.front(), ms.back(), {median}};
}

/// `warmup` untimed frames of each renderer at t, then `frames` timed rounds: in
/// round i every renderer renders its frame at t + i/60, one after the other, so that
/// they all see the same load of this shared machine (run one after the other, a
/// slow spell would fall on one renderer only). Returns each renderer's times.
/// Taking turns, each frame starts with the caches the other renderer left (and
/// llvmpipe's or our idle workers to wake): sequential = true times each renderer's
/// warm-up and frames in one run instead, the others' afterwards.
/// turns > 0 takes turns by runs: `turns` times, every renderer in order renders
/// `warmup` untimed frames and `frames` timed ones; each renderer's turn with the
/// lowest median is returned, with all turns' medians (sequential is turns = 1).
std::vector<FrameTimes> time_frames(int warmup, int frames, double t,
                                    const std::vector<std::function<void(double)>>& renderers, bool sequential,
                                    int turns) {
  std::vector<std::vector<double>> ms(renderers.size());
  const auto timed = [&](size_t k, int i) {
    const auto t0 = std::chrono::steady_clock::now();
    renderers[k](t + i / 60.0);
    ms[k].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  };
  if (sequential) turns = 1;
  if (turns > 0) {
    std::vector<FrameTimes> best(renderers.size());
    for (int turn = 0; turn < turns; ++turn) {
      for (size_t k = 0; k < renderers.size(); ++k) {
        ms[k].clear();
        for (int i = 0; i < warmup; ++i) renderers[k](t);
        for (int i = 0; i < frames; ++i) timed(k, i);
        FrameTimes run = summarize(ms[k]);
        std::vector<double> medians = std::move(best[k].turn_medians);
        medians.push_back(run.median);
        if (turn == 0 || run.median < best[k].median) best[k] = run;
        best[k].turn_medians = std::move(medians);
      }
    }
    return best;
  }
  for (const auto& frame : renderers)
    for (int i = 0; i < warmup; ++i) frame(t);
  for (int i = 0; i < frames; ++i)
    for (size_t k = 0; k < renderers.size(); ++k) timed(k, i);
  std::vector<FrameTimes> out;
  for (auto& m : ms) out.push_back(summarize(m));
  return out;
}

/// "25.0.7-2~bpo12+1" out of GL_VERSION ("OpenGL ES 3.2 Mesa 25.0.7-2~bpo12+1"):
/// the word after "Mesa ", or "" when GL_VERSION names no Mesa.
std::string mesa_version(const std::string& gl_version) {
  const size_t at = gl_version.find("Mesa ");
  if (at == std::string::npos) return "";
  const size_t from = at + 5;
  return gl_version.substr(from, gl_version.find(' ', from) - from);
}

/// The CPUs this process may run on (as taskset -c sets them), e.g. "0" or "0-1".
std::string cpu_list() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return "";
  std::string out;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    int last = c;
    while (last + 1 < CPU_SETSIZE && CPU_ISSET(last + 1, &set)) ++last;
    out += (out.empty() ? "" : ",") + std::to_string(c) + (last > c ? "-" + std::to_string(last) : "");
    c = last;
  }
  return out;
}

/// Now, UTC, as 2026-12-22T11:42:05Z.
std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// `--tag key=value` pairs; a key must be new to the record and not given twice.
std::vector<std::pair<std::string, std::string>> parse_tags(const std::vector<std::string>& tags) {
  static const char* const kReserved[] = {"date",          "scene",      "width",        "height",   "threads",
                                          "cpus",          "frames",     "warmup",       "turns",    "timing",
                                          "gl_renderer",   "gl_version", "mesa_version", "speedup",  "frac_within_1",
                                          "frac_within_4", "rms",        "max_abs",      "flip_mean"};
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& tag : tags) {
    const size_t eq = tag.find('=');
    const std::string key = tag.substr(0, std::min(eq, tag.size()));
    if (eq == std::string::npos || key.empty())
      throw std::invalid_argument("--tag '" + tag + "': expected key=value (e.g. commit=abc1234)");
    if (std::find(std::begin(kReserved), std::end(kReserved), key) != std::end(kReserved) ||
        key.rfind("llvmpipe_", 0) == 0 || key.rfind("ours_", 0) == 0)
      throw std::invalid_argument("--tag '" + tag + "': key '" + key + "' is one of the record's own fields");
    for (const auto& kv : out)
      if (kv.first == key) throw std::invalid_argument("--tag '" + tag + "': key '" + key + "' given twice");
    out.emplace_back(key, tag.substr(eq + 1));
  }
  return out;
}

/// Packed RGBA8 texels to interleaved float RGB (b / 255).
std::vector<float> to_rgb_float(const std::vector<uint32_t>& rgba8) {
  std::vector<float> out(rgba8.size() * 3);
  for (size_t i = 0; i < rgba8.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = float((rgba8[i] >> (8 * c)) & 0xFF) / 255.f;
  return out;
}

std::vector<std::string> selected_scenes(const std::vector<std::string>& requested) {
  const std::vector<std::string> known = scenes::scene_names();
  std::vector<std::string> out;
  for (const std::string& s : requested) {
    if (s == "all") {
      out = known;
      continue;
    }
    if (std::find(known.begin(), known.end(), s) == known.end())
      throw std::invalid_argument("unknown scene '" + s + "' (toon, bump, env or all)");
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  }
  return out;
}

int run(const Options& o) {
  // input checks first, then Mesa's environment before any EGL call
  if (o.width < 1 || o.width > raster::kMaxImageSize || o.height < 1 || o.height > raster::kMaxImageSize)
    throw std::invalid_argument("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                                " is out of range (1.." + std::to_string(raster::kMaxImageSize) + " per side)");
  if (!std::isfinite(o.time) || o.time < 0.0) throw std::invalid_argument("--time must be a finite number >= 0");
  if (o.frames < 1) throw std::invalid_argument("--frames must be at least 1");
  if (o.warmup < 0) throw std::invalid_argument("--warmup must be >= 0");
  if (o.threads < 0) throw std::invalid_argument("--threads must be >= 1 (or 0 for all cores)");
  if (o.turns < 0) throw std::invalid_argument("--turns must be >= 1 (or 0 to take turns frame by frame)");
  if (o.sequential && o.turns > 1)
    throw std::invalid_argument("--sequential is --turns 1; given with --turns " + std::to_string(o.turns));
  const auto tags = parse_tags(o.tags);
  if (o.cube_size < 1 || o.cube_size > textures::kMaxTextureSize)
    throw std::invalid_argument("--cube-size must be in 1.." + std::to_string(textures::kMaxTextureSize));
  const std::vector<std::string> names = selected_scenes(o.scenes);
  SceneKnobs so;
  so.helpers = !o.no_helpers;
  so.cube_size = o.cube_size;
  std::vector<OurSetting> settings;
  for (const std::string& spec : o.ours) settings.push_back(parse_ours(spec, so));
  const auto image_path = [&](const std::string& who, const std::string& scene) {
    return o.out_dir + "/" + who + "_" + scene + ".png";
  };
  if (!o.out_dir.empty()) scenes::check_writable(image_path("llvmpipe", names.front()));
  const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
  setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);  // a GPU's driver would otherwise win
  setenv("GALLIUM_DRIVER", "llvmpipe", 0);
  if (o.float_sampling) {
    // llvmpipe's default "AoS" path filters RGBA8 textures in 8-bit fixed point
    const char* perf = std::getenv("GALLIVM_PERF");
    setenv("GALLIVM_PERF", perf && *perf ? (std::string(perf) + ",no_aos_sampling").c_str() : "no_aos_sampling", 1);
  }

  glbench::HeadlessContext context;
  const std::string glRenderer = context.renderer();
  const std::string glVersion = context.version();
  const std::string mesa = mesa_version(glVersion);
  std::fprintf(stderr, "GL_RENDERER: %s\nGL_VERSION: %s\n", glRenderer.c_str(), glVersion.c_str());
  if (!o.expect_mesa.empty() && mesa.rfind(o.expect_mesa, 0) != 0)
    throw GlUnavailable("--expect-mesa " + o.expect_mesa + ": GL_VERSION is '" + glVersion +
                        "' (for Mesa 25 run with the environment bench/llvmpipe/fetch_mesa.sh prints)");
  if (glRenderer.find("llvmpipe") == std::string::npos)
    std::fprintf(stderr, "warning: GL_RENDERER is not llvmpipe: the GL figures are not llvmpipe's\n");
  GLint max_cube = 0;
  glGetIntegerv(GL_MAX_CUBE_MAP_TEXTURE_SIZE, &max_cube);
  if (o.cube_size > max_cube)
    throw std::invalid_argument("--cube-size " + std::to_string(o.cube_size) + " exceeds GL's limit " +
                                std::to_string(max_cube));
  const GlTarget target(o.width, o.height);

  raster::Renderer renderer(threads);

  for (const std::string& name : names) {
    // llvmpipe: the frame's draws, then glFinish()
    const std::unique_ptr<GlScene> glScene = make_gl_scene(name, so);
    const auto glFrame = [&](double t) {
      glScene->render(target, t);
      glFinish();
    };
    // ours, as raster-render renders it, once per setting
    std::vector<std::unique_ptr<scenes::Scene>> our_scenes;
    std::vector<scenes::FrameImage> our_images;
    std::vector<std::function<void(double)>> frames{glFrame};
    for (const OurSetting& s : settings) {
      our_scenes.push_back(scenes::make_scene(name, s.scene.params(), true));
      if (name == "env") scenes::set_env_skips(*our_scenes.back(), s.env_skips);
      our_images.emplace_back(o.width, o.height, false);
    }
    for (size_t k = 0; k < settings.size(); ++k)
      frames.push_back([&, k](double t) {
        scenes::render_quality(*our_scenes[k], renderer, our_images[k], t, settings[k].quality);
      });
    const std::vector<FrameTimes> times = time_frames(o.warmup, o.frames, o.time, frames, o.sequential, o.turns);
    glFrame(o.time);
    glbench::check_gl(("rendering scene " + name).c_str());
    scenes::FrameImage glImage(o.width, o.height, false);
    glImage.rgba8 = target.read_top_down();
    if (!o.out_dir.empty()) scenes::write_image(image_path("llvmpipe", name), glImage);
    const FrameTimes& gl = times[0];
    const std::vector<float> glRgb = to_rgb_float(glImage.rgba8);
    for (size_t k = 0; k < settings.size(); ++k) {
      frames[k + 1](o.time);
      const scenes::FrameImage& ours = our_images[k];
      const metrics::ImageDiff d =
          metrics::compare_images(glRgb.data(), to_rgb_float(ours.rgba8).data(), o.width, o.height);
      // the first setting's image keeps the plain name
      if (!o.out_dir.empty()) scenes::write_image(image_path(k ? "ours" + std::to_string(k) : "ours", name), ours);
      const FrameTimes& mine = times[k + 1];
      nlohmann::ordered_json j;
      j["date"] = utc_now();
      for (const auto& [key, value] : tags) j[key] = value;
      j["scene"] = name;
      j["width"] = o.width;
      j["height"] = o.height;
      j["threads"] = threads;
      j["cpus"] = cpu_list();
      j["frames"] = o.frames;
      j["warmup"] = o.warmup;
      j["timing"] = o.turns > 0 || o.sequential ? "turns" : "interleaved";
      j["turns"] = o.sequential ? 1 : o.turns;
      j["gl_renderer"] = glRenderer;
      j["gl_version"] = glVersion;
      j["mesa_version"] = mesa;
      j["llvmpipe_float_sampling"] = o.float_sampling;
      j["ours_setting"] = settings[k].spec;
      j["llvmpipe_ms_median"] = gl.median;
      j["llvmpipe_ms_min"] = gl.min;
      j["llvmpipe_ms_max"] = gl.max;
      j["ours_ms_median"] = mine.median;
      j["ours_ms_min"] = mine.min;
      j["ours_ms_max"] = mine.max;
      j["llvmpipe_ms_turns"] = gl.turn_medians;
      j["ours_ms_turns"] = mine.turn_medians;
      j["speedup"] = gl.median / mine.median;
      j["frac_within_1"] = d.frac_within_1;
      j["frac_within_4"] = d.frac_within_4;
      j["rms"] = d.rms;
      j["max_abs"] = d.max_abs;
      j["flip_mean"] = d.flip_mean;
      // NaN and infinities come out as null, bytes that are not UTF-8 as U+FFFD
      std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "bench_llvmpipe: renders the scenes of docs/scenes.md with Mesa's llvmpipe (EGL surfaceless, OpenGL ES 3.0) and "
      "with the project's renderer on the same threads, times both and compares the images; one JSON line per "
      "scene on stdout"};
  app.footer("Exit codes: 0 done, 1 bad input or failure, 2 EGL/OpenGL ES unavailable.");
  app.add_option("--scene", o.scenes, "Scene: toon, bump, env or all (repeatable)")->capture_default_str();
  app.add_option("--width", o.width, "Image width in pixels")->capture_default_str();
  app.add_option("--height", o.height, "Image height in pixels")->capture_default_str();
  app.add_option("--time", o.time, "Animation time t in seconds (timed frame i renders t + i/60)")
      ->capture_default_str();
  app.add_option("--threads", o.threads, "Threads of both renderers (LP_NUM_THREADS for llvmpipe; default all cores)");
  app.add_option("--frames", o.frames,
                 "Timed frames per scene and renderer (in rounds: llvmpipe's frame i, then each setting's; see "
                 "--sequential)")
      ->capture_default_str();
  app.add_option("--warmup", o.warmup, "Untimed frames first")->capture_default_str();
  app.add_option("--cube-size", o.cube_size, "env: reflection cube-map face size")->capture_default_str();
  app.add_flag("--no-helpers", o.no_helpers, "Leave out the grid and axes helpers");
  app.add_flag("--llvmpipe-float-sampling", o.float_sampling,
               "Make llvmpipe filter 8-bit textures in float (GALLIVM_PERF=no_aos_sampling) instead of its default "
               "8-bit fixed-point path: slower, for accuracy comparisons");
  app.add_option("--out-dir", o.out_dir,
                 "Write llvmpipe_<scene>.png and ours_<scene>.png (further --ours settings: ours1_<scene>.png, ...) "
                 "to this directory");
  app.add_option("--ours", o.ours,
                 "A setting of our renderer to time, repeatable: comma-separated knobs of raster-render: seed (none), "
                 "spp=N, adaptive, threshold=T, line-aa, filter=nearest|bilinear|trilinear, fast-pow, fast-rsqrt, "
                 "fast-log2 (e.g. spp=4,adaptive); one JSON line per scene and setting")
      ->capture_default_str();
  app.add_flag("--sequential", o.sequential,
               "Time each renderer's frames in one run (llvmpipe's, then each setting's) instead of in turns "
               "(the same as --turns 1)");
  app.add_option("--turns", o.turns,
                 "Take turns by runs: N times, each renderer renders --warmup frames, then --frames timed ones; "
                 "each renderer's fastest turn (lowest median) is reported, with every turn's median (0: turns "
                 "frame by frame)")
      ->capture_default_str();
  app.add_option("--expect-mesa", o.expect_mesa,
                 "Exit with code 2 unless GL_VERSION's Mesa version starts with this (e.g. 25.0.7: the environment "
                 "of bench/llvmpipe/fetch_mesa.sh took effect)");
  app.add_option("--tag", o.tags, "key=value copied into every JSON record (repeatable; e.g. commit=abc1234)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "bench_llvmpipe: " << e.what() << " (see --help)\n";
    return 1;
  }
  try {
    return run(o);
  } catch (const GlUnavailable& e) {
    std::cerr << "bench_llvmpipe: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_llvmpipe: " << e.what() << "\n";
    return 1;
  }
}
