// env.h: the programs of the "env" scene (docs/scenes.md, Scene "env"), for raster/program.h.
//
//   EnvProgram          the reflective sphere: colour = mix(env, 0.5 * lambert, 0.1),
//                       env = textureCube(env_map, reflect(I, N)), trilinear, seamless
//   PhongProgram        the torus knot and the cylinder: per-fragment Blinn-Phong
//   SkyboxProgram       the sky box: textureCube(sky, normalize(world_position))
//   SkyFaceProgram      one face of the sky box, the same lookup on known face
//                       coordinates (the scenes' fast path; SkyboxProgram is the
//                       reference)
//   EnvFeedbackProgram  EnvProgram's rasterization without colour: records which cube
//                       faces and mip levels the sphere's fragments would read (the
//                       env scene uses it to skip cube faces and mip levels)
//
// Everything is in world space. Light: L = normalize(1, -0.5, 1), the direction
// towards the light. Varyings:
//   EnvProgram     0..2 reflect_dir (unnormalized, with derivatives: kDerivatives = 3,
//                  so the cube LOD comes from exact derivatives), 3 lambert
//   PhongProgram   0..2 world normal, 3..5 world position (no derivatives)
//   SkyboxProgram  0..2 world position (with derivatives)
//   SkyFaceProgram 0..1 face coordinates s, t (with derivatives)
// Phong's exponent is shading/power.h's (by default std::pow in the scalar instance and
// xsimd::pow in the SIMD one, repeated squaring with SpecularPow::kSquaring);
// the difference is measured in tests/shading_env_test.cpp (xsimd::pow(x, 30) on
// (0, 1]: relative error 7.5e-6 at most, < 7e-7 absolute after the 0x11/255 weight).
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "lanes/lanes.h"
#include "shading/normalize.h"
#include "shading/power.h"
#include "shading/vertex.h"
#include "textures/cubemap.h"
#include "textures/sampler.h"

namespace shading {

/// The env scene's light direction (towards the light), normalize(1, -0.5, 1).
inline glm::vec3 env_light_direction() { return glm::normalize(glm::vec3(1.f, -0.5f, 1.f)); }

namespace detail {
inline void write_clip(const glm::vec4& c, float clip[4]) {
  clip[0] = c.x, clip[1] = c.y, clip[2] = c.z, clip[3] = c.w;
}
/// The vertex stages' common start: the world position model * p, and the clip
/// position view_proj * world written to clip.
inline glm::vec4 world_and_clip(const glm::mat4& model, const glm::mat4& view_proj, const glm::vec3& p, float clip[4]) {
  const glm::vec4 wp = model * glm::vec4(p, 1.f);
  write_clip(view_proj * wp, clip);
  return wp;
}
template <class F>
inline lanes::Vec3<F> splat(const glm::vec3& v) {
  return {F(v.x), F(v.y), F(v.z)};
}
}  // namespace detail

/// The reflective sphere (see header comment).
struct EnvProgram {
  using Vertex = MeshVertex;
  static constexpr int kVaryings = 4;     // reflect_dir xyz, lambert
  static constexpr int kDerivatives = 3;  // reflect_dir

  glm::mat4 model{1.f};
  glm::mat3 normal_matrix{1.f};  ///< inverse transpose of mat3(model)
  glm::mat4 view_proj{1.f};
  glm::vec3 camera_position{0.f};
  glm::vec3 light_direction = env_light_direction();
  glm::vec3 base_color{0.5f};
  float mix_ratio = 0.1f;
  const textures::CubeMap* env_map = nullptr;
  textures::Sampler sampler{};  ///< trilinear (seamless: the cube map is bordered)

  void vertex(const Vertex& in, float clip[4], float* v) const {
    const glm::vec4 wp = detail::world_and_clip(model, view_proj, in.position, clip);
    const glm::vec3 n = normalize_or_zero(normal_matrix * in.normal);  // zero normal: r = I, lambert 0, not NaN
    const glm::vec3 i = glm::vec3(wp) - camera_position;
    const glm::vec3 r = i - n * (2.f * glm::dot(n, i));  // reflect(I, N)
    v[0] = r.x, v[1] = r.y, v[2] = r.z;
    v[3] = std::max(0.f, glm::dot(light_direction, n));
  }

  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy) const {
    using V = lanes::Vec3<F>;
    const lanes::Rgba<F> env = textures::sample_cube(*env_map, sampler, V(v[0], v[1], v[2]),
                                                     V(dvdx[0], dvdx[1], dvdx[2]), V(dvdy[0], dvdy[1], dvdy[2]));
    return shade(env, v[3]);
  }

