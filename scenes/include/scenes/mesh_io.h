// Triangle meshes from files: Wavefront OBJ (tinyobjloader) and glTF 2.0 .gltf / .glb
// (tinygltf, with KHR_draco_mesh_compression decoded by Draco), read into one MeshData
// with every shape / primitive merged, plus the pieces a scene needs to use it in
// place of its built-in object: normal and tangent generation where the file has
// none, a bounding sphere and a fit onto another object's sphere. The writers exist
// for tests and benchmarks (a generator's mesh written out and read back is the same
// floats). Bad files throw std::runtime_error with one line naming the file and the
// problem; nothing here writes anything but the writers' own output. docs/meshes.md
// describes the formats, what is read, what is computed and the errors.
#pragma once

#include <cstddef>
#include <glm/vec3.hpp>
#include <string>

#include "scenes/geometry.h"

namespace scenes {

/// What load_mesh found in the file (the rest of the MeshData was computed).
struct MeshLoadInfo {
  std::string path;            ///< the file, as given
  bool had_normals = false;    ///< every shape / primitive had normals (else computed)
  bool had_uvs = false;        ///< every shape / primitive had uvs (else uvs are (0, 0))
  bool had_tangents = false;   ///< every primitive had TANGENT (else tangents are empty)
  std::size_t primitives = 0;  ///< OBJ shapes / glTF primitives with triangles (per node instance)
  bool draco = false;          ///< some primitive was KHR_draco_mesh_compression
};

/// Reads a triangle mesh: .obj, .gltf or .glb (extension case-insensitive). The result
/// is indexed, with counter-clockwise front faces, one normal and uv per vertex
/// (normals computed where the file has none, uvs (0, 0) where it has none) and
/// tangents as the file gives them (glTF TANGENT) or empty (compute_tangents fills
/// them). glTF: the default scene (else scene 0, else every root node) with node
/// transforms applied. Throws std::runtime_error, one line "PATH: problem", on a
/// missing, empty, unreadable or truncated file, one without triangles, indices out
/// of range, NaN/Inf positions, more than 2^31 indices, a missing external buffer or
/// an unsupported required glTF extension.
MeshData load_mesh(const std::string& path, MeshLoadInfo* info = nullptr);

/// Throws the one-line error for a mesh without texture coordinates used where a
/// scene samples textures: "PATH: the mesh has no texture coordinates (OBJ vt /
/// glTF TEXCOORD_0), which the SCENE scene needs". Does nothing when info.had_uvs.
void require_uvs(const MeshLoadInfo& info, const std::string& scene);

/// Smooth vertex normals from the triangles: each triangle adds its face normal to
/// its three vertices, weighted by its area and by the triangle's angle at that
/// vertex (so splitting a face into more triangles does not change the result).
/// Degenerate triangles add nothing; a vertex that gets nothing has (0, 0, 1).
/// Vertices are shared only through indices: split vertices (uv seams) are not
/// averaged (load_mesh smooths OBJ files across shared positions itself).
void compute_normals(MeshData& mesh);

/// Per-vertex tangents (xyz unit, w handedness) from the uvs and the normals, as the
/// glTF specification describes: each triangle's uv gradients dP/du and dP/dv are
/// added to its vertices, then t = Gram-Schmidt(dP/du) against the normal and
/// w = sign of dot(cross(n, t), dP/dv) (+1 when zero). A vertex without a usable
/// gradient (no uvs, degenerate uvs) gets a unit vector perpendicular to its normal,
/// w = +1. Needs normals and uvs of the vertex count (a mesh without uvs gets the
/// fallback everywhere).
void compute_tangents(MeshData& mesh);

/// A sphere around a mesh.
struct BoundingSphere {
  glm::vec3 centre{0.f};
  float radius = 0.f;
};

/// The centre of the axis-aligned box of the vertices used by triangles (all vertices
/// when there are no indices) and the largest distance from it to one of them,
/// computed in double: deterministic, at most sqrt(3) times the smallest sphere's
/// radius. An empty mesh gives centre 0, radius 0.
BoundingSphere bounding_sphere(const MeshData& mesh);

/// Scales (uniformly) and translates the positions so that bounding_sphere(mesh)
/// becomes target; normals and tangents are unchanged (a uniform positive scale keeps
/// directions). A mesh already on target, or with radius 0, is left as it is.
void fit_mesh(MeshData& mesh, const BoundingSphere& target);

/// Writes a Wavefront OBJ: one v, vt and vn per vertex (floats with 9 significant
/// digits: read back exactly; vt and vn only where the mesh has one per vertex) and
/// one "f a/a/a b/b/b c/c/c" per triangle (a//a, a/a or a without them). Tangents
/// are not written (OBJ has none). Throws std::runtime_error if the file cannot be
/// written.
void write_obj(const MeshData& mesh, const std::string& path);

/// Writes glTF 2.0: POSITION, NORMAL, TEXCOORD_0, TANGENT (when present) and uint32
/// indices, one mesh, one node, one scene. ".glb": binary with the buffer embedded;
/// ".gltf": JSON with the buffer in an external PATH-stem.bin when external_buffer,
/// else as a base64 data URI. Throws std::runtime_error for another extension or a
/// file that cannot be written.
void write_gltf(const MeshData& mesh, const std::string& path, bool external_buffer = false);

}  // namespace scenes
