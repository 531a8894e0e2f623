// Internal to the scenes library: normal generation over groups of vertices, which
// load_mesh uses to smooth an OBJ file across vertices that share a position (and a
// smoothing group) but were split by their uvs. compute_normals (mesh_io.h) is the
// one-group-per-vertex case.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "scenes/geometry.h"

namespace scenes {

/// A vertex whose normal compute_normals_grouped leaves as it is.
inline constexpr uint32_t kNoGroup = 0xffffffffu;

/// Sets the normal of every vertex v with group[v] != kNoGroup to the normalized
/// area-and-angle-weighted sum over every triangle corner whose vertex is in the same
/// group ((0, 0, 1) if that sum is zero). group has one entry per vertex, values below
/// group_count or kNoGroup; mesh.normals is resized to the vertex count.
void compute_normals_grouped(MeshData& mesh, const std::vector<uint32_t>& group, std::size_t group_count);

}  // namespace scenes