  /// colour = mix(env, base_color * lambert, mix_ratio), alpha 1.
  template <class F>
  lanes::Rgba<F> shade(const lanes::Rgba<F>& env, F lambert) const {
    const F k(mix_ratio);
    return {lanes::mix(env.r, F(base_color.x) * lambert, k), lanes::mix(env.g, F(base_color.y) * lambert, k),
            lanes::mix(env.b, F(base_color.z) * lambert, k), F(1.f)};
  }
};

/// Blinn-Phong of the reflected objects: ambient * c + max(0, N.L) * c +
/// specular * max(0, N.H)^shininess, H = normalize(L + E), E = normalize(eye - P);
/// the specular term is not gated by N.L (docs/scenes.md, Scene "env").
struct PhongProgram {
  using Vertex = MeshVertex;
  static constexpr int kVaryings = 6;  // world normal, world position
  static constexpr int kDerivatives = 0;

  glm::mat4 model{1.f};
  glm::mat3 normal_matrix{1.f};
  glm::mat4 view_proj{1.f};
  glm::vec3 eye{0.f};  ///< camera of the pass: the main camera or the cube camera
  glm::vec3 light_direction = env_light_direction();
  glm::vec3 colour{1.f};
  glm::vec3 ambient{float(0x11) / 255.f};
  glm::vec3 specular{float(0x11) / 255.f};
  float shininess = 30.f;
  SpecularPow specular_pow = SpecularPow::kExact;  ///< shading/power.h
  bool fast_rsqrt = false;                         ///< normalize with lanes::rsqrt_fast (--fast-rsqrt)

  void vertex(const Vertex& in, float clip[4], float* v) const {
    const glm::vec4 wp = detail::world_and_clip(model, view_proj, in.position, clip);
    const glm::vec3 n = normal_matrix * in.normal;
    v[0] = n.x, v[1] = n.y, v[2] = n.z;
    v[3] = wp.x, v[4] = wp.y, v[5] = wp.z;
  }

  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F*, const F*) const {
    using V = lanes::Vec3<F>;
    const V n = normalize_or_zero(V(v[0], v[1], v[2]), fast_rsqrt);  // zero normal: ambient only, not NaN
    const V l = detail::splat<F>(light_direction);
    const V e = lanes::normalize(detail::splat<F>(eye) - V(v[3], v[4], v[5]), fast_rsqrt);
    const V h = lanes::normalize(l + e, fast_rsqrt);
    const F zero(0.f);
    const F lambert = lanes::max(zero, lanes::dot(n, l));
    const F nh = lanes::max(zero, lanes::dot(n, h));
    // pow(0, e) is 0 for e > 0; the select keeps that exact in the SIMD instance too
    const F spec = lanes::select(nh > zero, specular_power(nh, shininess, specular_pow), zero);
    const auto ch = [&](float c, float a, float s) { return F(a * c) + lambert * F(c) + F(s) * spec; };
    return {ch(colour.x, ambient.x, specular.x), ch(colour.y, ambient.y, specular.y),
            ch(colour.z, ambient.z, specular.z), F(1.f)};
  }
};

/// The sky box, seen from inside: colour = textureCube(sky, normalize(world_position)),
/// the LOD from the exact derivatives of the normalized direction.
struct SkyboxProgram {
  using Vertex = MeshVertex;
  static constexpr int kVaryings = 3;
  static constexpr int kDerivatives = 3;

  glm::mat4 model{1.f};
  glm::mat4 view_proj{1.f};
  const textures::CubeMap* sky = nullptr;
  textures::Sampler sampler{};

