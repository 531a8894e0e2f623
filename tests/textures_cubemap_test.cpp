// Tests of cube maps: face selection, (s, t), LOD, borders, seamless filtering.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "textures/cubemap.h"
#include "textures/procedural.h"

using namespace textures;
using lanes::Rgba;
using lanes::Vec3;
using lanes::vfloat;

namespace {

/// Reference face selection written straight from the GL table (tie rule X > Y > Z).
struct RefCoord {
  int face;
  double s, t;
};
RefCoord ref_face(double x, double y, double z) {
  const double ax = std::fabs(x), ay = std::fabs(y), az = std::fabs(z);
  double sc, tc, ma;
  int face;
  if (ax >= ay && ax >= az) {
    if (x >= 0)
      face = 0, sc = -z, tc = -y, ma = ax;
    else
      face = 1, sc = z, tc = -y, ma = ax;
  } else if (ay >= az) {
    if (y >= 0)
      face = 2, sc = x, tc = z, ma = ay;
    else
      face = 3, sc = x, tc = -z, ma = ay;
  } else {
    if (z >= 0)
      face = 4, sc = x, tc = -y, ma = az;
    else
      face = 5, sc = -x, tc = -y, ma = az;
  }
  return {face, 0.5 * (sc / ma + 1), 0.5 * (tc / ma + 1)};
}

/// A cube map whose face f is the constant colour (40 f, 255 - 40 f, 0).
CubeMap constant_faces(int n) {
  std::array<std::vector<uint32_t>, 6> faces;
  std::array<const uint32_t*, 6> p;
  for (int f = 0; f < 6; ++f) {
    faces[f].assign(size_t(n) * n, pack_rgba8(40 * f, 255 - 40 * f, 0, 255));
    p[f] = faces[f].data();
  }
  return CubeMap::from_faces(p, n);
}

/// A cube map of random texels.
CubeMap random_faces(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::array<std::vector<uint32_t>, 6> faces;
  std::array<const uint32_t*, 6> p;
  for (int f = 0; f < 6; ++f) {
    faces[f].resize(size_t(n) * n);
    for (auto& t : faces[f]) t = rng();
    p[f] = faces[f].data();
  }
  return CubeMap::from_faces(p, n);
}

Rgba<float> lookup(const CubeMap& c, Filter f, glm::vec3 d, float lod = 0.f) {
  Sampler s;
  s.filter = f;
  return sample_cube_lod<float>(c, s, Vec3<float>(d.x, d.y, d.z), lod);
}

}  // namespace

TEST(CubeMap, SixAxesSelectTheirFacesAtTheCentre) {
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int f = 0; f < 6; ++f) {
    const CubeCoord<float> c = cube_face_coord(Vec3<float>(axes[f].x, axes[f].y, axes[f].z));
    EXPECT_EQ(int(c.face), f);
    EXPECT_EQ(c.s, 0.5f);
    EXPECT_EQ(c.t, 0.5f);
  }
}

TEST(CubeMap, FaceCoordinatesFollowTheGlTable) {
  // (x, y, z) with x major and small y, z: sc = -z, tc = -y on px, etc.
  struct Case {
    glm::vec3 d;
    int face;
    float s, t;
  };
  const Case cases[] = {
      {{2, 0.5f, -1}, kPX, 0.75f, 0.375f},   // sc = -z = 1,  tc = -y = -0.5, ma 2
      {{-2, 0.5f, -1}, kNX, 0.25f, 0.375f},  // sc = z = -1
      {{0.5f, 2, -1}, kPY, 0.625f, 0.25f},   // sc = x, tc = z
      {{0.5f, -2, -1}, kNY, 0.625f, 0.75f},  // sc = x, tc = -z
      {{0.5f, -1, 2}, kPZ, 0.625f, 0.75f},   // sc = x, tc = -y
      {{0.5f, -1, -2}, kNZ, 0.375f, 0.75f},  // sc = -x, tc = -y
  };
  for (const Case& c : cases) {
    const CubeCoord<float> cc = cube_face_coord(Vec3<float>(c.d.x, c.d.y, c.d.z));
    EXPECT_EQ(int(cc.face), c.face);
    EXPECT_FLOAT_EQ(cc.s, c.s) << c.face;
    EXPECT_FLOAT_EQ(cc.t, c.t) << c.face;
    // and back
    const glm::vec3 back = cube_face_direction(c.face, c.s, c.t);
    const float m = std::max({std::fabs(c.d.x), std::fabs(c.d.y), std::fabs(c.d.z)});
    EXPECT_NEAR(back.x, c.d.x / m, 1e-6f);
    EXPECT_NEAR(back.y, c.d.y / m, 1e-6f);
    EXPECT_NEAR(back.z, c.d.z / m, 1e-6f);
  }
}

