// basic.h: unlit programs: per-vertex colour lines (the helpers) and a flat colour.
#pragma once

#include <glm/glm.hpp>

#include "lanes/lanes.h"
#include "shading/vertex.h"

namespace shading {

/// A vertex of a helper line (grid, axes): position and colour.
struct LineVertex {
  glm::vec3 position;
  glm::vec3 colour;
};

/// Lines with per-vertex colours (three.js LineBasicMaterial, vertexColors).
struct VertexColourProgram {
  using Vertex = LineVertex;
  static constexpr int kVaryings = 3;
  static constexpr int kDerivatives = 0;

  glm::mat4 mvp{1.f};

  void vertex(const Vertex& in, float clip[4], float* var) const {
    const glm::vec4 p = mvp * glm::vec4(in.position, 1.f);
    clip[0] = p.x, clip[1] = p.y, clip[2] = p.z, clip[3] = p.w;
    var[0] = in.colour.r, var[1] = in.colour.g, var[2] = in.colour.b;
  }
  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F*, const F*) const {
    return {v[0], v[1], v[2], F(1.f)};
  }
};

/// A single colour; the vertex is a bare position (tests, masks).
struct FlatProgram {
  struct Vertex {
    glm::vec3 position;
  };
  static constexpr int kVaryings = 0;
  static constexpr int kDerivatives = 0;

  glm::mat4 mvp{1.f};
  glm::vec4 colour{1.f};

  void vertex(const Vertex& in, float clip[4], float*) const {
    const glm::vec4 p = mvp * glm::vec4(in.position, 1.f);
    clip[0] = p.x, clip[1] = p.y, clip[2] = p.z, clip[3] = p.w;
  }
  template <class F>
  lanes::Rgba<F> fragment(const F*, const F*, const F*) const {
    return {F(colour.r), F(colour.g), F(colour.b), F(colour.a)};
  }
};

}  // namespace shading
