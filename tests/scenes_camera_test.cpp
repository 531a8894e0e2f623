// Cameras, transforms and cube-face cameras against three.js / OpenGL conventions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <numbers>

#include "scenes/camera.h"
#include "textures/cubemap.h"

using namespace scenes;

namespace {

void expect_mat_near(const glm::mat4& a, const glm::mat4& b, float eps = 1e-5f) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(a[c][r], b[c][r], eps) << "column " << c << " row " << r;
}

void expect_vec3_near(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

glm::vec3 project(const glm::mat4& m, glm::vec3 p, float* w = nullptr) {
  const glm::vec4 c = m * glm::vec4(p, 1.0f);
  if (w) *w = c.w;
  return glm::vec3(c) / c.w;
}

}  // namespace

// ---- perspective ------------------------------------------------------------------

TEST(Perspective, EntriesMatchMakePerspective) {
  const float n = 0.1f, f = 1000.0f, aspect = 16.0f / 9.0f;
  const glm::mat4 p = perspective(75.0f, aspect, n, f);
  const double cot = 1.0 / std::tan(37.5 * std::numbers::pi / 180.0);
  EXPECT_NEAR(p[1][1], cot, 1e-6);
  EXPECT_NEAR(p[0][0], cot / aspect, 1e-6);
  EXPECT_NEAR(p[2][2], -(f + n) / (f - n), 1e-6);
  EXPECT_NEAR(p[3][2], -2.0 * f * n / (f - n), 1e-6);
  EXPECT_EQ(p[2][3], -1.0f);
  EXPECT_EQ(p[3][3], 0.0f);
  EXPECT_NEAR(p[2][0], 0.0f, 1e-7);
  EXPECT_NEAR(p[2][1], 0.0f, 1e-7);
  for (int c : {0, 1, 3}) EXPECT_EQ(p[c][3], 0.0f);
  expect_mat_near(p, glm::perspectiveRH_NO(glm::radians(75.0f), aspect, n, f), 1e-4f);
}

TEST(Perspective, NearMapsToMinusOneFarToPlusOne) {
  const glm::mat4 p = perspective(75.0f, 1.5f, 0.1f, 1000.0f);
  EXPECT_NEAR(project(p, {0, 0, -0.1f}).z, -1.0f, 1e-5f);
  EXPECT_NEAR(project(p, {0, 0, -1000.0f}).z, 1.0f, 1e-4f);
  // the top edge of the frustum at depth 1 is tan(37.5 deg)
  EXPECT_NEAR(project(p, {0, float(std::tan(37.5 * std::numbers::pi / 180)), -1}).y, 1.0f, 1e-5f);
}

// ---- lookAt -----------------------------------------------------------------------

TEST(LookAt, TargetMapsToMinusZAndUpToPlusY) {
  const glm::vec3 eye(-10, 20, 30), target(0, 0, 0);
  const glm::mat4 v = lookAt(eye, target, {0, 1, 0});
  const float dist = glm::length(target - eye);
  expect_vec3_near(glm::vec3(v * glm::vec4(target, 1)), {0, 0, -dist}, 1e-4f);
  expect_vec3_near(glm::vec3(v * glm::vec4(eye, 1)), {0, 0, 0}, 1e-4f);
  // a point straight above the eye is in the upper half of the view
  EXPECT_GT((v * glm::vec4(eye + glm::vec3(0, 1, 0), 1)).y, 0.0f);
  // the world x axis points right for this camera (it looks towards -Z overall)
  EXPECT_GT((v * glm::vec4(eye + glm::vec3(1, 0, 0), 1)).x, 0.0f);
  expect_mat_near(v, glm::lookAtRH(eye, target, glm::vec3(0, 1, 0)), 1e-5f);
}

TEST(LookAt, IsInverseOfCameraWorldMatrix) {
  const glm::vec3 eye(3, -2, 7), target(1, 4, -5), up(0, 1, 0);
  expect_mat_near(lookAt(eye, target, up) * camera_world_matrix(eye, target, up), glm::mat4(1.0f), 1e-5f);
}