TEST(CubeMap, TiesOnEdgesAndCornersPreferXThenY) {
  const std::pair<glm::vec3, int> cases[] = {
      {{1, 1, 0}, kPX},    {{-1, 1, 0}, kNX},      {{1, 0, 1}, kPX},   {{1, 0, -1}, kPX},
      {{0, 1, 1}, kPY},    {{0, -1, 1}, kNY},      {{0, 1, -1}, kPY},  {{1, 1, 1}, kPX},
      {{-1, -1, -1}, kNX}, {{0.f, -0.f, -1}, kNZ}, {{-0.f, 0, 0}, kPX} /* zero vector: X face, positive for -0 */};
  for (auto [d, face] : cases) {
    EXPECT_EQ(int(cube_face_coord(Vec3<float>(d.x, d.y, d.z)).face), face) << d.x << " " << d.y << " " << d.z;
    EXPECT_EQ(ref_face(d.x, d.y, d.z).face, face);
  }
  // on an edge both faces agree on the point: (1, 1, 0.5) on px is s = 0.25, t = 0
  const CubeCoord<float> c = cube_face_coord(Vec3<float>(1, 1, 0.5f));
  EXPECT_FLOAT_EQ(c.s, 0.25f);
  EXPECT_FLOAT_EQ(c.t, 0.f);
}

TEST(CubeMap, RandomDirectionsMatchReferenceScalarAndSimd) {
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  for (int it = 0; it < 2000; ++it) {
    alignas(64) float x[lanes::kLanes], y[lanes::kLanes], z[lanes::kLanes], face[lanes::kLanes], s[lanes::kLanes],
        t[lanes::kLanes];
    for (int i = 0; i < lanes::kLanes; ++i) x[i] = g(rng), y[i] = g(rng), z[i] = g(rng);
    if (it % 10 == 0) y[0] = x[0], z[1] = -x[1];  // exact ties
    const CubeCoord<vfloat> cv =
        cube_face_coord(Vec3<vfloat>(vfloat::load_aligned(x), vfloat::load_aligned(y), vfloat::load_aligned(z)));
    cv.face.store_aligned(face), cv.s.store_aligned(s), cv.t.store_aligned(t);
    for (int i = 0; i < lanes::kLanes; ++i) {
      const RefCoord r = ref_face(x[i], y[i], z[i]);
      const CubeCoord<float> c = cube_face_coord(Vec3<float>(x[i], y[i], z[i]));
      ASSERT_EQ(int(c.face), r.face);
      ASSERT_EQ(int(face[i]), r.face);
      EXPECT_NEAR(c.s, r.s, 1e-6);
      EXPECT_NEAR(c.t, r.t, 1e-6);
      EXPECT_EQ(c.s, s[i]);
      EXPECT_EQ(c.t, t[i]);
    }
  }
}

