// bump.h: the three programs of the "bump" scene (docs/scenes.md, Scene "bump"), for raster/program.h.
//
//   TextureMapProgram   colour = texture(albedo, uv)
//   NormalMapProgram    tangent-space normal mapping, Blinn-Phong
//   ParallaxProgram     uv' = uv + (h * 0.04 - 0.02) * E.xy, then normal mapping at uv'
//
// Varyings: uv first (varyings 0, 1, with analytic derivatives: kDerivatives = 2,
// used for the textures' LOD; parallax: the derivatives of uv', see ParallaxProgram),
// then for the lit programs the tangent-space light vector L (2..4) and eye vector E
// (5..7), unnormalized (normalized per fragment).
// Tangent frame (vertex stage, per vertex: TangentVertex): n = normalize(normal_matrix
// * normal), t = normalize(mat3(model) * tangent.xyz), b = tangent.w * cross(n, t); a
// world vector w goes to tangent space as (w.t, w.b, w.n). The plane's tangent is
// (1, 0, 0, 1). A zero normal or tangent gives the zero frame, and the fragment
// normalizes a zero vector to 0 (shading/normalize.h): such a point is lit by the
// ambient term only.
// Fragment: N = normalize(normal_map.rgb * 2 - 1), L, E normalized, H = normalize(L+E),
//   colour = ambient * base + diffuse * max(0, N.L) * base + specular * max(0, N.H)^shininess,
//   base = albedo(uv), alpha 1.
// The exponent: shading/power.h (exact pow by default, repeated squaring opt-in).
#pragma once

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "lanes/lanes.h"
#include "shading/normalize.h"
#include "shading/power.h"
#include "shading/vertex.h"
#include "textures/sampler.h"
#include "textures/texture2d.h"

