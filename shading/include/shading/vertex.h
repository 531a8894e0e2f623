// vertex.h: the vertex layouts shared by the mesh shaders: MeshVertex, and
// TangentVertex for the programs that light in tangent space (shading/bump.h).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace shading {

/// One mesh vertex: object-space position and normal, texture coordinates.
struct MeshVertex {
  glm::vec3 position, normal;
  glm::vec2 uv;
};

/// A mesh vertex with its tangent frame (the normal- and parallax-mapping programs):
/// tangent.xyz along increasing u, tangent.w = +-1 the handedness, bitangent =
/// w * cross(normal, tangent.xyz) (glTF's convention).
struct TangentVertex {
  glm::vec3 position, normal;
  glm::vec2 uv;
  glm::vec4 tangent;
};

}  // namespace shading