// (size 40: rows of 20 and 10 texels exercise the four-texel SIMD steps and the tail;
// the odd level 5 -> 2 is the area-weighted filter, tested in the sampler tests)
TEST(CubeMap, MipChainIsBoxOfFaces) {
  for (const int size : {8, 40}) {
    const CubeMap c = random_faces(size, 3);
    for (int f = 0; f < 6; ++f)
      for (int l = 1; l < c.levels() && c.size(l - 1) == 2 * c.size(l); ++l)
        for (int j = 0; j < c.size(l); ++j)
          for (int i = 0; i < c.size(l); ++i) {
            const uint32_t a = c.texel(f, l - 1, 2 * i, 2 * j), b = c.texel(f, l - 1, 2 * i + 1, 2 * j);
            const uint32_t d = c.texel(f, l - 1, 2 * i, 2 * j + 1), e = c.texel(f, l - 1, 2 * i + 1, 2 * j + 1);
            for (int k = 0; k < 4; ++k) {
              const uint32_t sum =
                  ((a >> 8 * k) & 255) + ((b >> 8 * k) & 255) + ((d >> 8 * k) & 255) + ((e >> 8 * k) & 255);
              ASSERT_EQ((c.texel(f, l, i, j) >> 8 * k) & 255, (sum + 2) / 4) << "size " << size << " level " << l;
            }
          }
  }
}

TEST(CubeMap, BordersCopyNeighbourTexels) {
  const CubeMap c = random_faces(8, 4);
  for (int l = 0; l < c.levels(); ++l) {
    const int n = c.size(l);
    for (int j = 0; j < n; ++j) {
      // px's left (s < 0 -> z > 1) is pz's right column, same row
      EXPECT_EQ(c.texel(kPX, l, -1, j), c.texel(kPZ, l, n - 1, j));
      // pz's left is nx's right column
      EXPECT_EQ(c.texel(kPZ, l, -1, j), c.texel(kNX, l, n - 1, j));
      // nz's right (s > 1 -> x < -1) is nx's left column
      EXPECT_EQ(c.texel(kNZ, l, n, j), c.texel(kNX, l, 0, j));
      // py's top row (t < 0 -> z < -1) is nz's top row reversed
      EXPECT_EQ(c.texel(kPY, l, j, -1), c.texel(kNZ, l, n - 1 - j, 0));
      // py's bottom row (z > 1) is pz's top row
      EXPECT_EQ(c.texel(kPY, l, j, n), c.texel(kPZ, l, j, 0));
      // ny's top row (t < 0 -> -z < -1 -> z > 1) is pz's bottom row
      EXPECT_EQ(c.texel(kNY, l, j, -1), c.texel(kPZ, l, j, n - 1));
    }
  }
}

TEST(CubeMap, SeamlessAcrossEveryFaceEdge) {
  // faces of constant, different colours: exactly on an edge, bilinear filtering from
  // either face must give the mean of the two faces (no seam), also on mip level 1.5
  const int n = 8;
  const CubeMap c = constant_faces(n);
  const float eps = 1e-5f;
  for (int f = 0; f < 6; ++f)
    for (int edge = 0; edge < 4; ++edge)
      for (float a : {0.2f, 0.5f, 0.77f}) {
        float s0, t0, s1, t1;  // just inside and just outside the edge
        switch (edge) {
          case 0:
            s0 = eps, t0 = a, s1 = -eps, t1 = a;
            break;
          case 1:
            s0 = 1 - eps, t0 = a, s1 = 1 + eps, t1 = a;
            break;
          case 2:
            s0 = a, t0 = eps, s1 = a, t1 = -eps;
            break;
          default:
            s0 = a, t0 = 1 - eps, s1 = a, t1 = 1 + eps;
            break;
        }
        const glm::vec3 in = cube_face_direction(f, s0, t0), out = cube_face_direction(f, s1, t1);
        const int g = ref_face(out.x, out.y, out.z).face;
        ASSERT_NE(g, f);
        const float mean = (40.f * f + 40.f * g) / 2.f / 255.f;
        // level 0 (away from the corners): the mean of the two faces
        const Rgba<float> ci = lookup(c, Filter::kBilinear, in), co = lookup(c, Filter::kBilinear, out);
        EXPECT_NEAR(ci.r, mean, 1e-3f) << "face " << f << " edge " << edge << " a " << a;
        EXPECT_NEAR(co.r, mean, 1e-3f) << "face " << f << " edge " << edge << " a " << a;
        // every level (coarse levels reach the corner texels): both sides agree
        for (float lod : {1.f, 1.5f, 2.f, 2.7f, 3.f}) {
          const Rgba<float> ti = lookup(c, Filter::kTrilinear, in, lod), to = lookup(c, Filter::kTrilinear, out, lod);
          EXPECT_NEAR(ti.r, to.r, 1e-3f) << "face " << f << " edge " << edge << " a " << a << " lod " << lod;
          EXPECT_NEAR(ti.g, to.g, 1e-3f);
        }
      }
}