namespace shading {

/// Uniforms of the bump programs, defaults as docs/scenes.md, Scene "bump".
struct BumpUniforms {
  glm::mat4 model{1.f};
  glm::mat3 normal_matrix{1.f};  ///< inverse transpose of mat3(model)
  glm::mat4 view_proj{1.f};
  glm::vec3 camera_position{0.f, 0.f, 40.f};
  glm::vec3 light_position{10.f, 10.f, 20.f};
  float ambient = 0.2f;
  glm::vec3 diffuse{0.8f};
  glm::vec3 specular{0.5f};
  float shininess = 32.f;
  float parallax_scale = 0.04f, parallax_bias = -0.02f;
  const textures::Texture2D* albedo = nullptr;
  const textures::Texture2D* normal_map = nullptr;
  const textures::Texture2D* height_map = nullptr;
  textures::Sampler sampler{};  ///< trilinear, repeat
  SpecularPow specular_pow = SpecularPow::kExact;
  bool fast_rsqrt = false;  ///< normalize with lanes::rsqrt_fast (--fast-rsqrt)
};

/// Orthonormal tangent frame of the vertex stage (world space).
struct TangentFrame {
  glm::vec3 t, b, n;
};
/// The frame of a vertex's normal and tangent under the uniforms' matrices (see header comment).
inline TangentFrame tangent_frame(const BumpUniforms& u, const glm::vec3& normal, const glm::vec4& tangent) {
  const glm::vec3 nw = u.normal_matrix * normal, tw = glm::mat3(u.model) * glm::vec3(tangent);
  // a zero normal or tangent has no orientation: a zero frame (L = E = 0, ambient only), not NaN
  if (!(glm::dot(nw, nw) > 0.f && glm::dot(tw, tw) > 0.f)) return {glm::vec3(0.f), glm::vec3(0.f), glm::vec3(0.f)};
  const glm::vec3 n = glm::normalize(nw);
  const glm::vec3 t = glm::normalize(tw);
  return {t, tangent.w * glm::cross(n, t), n};
}

namespace detail {

/// Shared vertex stage: clip position and uv (varyings 0, 1); returns world position.
template <class V>
inline glm::vec3 bump_vertex(const BumpUniforms& u, const V& in, float clip[4], float* v) {
  const glm::vec4 wp = u.model * glm::vec4(in.position, 1.f);
  const glm::vec4 c = u.view_proj * wp;
  clip[0] = c.x, clip[1] = c.y, clip[2] = c.z, clip[3] = c.w;
  v[0] = in.uv.x, v[1] = in.uv.y;
  return glm::vec3(wp);
}

/// Lit vertex stage: also tangent-space L (2..4) and E (5..7).
inline void lit_vertex(const BumpUniforms& u, const TangentVertex& in, float clip[4], float* v) {
  const glm::vec3 wp = bump_vertex(u, in, clip, v);
  const TangentFrame f = tangent_frame(u, in.normal, in.tangent);
  const glm::vec3 l = u.light_position - wp, e = u.camera_position - wp;
  v[2] = glm::dot(l, f.t), v[3] = glm::dot(l, f.b), v[4] = glm::dot(l, f.n);
  v[5] = glm::dot(e, f.t), v[6] = glm::dot(e, f.b), v[7] = glm::dot(e, f.n);
}

/// Normal-mapped Blinn-Phong at (s, t) with the uv derivatives d[0..3] =
/// du/dx, dv/dx, du/dy, dv/dy; L, E tangent space, unnormalized.
template <class F>
inline lanes::Rgba<F> lit_fragment(const BumpUniforms& u, F s, F t, const F* dvdx, const F* dvdy,
                                   const lanes::Vec3<F>& lv, const lanes::Vec3<F>& ev) {
  using lanes::Vec3;
  const lanes::Rgba<F> base = textures::sample(*u.albedo, u.sampler, s, t, dvdx[0], dvdx[1], dvdy[0], dvdy[1]);
  const lanes::Rgba<F> nm = textures::sample(*u.normal_map, u.sampler, s, t, dvdx[0], dvdx[1], dvdy[0], dvdy[1]);
  const F one(1.f), two(2.f), zero(0.f);
  const bool fast = u.fast_rsqrt;
  // zero vectors (a zero frame or texel, the light or eye on the point, L = -E) give 0, not NaN
  const Vec3<F> n = normalize_or_zero(Vec3<F>(nm.r * two - one, nm.g * two - one, nm.b * two - one), fast);
  const Vec3<F> l = normalize_or_zero(lv, fast);
  // h = normalize(l + e) with e = ev / |ev| fused into the sum, explicitly: left to the
  // compiler's contraction, which product it fuses depended on the instance (the
  // 16-lane one fused the other, an ulp apart; tests/shading_lanes_test.cpp)
  const F se = inv_length_or_zero(ev, fast);
  const Vec3<F> h =
      normalize_or_zero(Vec3<F>(lanes::fma(ev.x, se, l.x), lanes::fma(ev.y, se, l.y), lanes::fma(ev.z, se, l.z)), fast);
  const F lambert = lanes::max(zero, lanes::dot(n, l));
  const F phong = lanes::max(zero, lanes::dot(n, h));
  const F spec = specular_power(phong, u.shininess, u.specular_pow);
  const F amb(u.ambient);
  const auto channel = [&](F b, float kd, float ks) { return amb * b + F(kd) * lambert * b + F(ks) * spec; };
  return {channel(base.r, u.diffuse.x, u.specular.x), channel(base.g, u.diffuse.y, u.specular.y),
          channel(base.b, u.diffuse.z, u.specular.z), one};
}

}  // namespace detail

/// colour = texture(albedo, uv), alpha 1.
struct TextureMapProgram : BumpUniforms {
  using Vertex = MeshVertex;
  static constexpr int kVaryings = 2;
  static constexpr int kDerivatives = 2;

  void vertex(const Vertex& in, float clip[4], float* v) const { detail::bump_vertex(*this, in, clip, v); }
  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy) const {
    const lanes::Rgba<F> c = textures::sample(*albedo, sampler, v[0], v[1], dvdx[0], dvdx[1], dvdy[0], dvdy[1]);
    return {c.r, c.g, c.b, F(1.f)};
  }
};

