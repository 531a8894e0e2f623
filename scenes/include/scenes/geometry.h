// Triangle-mesh generators that reproduce three.js's built-in geometries (r150 era)
// vertex for vertex: same vertex order, same index order (and so the same winding:
// counter-clockwise seen from outside is the front face), same normals and uvs.
// Every generator is indexed, as three.js's are. Values are computed in double
// precision, as JavaScript does, and stored as float, as three.js's Float32 buffer
// attributes do.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <vector>

namespace scenes {

/// An indexed triangle list. positions, normals and uvs have one entry per vertex;
/// tangents are either empty or one per vertex; indices come in threes, one triangle
/// each, counter-clockwise front faces. A tangent is glTF's: xyz the direction of
/// increasing u, w the handedness (+1 or -1), bitangent = w * cross(normal, tangent.xyz).
struct MeshData {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  std::vector<glm::vec4> tangents;  ///< may be empty (the plane and loaded meshes fill it)
  std::vector<uint32_t> indices;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return indices.size() / 3; }
};

/// three.js TorusGeometry(radius, tube, radial_segments, tubular_segments), full arc.
/// (radial_segments + 1) * (tubular_segments + 1) vertices, row j (around the tube)
/// major, i (around the ring) minor; 6 * radial * tubular indices.
MeshData torus_geometry(float radius, float tube, int radial_segments, int tubular_segments);

/// three.js PlaneGeometry(width, height, width_segments, height_segments): the XY plane
/// facing +Z, centred at the origin; vertex rows from y = +h/2 (top) down to -h/2;
/// uv = (ix / w_segs, 1 - iy / h_segs); normal +Z; tangents filled with (1, 0, 0, 1):
/// +X (the direction of increasing u), handedness +1, so the bitangent is +Y.
MeshData plane_geometry(float width, float height, int width_segments = 1, int height_segments = 1);

/// three.js SphereGeometry(radius, width_segments, height_segments) with the default
/// phi_start 0, phi_length 2 pi, theta_start 0, theta_length pi. Segments are clamped
/// to at least 3 / 2 as three.js does. (w + 1) * (h + 1) vertices; the pole rows
/// keep their w + 1 coincident vertices (uv.x offset by +-0.5 / w) and the
/// degenerate triangle of each pole quad is skipped, so the index count is
/// 6 * w * (h - 1). For (5, 64, 64): 4225 vertices, 24192 indices (8064 triangles).
MeshData sphere_geometry(float radius, int width_segments = 32, int height_segments = 16);

/// three.js TorusKnotGeometry(radius, tube, tubular_segments, radial_segments, p, q).
/// (tubular_segments + 1) * (radial_segments + 1) vertices, i (along the curve) major;
/// 6 * tubular * radial indices.
MeshData torus_knot_geometry(float radius, float tube, int tubular_segments, int radial_segments, int p = 2, int q = 3);

/// three.js CylinderGeometry(radius_top, radius_bottom, height, radial_segments,
/// height_segments, open_ended), full theta range, axis along Y, centred. Vertex and
/// index blocks in three.js's group order: torso, then the top cap (if not open and
/// radius_top > 0), then the bottom cap (if not open and radius_bottom > 0). Each cap
/// has radial_segments centre vertices followed by radial_segments + 1 rim vertices.
MeshData cylinder_geometry(float radius_top, float radius_bottom, float height, int radial_segments,
                           int height_segments = 1, bool open_ended = false);

/// three.js BoxGeometry(width, height, depth) with one segment per side: 24 vertices
/// and 36 indices, faces in the order +X, -X, +Y, -Y, +Z, -Z (4 vertices each, each
/// face's vertices in three.js's build_plane order), normals facing outwards.
MeshData box_geometry(float width, float height, float depth);

/// What validate_mesh found. A mesh is clean when every count is zero.
struct MeshValidation {
  std::size_t non_finite_positions = 0;  ///< vertices whose position has a NaN or Inf
  std::size_t non_finite_normals = 0;    ///< vertices whose normal has a NaN or Inf
  std::size_t out_of_range_indices = 0;  ///< indices >= positions.size()
  std::size_t bad_triangles = 0;         ///< triangles with a bad index or a non-finite position
  bool attribute_size_mismatch = false;  ///< normals/uvs/tangents not matching positions
  bool index_count_not_multiple_of3 = false;

  bool ok() const {
    return non_finite_positions == 0 && non_finite_normals == 0 && out_of_range_indices == 0 && bad_triangles == 0 &&
           !attribute_size_mismatch && !index_count_not_multiple_of3;
  }
};

/// Counts what would make a renderer misbehave on this mesh. Never throws and never
/// reads out of bounds, whatever the mesh holds (attribute arrays shorter than
/// positions are reported, not indexed).
MeshValidation validate_mesh(const MeshData& mesh);

}  // namespace scenes