TEST(CubeMap, SeamlessAtCorners) {
  // at a cube corner the three faces meet: the lookup is their mean from every side
  const CubeMap c = constant_faces(8);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) {
        const int fx = sx > 0 ? kPX : kNX, fy = sy > 0 ? kPY : kNY, fz = sz > 0 ? kPZ : kNZ;
        const float mean = 40.f * (fx + fy + fz) / 3.f / 255.f;
        const float e = 1e-5f;
        for (glm::vec3 d : {glm::vec3(sx, sy * (1 - e), sz * (1 - e)), glm::vec3(sx * (1 - e), sy, sz * (1 - e)),
                            glm::vec3(sx * (1 - e), sy * (1 - e), sz)})
          EXPECT_NEAR(lookup(c, Filter::kBilinear, d).r, mean, 3e-3f) << sx << sy << sz;
      }
}

TEST(CubeMap, NearestReadsTheTexelUnderTheDirection) {
  const CubeMap c = random_faces(8, 9);
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) {
        const glm::vec3 d = cube_face_direction(f, (i + 0.5f) / 8, (j + 0.5f) / 8);
        const Rgba<float> r = lookup(c, Filter::kNearest, d);
        const Rgba<float> b = lookup(c, Filter::kBilinear, d);
        EXPECT_EQ(r.g, float((c.texel(f, 0, i, j) >> 8) & 255) / 255.f);
        EXPECT_EQ(b.g, r.g);  // bilinear at a texel centre is the texel
      }
}

TEST(CubeMap, LambdaFromDirectionDerivatives) {
  const int n = 64;
  for (float k : {1.f, 2.f, 8.f}) {
    const float d = 2.f * k / n;  // a step of k texels on the face at the centre
    EXPECT_NEAR(cube_lambda(n, Vec3<float>(0, 0, 1), Vec3<float>(d, 0, 0), Vec3<float>(0, d, 0)), std::log2(k), 1e-5f);
    EXPECT_NEAR(cube_lambda(n, Vec3<float>(0, 0, -3), Vec3<float>(3 * d, 0, 0), Vec3<float>(0, 0, 0)), std::log2(k),
                1e-5f);
    EXPECT_NEAR(cube_lambda(n, Vec3<float>(-1, 0, 0), Vec3<float>(0, 0, 0), Vec3<float>(0, 0, d)), std::log2(k), 1e-5f);
  }
  // general case vs finite differences of (s, t)
  std::mt19937 rng(2);
  std::normal_distribution<float> g;
  for (int it = 0; it < 200; ++it) {
    const Vec3<float> p(g(rng), g(rng), g(rng)), dx(g(rng) * 0.01f, g(rng) * 0.01f, g(rng) * 0.01f),
        dy(g(rng) * 0.01f, g(rng) * 0.01f, g(rng) * 0.01f);
    const CubeCoord<double> c0 = cube_face_coord(Vec3<double>(p.x, p.y, p.z));
    const double h = 1e-4;
    const CubeCoord<double> cx = cube_face_coord(Vec3<double>(p.x + h * dx.x, p.y + h * dx.y, p.z + h * dx.z));
    const CubeCoord<double> cy = cube_face_coord(Vec3<double>(p.x + h * dy.x, p.y + h * dy.y, p.z + h * dy.z));
    if (cx.face != c0.face || cy.face != c0.face) continue;
    const double rx = std::hypot(cx.s - c0.s, cx.t - c0.t) / h, ry = std::hypot(cy.s - c0.s, cy.t - c0.t) / h;
    const double want = std::log2(n * std::max(rx, ry));
    EXPECT_NEAR(cube_lambda(n, p, dx, dy), want, 1e-3);
  }
}