TEST(LookAt, DegenerateInputsStayFinite) {
  const glm::mat4 same = lookAt({1, 2, 3}, {1, 2, 3}, {0, 1, 0});      // eye == target: looks down -Z
  const glm::mat4 parallel = lookAt({0, 5, 0}, {0, 0, 0}, {0, 1, 0});  // up along the view direction
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      EXPECT_TRUE(std::isfinite(same[c][r]));
      EXPECT_TRUE(std::isfinite(parallel[c][r]));
    }
  expect_mat_near(same, glm::translate(glm::mat4(1), glm::vec3(-1, -2, -3)));
  EXPECT_LT((parallel * glm::vec4(0, 0, 0, 1)).z, -4.99f);
}

TEST(Camera, ViewAndProjUseTheFreeFunctions) {
  Camera cam;
  cam.position = {-10, 20, 30};
  expect_mat_near(cam.view(), lookAt(cam.position, cam.target, cam.up), 0);
  expect_mat_near(cam.proj(2.0f), perspective(75.0f, 2.0f, 0.1f, 1000.0f), 0);
}

// ---- Euler and model matrices -----------------------------------------------------

TEST(Euler, OrderIsXYZ_RxTimesRyTimesRz) {
  const glm::vec3 a(0.3f, -1.1f, 2.4f);
  const glm::mat4 rx = glm::rotate(glm::mat4(1), a.x, glm::vec3(1, 0, 0));
  const glm::mat4 ry = glm::rotate(glm::mat4(1), a.y, glm::vec3(0, 1, 0));
  const glm::mat4 rz = glm::rotate(glm::mat4(1), a.z, glm::vec3(0, 0, 1));
  const glm::mat4 r = euler_xyz(a);
  expect_mat_near(r, rx * ry * rz, 1e-5f);
  // and not the reverse order (so this test can tell them apart)
  const glm::mat4 zyx = rz * ry * rx;
  float diff = 0;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) diff = std::max(diff, std::abs(r[c][k] - zyx[c][k]));
  EXPECT_GT(diff, 0.1f);
}

TEST(ModelMatrix, IsTranslateRotateScale) {
  const glm::vec3 t(1, -2, 3), e(-0.5f, 0.5f, 0.25f), s(2, 3, 0.5f);
  const glm::mat4 expected = glm::translate(glm::mat4(1), t) * euler_xyz(e) * glm::scale(glm::mat4(1), s);
  expect_mat_near(model_matrix(t, e, s), expected, 1e-5f);
}

// ---- Angles of the animation ------------------------------------------------------

// reduce_angle against the exact reduction of the double (80-digit decimal arithmetic,
// rounded to double): equal within an ulp of the result, including 2^20 turns of
// the double 2 pi, whose remainder is 2^20 (double(2 pi) - 2 pi), 1e-10 small. One
// double for 2 pi (std::remainder(a, 2 pi)) is off by k * 2.4e-16, 2e-8 at 5e8.
TEST(Angles, ReduceAngleIsTheExactReductionOfTheDouble) {
  const struct {
    double a, reduced;
  } cases[] = {
      {0x1.921fb54442d18p+2, -2.4492935982947064e-16},  // double(2 pi)
      {5e8, -2.8528949418391005},                       // t = 1e9
      {-5e8, 2.8528949418391005},
      {5e6, -1.7878208354286753},                   // t = 1e7
      {0x1.dcd6500022222p+28, -2.844561616453053},  // 0.5 (1e9 + 1/60)
      {500000000.125, -2.7278949418391005},
      {0x1.921fb54442d18p+22, -2.56827048412547e-10},  // 2^20 double(2 pi)
      {710.0, 6.028870672810744e-05},
  };
  for (const auto& c : cases) {
    const double r = reduce_angle(c.a);
    const double ulp = std::nextafter(std::abs(c.reduced), INFINITY) - std::abs(c.reduced);
    EXPECT_LE(std::abs(r - c.reduced), ulp) << std::hexfloat << c.a << " -> " << r << ", exact " << c.reduced;
    EXPECT_LE(std::abs(r), std::numbers::pi * (1 + 1e-15)) << c.a;
  }
  EXPECT_EQ(reduce_angle(1.0), 1.0);  // no turn to take away: the angle itself
  EXPECT_EQ(reduce_angle(-3.0), -3.0);
  EXPECT_TRUE(std::isnan(reduce_angle(INFINITY)));
  EXPECT_TRUE(std::isnan(reduce_angle(NAN)));
  // the frame step at t = 1e9 survives: 1/60 s is 1/120 rad
  EXPECT_NEAR(reduce_angle(0.5 * (1e9 + 1.0 / 60)) - reduce_angle(0.5 * 1e9), 1.0 / 120, 1e-7);
}