  void vertex(const Vertex& in, float clip[4], float* v) const {
    const glm::vec4 wp = detail::world_and_clip(model, view_proj, in.position, clip);
    v[0] = wp.x, v[1] = wp.y, v[2] = wp.z;
  }

  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy) const {
    using V = lanes::Vec3<F>;
    const V p(v[0], v[1], v[2]);
    const V px(dvdx[0], dvdx[1], dvdx[2]), py(dvdy[0], dvdy[1], dvdy[2]);
    if constexpr (lanes::kIsScalar<F>) {
      // Reference: the formula as written, d = p / |p| and its derivative
      // dd = (dp - d (d . dp)) / |p|.
      const F inv = lanes::rsqrt(lanes::dot(p, p));
      const V d = p * inv;
      const V dx = (px - d * lanes::dot(d, px)) * inv;
      const V dy = (py - d * lanes::dot(d, py)) * inv;
      const lanes::Rgba<F> c = textures::sample_cube(*sky, sampler, d, dx, dy);
      return {c.r, c.g, c.b, F(1.f)};
    } else {
      // A cube lookup depends on the direction only through sc/|ma| and tc/|ma|,
      // which do not change when the vector is scaled, and neither do their
      // derivatives: normalize(p) and p give the same lookup (up to rounding, checked
      // against the reference instance in tests/shading_env_test.cpp).
      const lanes::Rgba<F> c = textures::sample_cube(*sky, sampler, p, px, py);
      return {c.r, c.g, c.b, F(1.f)};
    }
  }
};

/// One face of the sky box, the fast form of SkyboxProgram: for the triangles of the
/// box face whose outward axis is cube face `face` (a BoxGeometry centred at the
/// origin: every point of that face has the face's axis as its major axis, ties on the
/// edges aside), the direction's face is known and its face coordinates (s, t) are
/// affine in the world position, so they are interpolated as varyings (exactly, by
/// perspective-correct interpolation) and the lookup is textures::sample_cube_face: no
/// normalization, no face selection, the 2D LOD of (s, t). The same texels as
/// SkyboxProgram up to rounding (tests/shading_env_test.cpp); on an edge the
/// neighbouring face is read at its border, which the seamless border makes equal.
struct SkyFaceProgram {
  using Vertex = MeshVertex;
  static constexpr int kVaryings = 2;     // s, t on face `face`
  static constexpr int kDerivatives = 2;  // s, t

  int face = 0;
  glm::mat4 model{1.f};
  glm::mat4 view_proj{1.f};
  const textures::CubeMap* sky = nullptr;
  textures::Sampler sampler{};

  void vertex(const Vertex& in, float clip[4], float* v) const {
    const glm::vec4 wp = detail::world_and_clip(model, view_proj, in.position, clip);
    const glm::vec2 st = textures::cube_face_st(face, glm::vec3(wp));
    v[0] = st.x, v[1] = st.y;
  }

  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy) const {
    const lanes::Rgba<F> c =
        textures::sample_cube_face(*sky, sampler, face, v[0], v[1], dvdx[0], dvdx[1], dvdy[0], dvdy[1]);
    return {c.r, c.g, c.b, F(1.f)};
  }
};

/// What EnvFeedbackProgram found: bit f of faces = face f (or, for a lookup near a
/// face border, one of its four neighbours) is read; max_level = highest mip level read;
/// min_level = finest level read (kNone while no fragment has been recorded).
struct CubeFeedback {
  static constexpr int32_t kNone = 1 << 30;
  std::atomic<uint32_t> faces{0};
  std::atomic<int32_t> max_level{0};
  std::atomic<int32_t> min_level{kNone};
  void reset() {
    faces.store(0, std::memory_order_relaxed);
    max_level.store(0, std::memory_order_relaxed);
    min_level.store(kNone, std::memory_order_relaxed);
  }
};