TEST(CubeMap, ScalarAndSimdSamplesAgree) {
  const CubeMap c = random_faces(16, 5);
  std::mt19937 rng(8);
  std::normal_distribution<float> g;
  for (Filter fl : {Filter::kNearest, Filter::kBilinear, Filter::kTrilinear}) {
    Sampler smp;
    smp.filter = fl;
    for (int it = 0; it < 200; ++it) {
      alignas(64) float v[9][lanes::kLanes], out[lanes::kLanes];
      for (auto& row : v)
        for (float& x : row) x = g(rng);
      for (int i = 0; i < lanes::kLanes; ++i)
        for (int k = 3; k < 9; ++k) v[k][i] *= 0.05f;
      const auto L = [&](int k) { return vfloat::load_aligned(v[k]); };
      const Rgba<vfloat> cv = sample_cube<vfloat>(c, smp, {L(0), L(1), L(2)}, {L(3), L(4), L(5)}, {L(6), L(7), L(8)});
      cv.b.store_aligned(out);
      for (int i = 0; i < lanes::kLanes; ++i) {
        const Rgba<float> cs = sample_cube<float>(c, smp, {v[0][i], v[1][i], v[2][i]}, {v[3][i], v[4][i], v[5][i]},
                                                  {v[6][i], v[7][i], v[8][i]});
        EXPECT_NEAR(cs.b, out[i], 2e-5f);
      }
    }
  }
}

TEST(CubeMap, DegenerateDirectionsDoNotCrash) {
  const CubeMap c = random_faces(4, 1);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  Sampler smp;
  for (glm::vec3 d :
       {glm::vec3(0), glm::vec3(nan), glm::vec3(inf, 0, 0), glm::vec3(inf, inf, -inf), glm::vec3(1e30f, 1, 1)}) {
    const Rgba<float> r = sample_cube<float>(c, smp, {d.x, d.y, d.z}, {d.x, d.y, d.z}, {1, 1, 1});
    EXPECT_TRUE(r.a >= 0.f && r.a <= 1.f);
    const Rgba<vfloat> v =
        sample_cube<vfloat>(c, smp, {vfloat(d.x), vfloat(d.y), vfloat(d.z)}, {vfloat(d.x), vfloat(d.y), vfloat(d.z)},
                            {vfloat(1), vfloat(1), vfloat(1)});
    EXPECT_TRUE(xsimd::all(v.a >= vfloat(0.f)));
  }
}

TEST(CubeMap, SetFaceFlipRowsReversesRows) {
  CubeMap c(2, false);
  const uint32_t px[4] = {1, 2, 3, 4};
  c.set_face(kPY, px, 2, true);
  EXPECT_EQ(c.texel(kPY, 0, 0, 0), 3u);
  EXPECT_EQ(c.texel(kPY, 0, 1, 1), 2u);
}

TEST(CubeMap, DesertSkyIsDeterministicAndBrighterUp) {
  const CubeMap a = make_desert_sky_cube(32), b = make_desert_sky_cube(32);
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) ASSERT_EQ(a.texel(f, 0, i, j), b.texel(f, 0, i, j));
  // zenith is blue-dominant, nadir sandy (red > blue)
  const Rgba<float> up = lookup(a, Filter::kBilinear, {0, 1, 0}), down = lookup(a, Filter::kBilinear, {0, -1, 0});
  EXPECT_GT(up.b, up.r);
  EXPECT_GT(down.r, down.b);
  // the sun is the brightest spot
  const glm::vec3 sun(kDesertSunDirection[0], kDesertSunDirection[1], kDesertSunDirection[2]);
  EXPECT_GT(lookup(a, Filter::kNearest, sun).g, 0.9f);
}

