// Cameras and transforms; conventions in camera.h.
#include "scenes/camera.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <numbers>

namespace scenes {
namespace {

// three.js Matrix4.lookAt on doubles, returning the rotation columns x, y, z.
void look_at_basis(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, glm::dvec3& x, glm::dvec3& y, glm::dvec3& z) {
  z = eye - target;
  if (glm::dot(z, z) == 0) z.z = 1;  // eye and target coincide
  z = glm::normalize(z);
  x = glm::cross(up, z);
  if (glm::dot(x, x) == 0) {  // up parallel to the view direction
    if (std::abs(up.z) == 1)
      z.x += 0.0001;
    else
      z.z += 0.0001;
    z = glm::normalize(z);
    x = glm::cross(up, z);
  }
  x = glm::normalize(x);
  y = glm::cross(z, x);
}

// The up vector (+tc axis) and view direction of each cube face.
struct FaceFrame {
  glm::vec3 forward, up;
};
constexpr FaceFrame kFaceFrames[6] = {
    {{1, 0, 0}, {0, -1, 0}},   // +X
    {{-1, 0, 0}, {0, -1, 0}},  // -X
    {{0, 1, 0}, {0, 0, 1}},    // +Y
    {{0, -1, 0}, {0, 0, -1}},  // -Y
    {{0, 0, 1}, {0, -1, 0}},   // +Z
    {{0, 0, -1}, {0, -1, 0}},  // -Z
};

}  // namespace

glm::mat4 perspective(float fovy_deg, float aspect, float near, float far) {
  // frustum bounds as PerspectiveCamera.updateProjectionMatrix
  const double n = near, f = far;
  const double top = n * std::tan(std::numbers::pi / 180.0 * 0.5 * double(fovy_deg));
  const double height = 2 * top;
  const double width = double(aspect) * height;
  const double left = -0.5 * width, right = left + width, bottom = top - height;

  // Matrix4.make_perspective (OpenGL clip space)
  glm::mat4 m(0.0f);
  m[0][0] = float(2 * n / (right - left));
  m[1][1] = float(2 * n / (top - bottom));
  m[2][0] = float((right + left) / (right - left));
  m[2][1] = float((top + bottom) / (top - bottom));
  m[2][2] = float(-(f + n) / (f - n));
  m[2][3] = -1.0f;
  m[3][2] = float(-2 * f * n / (f - n));
  return m;
}

glm::mat4 camera_world_matrix(glm::vec3 eye, glm::vec3 target, glm::vec3 up) {
  glm::dvec3 x, y, z;
  look_at_basis(eye, target, up, x, y, z);
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(glm::vec3(x), 0.0f);
  m[1] = glm::vec4(glm::vec3(y), 0.0f);
  m[2] = glm::vec4(glm::vec3(z), 0.0f);
  m[3] = glm::vec4(eye, 1.0f);
  return m;
}

glm::mat4 lookAt(glm::vec3 eye, glm::vec3 target, glm::vec3 up) {
  // inverse of a rigid transform: transpose the rotation, rotate the translation back
  glm::dvec3 x, y, z;
  look_at_basis(eye, target, up, x, y, z);
  const glm::dvec3 e(eye);
  glm::mat4 v(1.0f);
  v[0] = glm::vec4(float(x.x), float(y.x), float(z.x), 0.0f);
  v[1] = glm::vec4(float(x.y), float(y.y), float(z.y), 0.0f);
  v[2] = glm::vec4(float(x.z), float(y.z), float(z.z), 0.0f);
  v[3] = glm::vec4(float(-glm::dot(x, e)), float(-glm::dot(y, e)), float(-glm::dot(z, e)), 1.0f);
  return v;
}

glm::mat4 euler_xyz(glm::dvec3 angles) {
  // Matrix4.make_rotation_from_euler, order 'XYZ' (element names as three.js)
  const double a = std::cos(angles.x), b = std::sin(angles.x);
  const double c = std::cos(angles.y), d = std::sin(angles.y);
  const double e = std::cos(angles.z), f = std::sin(angles.z);
  const double ae = a * e, af = a * f, be = b * e, bf = b * f;
  glm::mat4 m(1.0f);
  // m[column][row]
  m[0][0] = float(c * e);
  m[1][0] = float(-c * f);
  m[2][0] = float(d);
  m[0][1] = float(af + be * d);
  m[1][1] = float(ae - bf * d);
  m[2][1] = float(-b * c);
  m[0][2] = float(bf - ae * d);
  m[1][2] = float(be + af * d);
  m[2][2] = float(a * c);
  return m;
}

namespace {
// T * rotation * S
glm::mat4 translate_rotate_scale(glm::vec3 translation, glm::mat4 m, glm::vec3 scale) {
  m[0] *= scale.x;
  m[1] *= scale.y;
  m[2] *= scale.z;
  m[3] = glm::vec4(translation, 1.0f);
  return m;
}
}  // namespace

glm::mat4 model_matrix(glm::vec3 translation, glm::vec3 euler_angles, glm::vec3 scale) {
  return translate_rotate_scale(translation, euler_xyz(euler_angles), scale);
}

glm::mat4 model_matrix(glm::vec3 translation, glm::dvec3 euler_angles) {
  return translate_rotate_scale(translation, euler_xyz(euler_angles), glm::vec3(1.0f));
}

double reduce_angle(double a) {
  if (!std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();
  // 2 pi = kTwoPi1 + kTwoPi2 + kTwoPi3 (each the double nearest the rest). a is a
  // multiple of its ulp (>= 2^-51 beyond pi), k kTwoPi1 one of 2^-50, and their
  // difference is below 4 in magnitude: a multiple of 2^-51 under 2^53 of them, so
  // the first fma is exact; the second and third round once each.
  constexpr double kTwoPi1 = 0x1.921fb54442d18p+2;     // 6.283185307179586
  constexpr double kTwoPi2 = 0x1.1a62633145c07p-52;    // 2.4492935982947064e-16
  constexpr double kTwoPi3 = -0x1.f1976b7ed8fbcp-108;  // -5.989539619436679e-33
  const double k = std::nearbyint(a * (1.0 / kTwoPi1));
  if (k == 0.0) return a;
  const double r1 = std::fma(-k, kTwoPi1, a);
  const double r2 = std::fma(-k, kTwoPi2, r1);
  return std::fma(-k, kTwoPi3, r2);
}

glm::mat3 normal_matrix(const glm::mat4& model) { return glm::transpose(glm::inverse(glm::mat3(model))); }

glm::mat4 Camera::view() const { return lookAt(position, target, up); }

glm::mat4 Camera::proj(float aspect) const { return perspective(fovy_deg, aspect, near, far); }

glm::mat4 cube_face_view(int face, glm::vec3 centre) {
  const FaceFrame& fr = kFaceFrames[face < 0 || face > 5 ? 0 : face];
  return lookAt(centre, centre + fr.forward, fr.up);
}

glm::mat4 cube_face_proj_gl(float near, float far) { return perspective(90.0f, 1.0f, near, far); }

glm::mat4 cube_face_proj(float near, float far) {
  // negate the clip y row: NDC y = 1 - 2t, so image row 0 (NDC y = +1) is t = 0
  glm::mat4 p = cube_face_proj_gl(near, far);
  for (int col = 0; col < 4; ++col) p[col][1] = -p[col][1];
  return p;
}

}  // namespace scenes
