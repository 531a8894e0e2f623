// toon.h: the toon shader of the "toon" scene (docs/scenes.md, Scene "toon").
#pragma once

#include <array>
#include <glm/glm.hpp>

#include "lanes/lanes.h"
#include "shading/vertex.h"

namespace shading {

/// The bands' boundaries and colours, defaults as docs/scenes.md, Scene "toon".
struct ToonBands {
  /// exclusive lower bounds of bands 0, 1, 2 on d = N.L, descending; below the last: band 3
  glm::vec3 thresholds{0.8f, 0.6f, 0.3f};
  /// RGBA of bands 0 (brightest) .. 3
  std::array<glm::vec4, 4> colors{
      {{0.8f, 0.8f, 1.0f, 1.f}, {0.3f, 0.3f, 0.6f, 1.f}, {0.2f, 0.2f, 0.4f, 1.f}, {0.1f, 0.1f, 0.2f, 1.f}}};
};

/// The four toon bands: d > 0.8, > 0.6, > 0.3 (exclusive lower bounds), else the
/// darkest (the defaults of ToonBands). NaN (a zero normal) falls through every test
/// to the darkest band.
template <class F>
lanes::Rgba<F> toon_band(F d, const ToonBands& bands = {}) {
  using lanes::select;
  const auto m0 = d > F(bands.thresholds[0]), m1 = d > F(bands.thresholds[1]), m2 = d > F(bands.thresholds[2]);
  const auto& c = bands.colors;
  const auto pick = [&](int k) {
    return select(m0, F(c[0][k]), select(m1, F(c[1][k]), select(m2, F(c[2][k]), F(c[3][k]))));
  };
  return {pick(0), pick(1), pick(2), pick(3)};
}

/// Vertex stage: world-space normal and clip position. Fragment stage: the band
/// of dot(normalize(N), light_direction).
struct ToonProgram {
  using Vertex = MeshVertex;
  static constexpr int kVaryings = 3;  // world normal
  static constexpr int kDerivatives = 0;

  glm::mat4 mvp{1.f};            // view_proj * model
  glm::mat3 normal_matrix{1.f};  // inverse transpose of model's 3x3
  glm::vec3 light_direction = glm::normalize(glm::vec3(1.f, 1.f, 1.f));
  ToonBands bands;
  bool fast_rsqrt = false;  ///< normalize with lanes::rsqrt_fast (--fast-rsqrt)

  void vertex(const Vertex& in, float clip[4], float* var) const {
    const glm::vec4 p = mvp * glm::vec4(in.position, 1.f);
    const glm::vec3 n = normal_matrix * in.normal;
    clip[0] = p.x, clip[1] = p.y, clip[2] = p.z, clip[3] = p.w;
    var[0] = n.x, var[1] = n.y, var[2] = n.z;
  }

  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F*, const F*) const {
    const lanes::Vec3<F> n = lanes::normalize(lanes::Vec3<F>(v[0], v[1], v[2]), fast_rsqrt);
    const F d = lanes::dot(n, lanes::Vec3<F>(F(light_direction.x), F(light_direction.y), F(light_direction.z)));
    return toon_band(d, bands);
  }
};

}  // namespace shading