// ---- per-face lookups (the sky box's fast path) --------------------------------

TEST(CubeMap, FaceSTInvertsFaceDirection) {
  for (int f = 0; f < 6; ++f)
    for (float s : {0.f, 0.1f, 0.5f, 0.93f, 1.f})
      for (float t : {0.f, 0.37f, 0.5f, 1.f}) {
        const glm::vec3 d = cube_face_direction(f, s, t);
        for (float scale : {1.f, 500.f, 1e-3f}) {
          const glm::vec2 st = cube_face_st(f, d * scale);
          EXPECT_NEAR(st.x, s, 1e-6f) << "face " << f;
          EXPECT_NEAR(st.y, t, 1e-6f) << "face " << f;
        }
        // and on its own face it is the GL table's (s, t)
        const RefCoord r = ref_face(d.x, d.y, d.z);
        if (r.face == f) {
          EXPECT_NEAR(cube_face_st(f, d).x, r.s, 1e-6);
          EXPECT_NEAR(cube_face_st(f, d).y, r.t, 1e-6);
        }
      }
}

// sample_cube_face on a direction's own face, with the derivatives of (s, t), is
// sample_cube with the direction's derivatives (all filters, all LODs).
TEST(CubeMap, FaceLookupMatchesTheDirectionLookup) {
  const CubeMap sky = make_desert_sky_cube(128);
  std::mt19937 rng(77);
  std::normal_distribution<float> g(0.f, 1.f);
  std::uniform_real_distribution<float> scale(0.f, 6.f);
  float worst = 0.f;
  for (Filter filter : {Filter::kNearest, Filter::kBilinear, Filter::kTrilinear}) {
    Sampler smp;
    smp.filter = filter;
    for (int n = 0; n < 4000; ++n) {
      const glm::vec3 d(g(rng), g(rng), g(rng));
      const float k = std::exp2(scale(rng)) / 512.f;
      const glm::vec3 dx = k * glm::vec3(g(rng), g(rng), g(rng)), dy = k * glm::vec3(g(rng), g(rng), g(rng));
      const RefCoord r = ref_face(d.x, d.y, d.z);
      // (s, t) and their derivatives on that face, by central differences of the
      // projective map (exact to rounding for these small steps: checked loosely)
      const glm::vec2 st = cube_face_st(r.face, d);
      const float h = 1e-3f;
      const glm::vec2 sx = (cube_face_st(r.face, d + h * dx) - cube_face_st(r.face, d - h * dx)) / (2.f * h);
      const glm::vec2 sy = (cube_face_st(r.face, d + h * dy) - cube_face_st(r.face, d - h * dy)) / (2.f * h);
      const Rgba<float> a = sample_cube_face(sky, smp, r.face, st.x, st.y, sx.x, sx.y, sy.x, sy.y);
      const Rgba<float> b = sample_cube(sky, smp, Vec3<float>(d.x, d.y, d.z), Vec3<float>(dx.x, dx.y, dx.z),
                                        Vec3<float>(dy.x, dy.y, dy.z));
      worst = std::max({worst, std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b), std::abs(a.a - b.a)});
    }
  }
  // the finite differences move the LOD by ~1e-3 at most: a trilinear weight change
  // of that order times a texel difference
  EXPECT_LT(worst, 2e-3f);
}