// Sine and cosine of the reduced angle are those of the angle (the math library
// reduces exactly too) over times up to 1e9, within 2 ulps of 1.
TEST(Angles, ReducedAngleKeepsSineAndCosine) {
  for (double t = 7.0; t <= 1e9; t *= 1.37) {
    const double a = 0.5 * t, r = reduce_angle(a);
    EXPECT_NEAR(std::sin(r), std::sin(a), 4.5e-16) << t;
    EXPECT_NEAR(std::cos(r), std::cos(a), 4.5e-16) << t;
  }
}

// animation_angle is the float-rounded angle within a half turn (the images of
// ordinary times as before) and the reduced double beyond.
TEST(Angles, AnimationAngleKeepsTheFloatAngleInsideAHalfTurn) {
  for (double a : {0.0, 0.35, 1.25, -2.0, 3.14159}) EXPECT_EQ(animation_angle(a), double(float(a))) << a;
  for (double a : {3.5, -4.0, 5e6, 5e8}) EXPECT_EQ(animation_angle(a), reduce_angle(a)) << a;
  // the double overloads build the same float matrix as the float ones
  const glm::vec3 e(-0.35f, 0.35f, 0.f);
  EXPECT_EQ(euler_xyz(e), euler_xyz(glm::dvec3(e)));
}

TEST(NormalMatrix, KeepsNormalsPerpendicularUnderNonUniformScale) {
  const glm::mat4 m = model_matrix({4, 5, 6}, {0.7f, -0.2f, 1.3f}, {3, 0.5f, 1.5f});
  const glm::mat3 nm = normal_matrix(m);
  // a surface with tangents t1, t2 and normal n = t1 x t2
  const glm::vec3 t1 = glm::normalize(glm::vec3(1, 2, 0)), t2 = glm::normalize(glm::vec3(0, 1, -3));
  const glm::vec3 n = glm::cross(t1, t2);
  const glm::vec3 wt1 = glm::mat3(m) * t1, wt2 = glm::mat3(m) * t2;
  const glm::vec3 wn = glm::normalize(nm * n);
  EXPECT_NEAR(glm::dot(wn, glm::normalize(wt1)), 0.0f, 1e-5f);
  EXPECT_NEAR(glm::dot(wn, glm::normalize(wt2)), 0.0f, 1e-5f);
  // the naive mat3(m) * n is not perpendicular here (so the test can fail)
  EXPECT_GT(std::abs(glm::dot(glm::normalize(glm::mat3(m) * n), glm::normalize(wt1))), 1e-2f);
  // pure scale (2, 1, 1): inverse-transpose is (0.5, 1, 1)
  const glm::mat3 ns = normal_matrix(model_matrix({0, 0, 0}, {0, 0, 0}, {2, 1, 1}));
  EXPECT_NEAR(ns[0][0], 0.5f, 1e-6f);
  EXPECT_NEAR(ns[1][1], 1.0f, 1e-6f);
  EXPECT_NEAR(ns[2][2], 1.0f, 1e-6f);
}

