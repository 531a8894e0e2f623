// Transforms and cameras with three.js's (and OpenGL's) conventions: right-handed
// world, +Y up, a camera looks down its local -Z, clip space as OpenGL (NDC x, y, z
// in [-1, 1], z = -1 at the near plane). Matrices are glm's column-major mat4, used
// as clip = proj * view * model * vec4(p, 1).
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <numbers>

namespace scenes {

/// OpenGL perspective projection as three.js PerspectiveCamera (zoom 1, no view
/// offset) builds it with Matrix4.make_perspective: vertical field of view fovy_deg in
/// degrees, aspect = width / height, clip z in [-w, w] between near and far.
glm::mat4 perspective(float fovy_deg, float aspect, float near, float far);

/// The world matrix of a camera at eye looking at target (three.js Matrix4.lookAt as
/// Object3D.lookAt uses it for a camera): columns x = normalize(up x z), y = z x x,
/// z = normalize(eye - target), translation eye. Degenerate cases as three.js: eye ==
/// target looks down -Z; up parallel to the view direction nudges z by 1e-4.
glm::mat4 camera_world_matrix(glm::vec3 eye, glm::vec3 target, glm::vec3 up);

/// The view matrix (world to camera space) = inverse(camera_world_matrix): target maps
/// onto the -Z axis, up onto the upper half of the YZ plane.
glm::mat4 lookAt(glm::vec3 eye, glm::vec3 target, glm::vec3 up);

/// Rotation from Euler angles (radians) in three.js's default 'XYZ' order:
/// R = Rx(x) * Ry(y) * Rz(z) (z applied first), as Matrix4.make_rotation_from_euler.
/// Sines and cosines in double, the matrix rounded to float.
glm::mat4 euler_xyz(glm::dvec3 angles);
inline glm::mat4 euler_xyz(glm::vec3 angles) { return euler_xyz(glm::dvec3(angles)); }

/// Object transform M = T * R * S, R = euler_xyz(euler_angles).
glm::mat4 model_matrix(glm::vec3 translation, glm::vec3 euler_angles, glm::vec3 scale = glm::vec3(1.0f));
/// The same, unscaled, for angles in double (an animation's, animation_angle).
glm::mat4 model_matrix(glm::vec3 translation, glm::dvec3 euler_angles);

/// a - 2 pi k for the integer k nearest a / (2 pi): the angle in [-pi, pi] (up to an
/// ulp) with the same sine and cosine, within about an ulp of the exact reduction of
/// the double a (2 pi in three doubles, Cody-Waite with fused multiply-adds: the first
/// step is exact, the others add at most an ulp; tested for |a| up to 5e8, |k| < 2^27).
/// Non-finite a gives NaN.
double reduce_angle(double a);

/// The angle of an animation (radians) as the scenes use it: inside [-pi, pi] the
/// float-rounded angle the scenes have always used (the same images at every time
/// t that keeps it there); beyond, reduce_angle(a), exact in double, so that a large
/// --time still moves the scene by the frame step (a float angle of 5e6 rad is 0.5 rad
/// coarse).
inline double animation_angle(double a) {
  return a >= -std::numbers::pi && a <= std::numbers::pi ? double(float(a)) : reduce_angle(a);
}

/// Inverse-transpose of the upper 3x3 of model: takes object-space normals to world
/// space (the scenes' shaders work in world space). Not normalized.
glm::mat3 normal_matrix(const glm::mat4& model);

/// A perspective camera as three.js PerspectiveCamera + lookAt(target).
struct Camera {
  glm::vec3 position{0.0f, 0.0f, 5.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovy_deg = 75.0f;
  float near = 0.1f;
  float far = 1000.0f;

  /// World to camera space, lookAt(position, target, up).
  glm::mat4 view() const;
  /// perspective(fovy_deg, aspect, near, far).
  glm::mat4 proj(float aspect) const;
};

// ---------------------------------------------------------------------------------
// Cube-map cameras (OpenGL cube-map convention, as three.js's CubeCamera renders into
// a WebGL cube render target).
//
// Face index:  0 = +X, 1 = -X, 2 = +Y, 3 = -Y, 4 = +Z, 5 = -Z   (GL face order).
//
// A direction d selects the face of its major axis ma and face coordinates
//   s = (sc / |ma| + 1) / 2,  t = (tc / |ma| + 1) / 2        (GL spec table)
//   +X: sc = -z, tc = -y     -X: sc = +z, tc = -y
//   +Y: sc = +x, tc = +z     -Y: sc = +x, tc = -z
//   +Z: sc = +x, tc = -y     -Z: sc = -x, tc = -y
//
// Face images are stored row 0 = t = 0, column 0 = s = 0 (not flipped; docs/scenes.md, Textures).
// Pixel (column c, row r) of an N x N face is the direction at s = (c + 0.5) / N,
// t = (r + 0.5) / N. Drawn as the images are stored (each square: row 0 at its top,
// s grows to the right, t grows downwards; the letters at a square's edges are the
// world direction of that edge), the faces fold into a cube seen from OUTSIDE:
//
//                 +-----------+
//                 |    -Z     |
//                 |-X  +Y   +X|
//                 |    +Z     |
//     +-----------+-----------+-----------+-----------+
//     |    +Y     |    +Y     |    +Y     |    +Y     |
//     |-Z  -X   +Z|-X  +Z   +X|+Z  +X   -Z|+X  -Z   -X|
//     |    -Y     |    -Y     |    -Y     |    -Y     |
//     +-----------+-----------+-----------+-----------+
//                 |    +Z     |
//                 |-X  -Y   +X|
//                 |    -Z     |
//                 +-----------+
//
// So row 0 of each face is: +X, -X, +Z, -Z faces: the +Y edge (the sky side);
// +Y face: the -Z edge; -Y face: the +Z edge.
//
// Seen from INSIDE the cube (where a cube camera sits), every stored face is a
// left-right mirror of what a normal camera would show. Consequently:
//   cube_face_view(face) is a proper (non-mirroring) camera looking down the face axis
//   with its up vector along +tc: +X, -X, +Z, -Z: up -Y;  +Y: up +Z;  -Y: up -Z
//   (three.js CubeCamera's up vectors combined with its fov of -90 give the same).
//   With the plain GL projection (cube_face_proj_gl) NDC = (2s - 1, 2t - 1): GL's window
//   y = 0 (bottom) is t = 0, which is why GL's render-to-cube-face needs no flip.
//   This renderer puts NDC y = +1 at image row 0, so cube_face_proj flips NDC y:
//   NDC = (2s - 1, 1 - 2t), and the rendered image then has row 0 = t = 0.
// WINDING: the y flip mirrors the image, so a counter-clockwise (front) triangle of
// the world appears clockwise in NDC/screen space under cube_face_proj. A renderer
// that culls back faces by screen-space winding must treat CLOCKWISE as front when
// drawing with cube_face_proj (kCubeFaceProjMirrors).
// ---------------------------------------------------------------------------------

// Face indices, face selection and (s, t) are the cube maps' own (textures/cubemap.h:
// textures::CubeFace, textures::cube_face_coord, textures::cube_face_direction), so the
// cube camera and the sampler cannot disagree.

/// View matrix of the cube camera for face 0..5 (textures::CubeFace order) at centre.
glm::mat4 cube_face_view(int face, glm::vec3 centre);

/// 90-degree, aspect-1 perspective with NDC y flipped, so that, with the renderer's
/// "NDC y = +1 is image row 0", image row 0 is t = 0 of the face. Mirrors the image:
/// front faces appear clockwise (kCubeFaceProjMirrors).
glm::mat4 cube_face_proj(float near = 0.1f, float far = 1000.0f);

/// Plain GL 90-degree, aspect-1 perspective (NDC y = 2t - 1), for a renderer that
/// stores row 0 at NDC y = -1 instead.
glm::mat4 cube_face_proj_gl(float near = 0.1f, float far = 1000.0f);

/// cube_face_proj reverses screen-space winding (it is cube_face_proj_gl with clip y negated).
inline constexpr bool kCubeFaceProjMirrors = true;

}  // namespace scenes