// resample_cube_face is sample_cube_face per pixel at s = s0 + i ds, t = t0 + j dt with
// derivatives (ds, 0), (0, dt), rounded as a colour target rounds: the same bytes,
// for magnified, 1:1, slightly and strongly minified scales (one level, level pairs,
// the last level), offsets that run off the face (clamped to its border), a width
// that is not a whole number of packets, a LOD clamp and the fast log2.
TEST(CubeMap, ResampledFaceEqualsPerPixelLookups) {
  const CubeMap sky = make_desert_sky_cube(128);
  const auto unorm8 = [](float c) { return uint32_t(std::fma(std::clamp(c, 0.f, 1.f), 255.f, 0.5f)); };
  struct Case {
    Filter filter;
    float scale, s0, t0, max_lod;
    bool fast_log2;
  };
  const Case cases[] = {
      {Filter::kTrilinear, 0.37f, 0.2f, 0.3f, 1000.f, false},   {Filter::kTrilinear, 1.f, 0.f, 0.f, 1000.f, false},
      {Filter::kTrilinear, 1.07f, -0.05f, 0.1f, 1000.f, false}, {Filter::kTrilinear, 2.3f, 0.1f, -0.2f, 1000.f, true},
      {Filter::kTrilinear, 7.f, 0.f, 0.f, 1000.f, false},       {Filter::kTrilinear, 3.1f, 0.3f, 0.3f, 1.f, false},
      {Filter::kTrilinear, 400.f, 0.f, 0.f, 1000.f, false},     {Filter::kBilinear, 1.7f, 0.6f, 0.9f, 1000.f, false}};
  constexpr int W = 37, H = 23;
  int compared = 0;
  for (const Case& c : cases)
    for (int face = 0; face < 6; ++face) {
      Sampler smp;
      smp.filter = c.filter;
      smp.max_lod = c.max_lod;
      smp.fast_log2 = c.fast_log2;
      const float ds = c.scale / 128.f, dt = -0.9f * ds;  // t running backwards, another scale
      std::vector<uint32_t> out(size_t(W + 3) * H, 0xDEADBEEFu);
      resample_cube_face(sky, smp, face, c.s0, ds, c.t0 + 0.5f, dt, out.data(), W, H, W + 3);
      for (int j = 0; j < H; ++j) {
        for (int i0 = 0; i0 < W; i0 += lanes::kLanes) {
          alignas(64) float s[lanes::kLanes], t[lanes::kLanes];
          for (int l = 0; l < lanes::kLanes; ++l)
            s[l] = std::fma(float(i0 + l), ds, c.s0), t[l] = std::fma(float(j), dt, c.t0 + 0.5f);
          const auto ref = sample_cube_face(sky, smp, face, vfloat::load_aligned(s), vfloat::load_aligned(t),
                                            vfloat(ds), vfloat(0.f), vfloat(0.f), vfloat(dt));
          alignas(64) float r[lanes::kLanes], g[lanes::kLanes], b[lanes::kLanes], a[lanes::kLanes];
          ref.r.store_aligned(r), ref.g.store_aligned(g), ref.b.store_aligned(b), ref.a.store_aligned(a);
          for (int l = 0; l < lanes::kLanes && i0 + l < W; ++l) {
            const uint32_t want = unorm8(r[l]) | unorm8(g[l]) << 8 | unorm8(b[l]) << 16 | unorm8(a[l]) << 24;
            ASSERT_EQ(out[size_t(j) * (W + 3) + size_t(i0 + l)], want)
                << "face " << face << " scale " << c.scale << " pixel " << i0 + l << ", " << j;
            ++compared;
          }
        }
        for (int i = W; i < W + 3; ++i) ASSERT_EQ(out[size_t(j) * (W + 3) + size_t(i)], 0xDEADBEEFu) << "past the row";
      }
    }
  EXPECT_EQ(compared, int(std::size(cases)) * 6 * W * H);
  // opaque: the same colours, alpha 255 (texels with random alpha)
  {
    std::mt19937 rng(5);
    std::vector<uint32_t> texels(16 * 16);
    for (auto& t : texels) t = uint32_t(rng());
    const std::array<const uint32_t*, 6> faces = {texels.data(), texels.data(), texels.data(),
                                                  texels.data(), texels.data(), texels.data()};
    const CubeMap noisy = CubeMap::from_faces(faces, 16);
    Sampler smp;
    std::vector<uint32_t> a(size_t(W) * H), b(size_t(W) * H);
    resample_cube_face(noisy, smp, 2, 0.1f, 1.3f / 16.f / W, 0.2f, 0.7f / H, a.data(), W, H, W);
    resample_cube_face(noisy, smp, 2, 0.1f, 1.3f / 16.f / W, 0.2f, 0.7f / H, b.data(), W, H, W, true);
    int translucent = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i] & 0xFFFFFFu, b[i] & 0xFFFFFFu);
      ASSERT_EQ(b[i] >> 24, 0xFFu);
      translucent += (a[i] >> 24) != 0xFFu;
    }
    EXPECT_GT(translucent, W * H / 2);
  }
  Sampler nearest;
  nearest.filter = Filter::kNearest;
  std::vector<uint32_t> out(64);
  EXPECT_THROW(resample_cube_face(sky, nearest, 0, 0.f, 0.1f, 0.f, 0.1f, out.data(), 8, 8, 8), std::invalid_argument);
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity()}) {
    EXPECT_THROW(resample_cube_face(sky, Sampler{}, 0, bad, 0.1f, 0.f, 0.1f, out.data(), 8, 8, 8),
                 std::invalid_argument);
    EXPECT_THROW(resample_cube_face(sky, Sampler{}, 0, 0.f, 0.1f, 0.f, bad, out.data(), 8, 8, 8),
                 std::invalid_argument);
  }
}