/// EnvProgram's vertex stage unchanged (same varyings bit for bit) and, per fragment,
/// the face selection and LOD of textures::sample_cube (the same functions on the same
/// lane type, so the same values), recorded conservatively in a CubeFeedback:
///  - levels floor(lod) and floor(lod) + 1 are both counted as read (even when the
///    blend factor is 0);
///  - a lookup whose 2x2 footprint at the coarser of those levels lies within one
///    texel of the face border (in the bordered layout: first column 0 or 1, or last
///    n - 1 or n) marks the four neighbouring faces too (the border texels and
///    corners of a bordered level are copies of, or averages over, the neighbours);
///  - a non-finite direction or LOD marks every face and level.
/// Helper lanes (pixels outside the sphere or behind what is drawn) are not recorded.
/// The colour output is garbage; render it into a target without planes.
struct EnvFeedbackProgram {
  using Vertex = MeshVertex;
  static constexpr int kVaryings = EnvProgram::kVaryings;
  static constexpr int kDerivatives = EnvProgram::kDerivatives;
  static constexpr bool kLiveMask = true;  // helper lanes are not recorded (raster/program.h)

  EnvProgram env;
  CubeFeedback* out = nullptr;

  void vertex(const Vertex& in, float clip[4], float* v) const { env.vertex(in, clip, v); }

  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy, const lanes::Mask<F>& live) const {
    using V = lanes::Vec3<F>;
    const textures::CubeMap& c = *env.env_map;
    const V dir(v[0], v[1], v[2]);
    // the LOD and level choice of sample_cube / sample_cube_lod
    const F lod = textures::cube_lambda(c.size(0), dir, V(dvdx[0], dvdx[1], dvdx[2]), V(dvdy[0], dvdy[1], dvdy[2]),
                                        env.sampler.fast_log2);
    const textures::CubeCoord<F> cc = textures::cube_face_coord(dir);
    const float max_ls = std::min(float(c.levels() - 1), std::max(env.sampler.max_lod, 0.f));
    const F max_l(max_ls);
    const F lam = lanes::clamp(lod, F(0.f), max_l);
    const F coarse = lanes::min(lanes::floor(lam) + F(1.f), max_l);
    constexpr int W = lanes::kIsScalar<F> ? 1 : lanes::kLanes;
    alignas(64) float face[W], s[W], t[W], lv[W], fv[W], lodv[W], dx[W], dy[W], dz[W];
    store(cc.face, face), store(cc.s, s), store(cc.t, t), store(coarse, lv), store(lanes::floor(lam), fv);
    store(lod, lodv), store(dir.x, dx), store(dir.y, dy), store(dir.z, dz);
    alignas(64) float alive[W];
    store(lanes::select(live, F(1.f), F(0.f)), alive);
    uint32_t faces = 0;
    int32_t max_level = 0, min_level = CubeFeedback::kNone;
    for (int k = 0; k < W; ++k) {
      if (alive[k] == 0.f) continue;  // a helper lane: its varyings are extrapolated
      if (!std::isfinite(dx[k]) || !std::isfinite(dy[k]) || !std::isfinite(dz[k]) || std::isnan(lodv[k])) {
        faces = 0x3F, max_level = c.levels() - 1, min_level = 0;
        continue;
      }
      const int f = std::min(5, std::max(0, int(face[k])));
      const int level = int(lv[k]);
      max_level = std::max(max_level, level);
      min_level = std::min(min_level, int32_t(fv[k]));
      const float n = float(c.size(level));
      const float x0 = std::floor(s[k] * n + 0.5f), y0 = std::floor(t[k] * n + 0.5f);
      const bool interior = x0 >= 2.f && x0 <= n - 2.f && y0 >= 2.f && y0 <= n - 2.f;
      faces |= interior ? (1u << f) : 0x3Fu & ~(1u << (f ^ 1));  // f ^ 1: the opposite face
    }
    if ((out->faces.load(std::memory_order_relaxed) | faces) != out->faces.load(std::memory_order_relaxed))
      out->faces.fetch_or(faces, std::memory_order_relaxed);
    int32_t cur = out->max_level.load(std::memory_order_relaxed);
    while (max_level > cur && !out->max_level.compare_exchange_weak(cur, max_level, std::memory_order_relaxed)) {
    }
    cur = out->min_level.load(std::memory_order_relaxed);
    while (min_level < cur && !out->min_level.compare_exchange_weak(cur, min_level, std::memory_order_relaxed)) {
    }
    return {lod, lod, lod, F(1.f)};
  }

 private:
  static void store(float x, float* p) { p[0] = x; }
  template <class A>
  static void store(const xsimd::batch<float, A>& x, float* p) {
    x.store_aligned(p);
  }
};

}  // namespace shading