// ---- cube faces -------------------------------------------------------------------

namespace {

// The OpenGL spec's cube-map face selection table, written out independently of the
// library: returns face, sc, tc, |ma|.
struct GLFace {
  int face;
  float sc, tc, ma;
};
GLFace glCubeTable(glm::vec3 d) {
  const float ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  if (ax >= ay && ax >= az) return d.x > 0 ? GLFace{0, -d.z, -d.y, ax} : GLFace{1, d.z, -d.y, ax};
  if (ay >= az) return d.y > 0 ? GLFace{2, d.x, d.z, ay} : GLFace{3, d.x, -d.z, ay};
  return d.z > 0 ? GLFace{4, d.x, -d.y, az} : GLFace{5, -d.x, -d.y, az};
}

// A small deterministic generator of directions.
struct Lcg {
  uint32_t s = 12345;
  float next() {
    s = s * 1664525u + 1013904223u;
    return float(s >> 8) / float(1 << 24) * 2.0f - 1.0f;
  }
};

}  // namespace

TEST(CubeFace, DirectionsProjectToGLFaceCoordinatesWithRowZeroAtTZero) {
  const glm::vec3 centre(25.0f * std::sin(0.5f), 5.0f, 25.0f * std::cos(0.5f));
  const glm::mat4 proj = cube_face_proj(0.1f, 1000.0f);
  const int size = 512;
  Lcg rng;
  int per_face[6] = {};
  for (int k = 0; k < 3000; ++k) {
    const glm::vec3 d(rng.next(), rng.next(), rng.next());
    if (glm::length(d) < 0.05f) continue;
    const GLFace g = glCubeTable(d);
    const float s = 0.5f * (g.sc / g.ma + 1), t = 0.5f * (g.tc / g.ma + 1);
    ++per_face[g.face];

    // the cube maps' table (which the camera follows) agrees with the spec
    const textures::CubeCoord<float> c = textures::cube_face_coord(lanes::Vec3<float>(d.x, d.y, d.z));
    ASSERT_EQ(int(c.face), g.face);
    EXPECT_NEAR(c.s, s, 1e-6f);
    EXPECT_NEAR(c.t, t, 1e-6f);

    // through the face camera: in front of it, inside the frustum, NDC = (2s-1, 1-2t)
    const glm::vec3 p = centre + d * 37.0f;
    float w = 0;
    const glm::vec3 ndc = project(proj * cube_face_view(g.face, centre), p, &w);
    ASSERT_GT(w, 0.0f);
    EXPECT_NEAR(ndc.x, 2 * s - 1, 1e-4f) << "face " << g.face;
    EXPECT_NEAR(ndc.y, 1 - 2 * t, 1e-4f) << "face " << g.face;
    EXPECT_GT(ndc.z, -1.0f);
    EXPECT_LT(ndc.z, 1.0f);

    // the renderer's viewport (NDC y = +1 is the top of row 0) puts it in row floor(t * N)
    const float row_f = (1.0f - ndc.y) * 0.5f * size, col_f = (ndc.x + 1.0f) * 0.5f * size;
    EXPECT_NEAR(row_f, t * size, 0.05f);
    EXPECT_NEAR(col_f, s * size, 0.05f);
  }
  for (int f = 0; f < 6; ++f) EXPECT_GT(per_face[f], 100) << f;
}