// lanes::window_pairs (row loads and permutes) returns exactly what gather_pair does,
// whenever it accepts a packet, and accepts every packet of small span.
TEST(CubeMap, WindowPairsEqualGatheredPairs) {
  using I = lanes::IntOf<vfloat>;
  if constexpr (lanes::kLanes == 8) {
    const CubeMap sky = make_desert_sky_cube(64);
    const int stride = sky.row_stride(0), n = sky.size(0);
    const int32_t* p = sky.texels() + sky.offset_table()[5 * kMaxLevels];  // last face: the buffer's end
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> pos(0, n), off(0, 8);
    int accepted = 0;
    for (int k = 0; k < 20000; ++k) {
      alignas(32) int32_t x[8], y[8];
      const int bx = pos(rng), by = pos(rng), wx = off(rng), wy = off(rng) / 2;
      for (int l = 0; l < 8; ++l) {
        x[l] = std::min(n, bx + std::uniform_int_distribution<int>(0, wx)(rng));
        y[l] = std::min(n, by + std::uniform_int_distribution<int>(0, wy)(rng));
      }
      const I x0 = I::load_aligned(x), y0 = I::load_aligned(y);
      I w00(0), w10(0), w01(0), w11(0), g00, g10, g01, g11;  // w..: untouched when the window is refused
      const bool ok = lanes::window_pairs(p, stride, x0, y0, w00, w10, w01, w11);
      const int span_x = *std::max_element(x, x + 8) - *std::min_element(x, x + 8);
      const int span_y = *std::max_element(y, y + 8) - *std::min_element(y, y + 8);
      EXPECT_EQ(ok, span_x <= 6 && span_y <= 2);
      if (!ok) continue;
      ++accepted;
      const I base = y0 * I(stride) + x0;
      lanes::gather_pair(p, base, g00, g10);
      lanes::gather_pair(p, base + I(stride), g01, g11);
      EXPECT_TRUE(xsimd::all(w00 == g00 && w10 == g10 && w01 == g01 && w11 == g11)) << "packet " << k;
    }
    EXPECT_GT(accepted, 1000);
  }
}

// Face sizes whose texel count (six bordered faces with mips) exceeds the samplers'
// 32-bit offsets (16382..16384) are refused with a message, before any allocation,
// instead of an overflowed layout (std::bad_alloc or worse).
TEST(CubeMap, SizesBeyondThe32BitLayoutThrowInvalidArgument) {
  for (int size : {16382, 16383, 16384}) {
    try {
      CubeMap c(size);
      FAIL() << size << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("2^31"), std::string::npos) << e.what();
    }
  }
}