/// Tangent-space normal mapping with Blinn-Phong.
struct NormalMapProgram : BumpUniforms {
  using Vertex = TangentVertex;
  static constexpr int kVaryings = 8;
  static constexpr int kDerivatives = 2;

  void vertex(const Vertex& in, float clip[4], float* v) const { detail::lit_vertex(*this, in, clip, v); }
  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy) const {
    return detail::lit_fragment<F>(*this, v[0], v[1], dvdx, dvdy, {v[2], v[3], v[4]}, {v[5], v[6], v[7]});
  }
};

/// Parallax mapping: uv shifted by (h * scale + bias) * E.xy, then normal mapping.
/// The height map is read at uv with its analytic derivatives; the albedo and normal
/// map at uv' with the derivatives of uv' itself, as a GPU takes them for
/// texture(albedo, uv'): the coarse 2x2 quad differences (lanes::dependent_derivatives;
/// the scalar instance differences uv' at the neighbouring pixel centres). Where the
/// height steps (the brick edges), uv' jumps from pixel to pixel and the LOD rises.
/// All eight varyings have derivatives (kDerivatives = 8): the scalar instance moves
/// them to its neighbours.
struct ParallaxProgram : BumpUniforms {
  using Vertex = TangentVertex;
  static constexpr int kVaryings = 8;
  static constexpr int kDerivatives = 8;
  static constexpr bool kQuadDerivatives = true;

  void vertex(const Vertex& in, float clip[4], float* v) const { detail::lit_vertex(*this, in, clip, v); }

  /// The shifted texture coordinates uv' (exposed for tests).
  template <class F>
  lanes::Vec2<F> parallax_uv(const F* v, const F* dvdx, const F* dvdy) const {
    const F h = textures::sample(*height_map, sampler, v[0], v[1], dvdx[0], dvdx[1], dvdy[0], dvdy[1]).r;
    const F hsb = lanes::fma(h, F(parallax_scale), F(parallax_bias));
    const lanes::Vec3<F> e = normalize_or_zero(lanes::Vec3<F>(v[5], v[6], v[7]), fast_rsqrt);  // E = 0: no shift
    return {lanes::fma(hsb, e.x, v[0]), lanes::fma(hsb, e.y, v[1])};
  }
  /// uv' and its screen derivatives (the dependent lookups' LOD; exposed for tests).
  template <class F>
  /// quad_scale: the frame's derivative scale (raster/program.h, kQuadDerivatives).
  lanes::Grad2<F> parallax_uv_derivatives(const F* v, const F* dvdx, const F* dvdy, float quad_scale = 1.f) const {
    return lanes::dependent_derivatives<kVaryings>([&](const F* w) { return parallax_uv(w, dvdx, dvdy); }, v, dvdx,
                                                   dvdy, quad_scale);
  }
  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy, float quad_scale = 1.f) const {
    const lanes::Grad2<F> uv = parallax_uv_derivatives(v, dvdx, dvdy, quad_scale);
    const F dx[2] = {uv.dx.x, uv.dx.y}, dy[2] = {uv.dy.x, uv.dy.y};
    return detail::lit_fragment<F>(*this, uv.value.x, uv.value.y, dx, dy, {v[2], v[3], v[4]}, {v[5], v[6], v[7]});
  }
};

/// Parallax mapping whose dependent lookups take the analytic derivatives of the
/// unshifted uv instead of uv''s quad differences: no quads to shade whole (deferred
/// shading packs visible pixels), so faster on small triangles, and off from a GPU
/// where the height steps (docs/accuracy.md, "Parallax: the derivatives of uv'").
struct ParallaxAnalyticProgram : ParallaxProgram {
  static constexpr int kDerivatives = 2;
  static constexpr bool kQuadDerivatives = false;
  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F* dvdx, const F* dvdy) const {
    const lanes::Vec2<F> uv = parallax_uv(v, dvdx, dvdy);
    return detail::lit_fragment<F>(*this, uv.x, uv.y, dvdx, dvdy, {v[2], v[3], v[4]}, {v[5], v[6], v[7]});
  }
};

}  // namespace shading