TEST(CubeFace, FaceCentresEdgesAndCornersRoundTrip) {
  const glm::vec3 centre(1, 2, 3);
  const glm::mat4 proj = cube_face_proj();
  const float st[] = {0.02f, 0.25f, 0.5f, 0.75f, 0.98f};
  for (int face = 0; face < 6; ++face) {
    for (float s : st) {
      for (float t : st) {
        const glm::vec3 d = textures::cube_face_direction(face, s, t);
        const GLFace g = glCubeTable(d);
        ASSERT_EQ(g.face, face);
        EXPECT_NEAR(0.5f * (g.sc / g.ma + 1), s, 1e-6f);
        EXPECT_NEAR(0.5f * (g.tc / g.ma + 1), t, 1e-6f);
        const glm::vec3 ndc = project(proj * cube_face_view(face, centre), centre + 3.0f * d);
        EXPECT_NEAR(ndc.x, 2 * s - 1, 1e-5f);
        EXPECT_NEAR(ndc.y, 1 - 2 * t, 1e-5f);
      }
    }
  }
}

TEST(CubeFace, ViewLooksDownFaceAxisWithGLUpVectors) {
  // face axis -> NDC centre; +tc direction -> camera +Y (before the flip)
  const glm::vec3 axis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const glm::vec3 up[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  for (int f = 0; f < 6; ++f) {
    const glm::mat4 v = cube_face_view(f, glm::vec3(0));
    expect_vec3_near(glm::vec3(v * glm::vec4(axis[f], 1)), {0, 0, -1});
    expect_vec3_near(glm::vec3(v * glm::vec4(up[f], 0)), {0, 1, 0});
  }
}

TEST(CubeFace, MatchesThreeJsCubeCameraInGLConvention) {
  // three.js (WebGL coordinate system): fov -90 with up +Y for the side faces,
  // up (0,0,-1) for +Y and (0,0,1) for -Y. Its GL render target stores window row 0
  // (NDC y = -1) as t = 0, i.e. the same as cube_face_proj_gl * cube_face_view.
  const glm::vec3 axis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const glm::vec3 three_up[6] = {{0, 1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}, {0, 1, 0}, {0, 1, 0}};
  const glm::vec3 c(-3, 4, 5);
  for (int f = 0; f < 6; ++f) {
    const glm::mat4 three = perspective(-90.0f, 1.0f, 0.1f, 1000.0f) * lookAt(c, c + axis[f], three_up[f]);
    expect_mat_near(three, cube_face_proj_gl() * cube_face_view(f, c), 1e-5f);
  }
}

TEST(CubeFace, ProjectionFlipsYAndMirrorsWinding) {
  const glm::mat4 gl = cube_face_proj_gl(), flipped = cube_face_proj();
  const glm::vec3 p(0.3f, -0.2f, -2.0f);
  const glm::vec3 a = project(gl, p), b = project(flipped, p);
  EXPECT_NEAR(a.x, b.x, 1e-6f);
  EXPECT_NEAR(a.y, -b.y, 1e-6f);
  EXPECT_NEAR(a.z, b.z, 1e-6f);
  // a triangle facing the +X cube camera, counter-clockwise as seen by it in the world,
  // comes out clockwise (negative signed area, y up) in NDC under cube_face_proj
  const glm::mat4 v = cube_face_view(textures::kPX, glm::vec3(0));
  // built in the face camera's own space: counter-clockwise for x right, y up
  const glm::vec3 cam[3] = {{0, 0, -2}, {1, 0, -2}, {0, 1, -2}};
  const glm::mat4 inv = glm::inverse(v);
  glm::vec3 ndc_gl[3], ndc_fl[3];
  for (int k = 0; k < 3; ++k) {
    const glm::vec3 world = glm::vec3(inv * glm::vec4(cam[k], 1));
    ndc_gl[k] = project(gl * v, world);
    ndc_fl[k] = project(flipped * v, world);
  }
  auto area = [](const glm::vec3* q) {
    return (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[2].x - q[0].x) * (q[1].y - q[0].y);
  };
  EXPECT_GT(area(ndc_gl), 0.0f);
  EXPECT_LT(area(ndc_fl), 0.0f);
  EXPECT_TRUE(kCubeFaceProjMirrors);
  EXPECT_LT(glm::determinant(flipped) * glm::determinant(gl), 0.0f);
}
