// cubemap.h: cube maps (OpenGL convention), mip-mapped, sampled seamlessly.
//
// Faces, in this order: 0 px (+X), 1 nx (-X), 2 py (+Y), 3 ny (-Y), 4 pz (+Z), 5 nz (-Z).
// Face selection and face coordinates follow the GL spec (major axis ma, then
//   s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2):
//
//   face  major  sc   tc   ma        Tie rule (|x|, |y|, |z| equal on edges/corners):
//   px    +x     -z   -y   x         X wins over Y and Z, Y wins over Z:
//   nx    -x     +z   -y   x           |x| >= |y| && |x| >= |z|  -> X face
//   py    +y     +x   +z   y           else |y| >= |z|           -> Y face
//   ny    -y     +x   -z   y           else                      -> Z face
//   pz    +z     +x   -y   z         The sign picks p (>= 0, also -0) or n (< 0).
//   nz    -z     -x   -y   z
//
// Face images are not flipped: texel (i, j) of a face has its centre at
// s = (i + 0.5) / N, t = (j + 0.5) / N, and row j = 0 is the first row of the face file.
// Shown as files (row 0 on top, s to the right, t downwards), the faces form this net;
// folded with the pictures OUTSIDE, it is the cube seen from outside (edges that touch
// in the net touch on the cube; the remaining edges pair up as labelled):
//
//                 +--------+
//                 |   py   |                 s -->
//                 | (-z up)|               t |
//        +--------+--------+--------+--------+ v
//        |   nx   |   pz   |   px   |   nz   |
//        |        |        |        |        |   nx.left = nz.right
//        +--------+--------+--------+--------+   py.top  = nz.top (reversed)
//                 |   ny   |                     ny.bottom = nz.bottom (reversed)
//                 | (+z up)|                     py.left/right = nx.top/px.top,
//                 +--------+                     ny.left/right = nx.bottom/px.bottom
//
// A camera using GL's cube-face orientation (e.g. +X face: look +X, up -Y) that writes
// a top-row-first framebuffer produces rows in t-descending order: pass flip_rows = true
// to set_face() for such buffers (a bottom-row-first framebuffer, as GL's, needs none).
//
// Storage: one buffer of packed RGBA8 texels (pack_rgba8 layout). Each face level of
// size N is stored with a one-texel border, (N + 2) x (N + 2): the border holds copies
// of the nearest texels of the neighbouring faces (a corner holds the average of the
// three texels meeting at the cube corner), refreshed by build_mips()/fill_borders().
// Bilinear footprints never leave a bordered face, which makes filtering seamless
// across edges and corners at the cost of a plain 2D lookup.
//
// Mip chain: level l + 1 of size max(1, floor(N/2)), 2x2 box (area-weighted box for
// odd sizes) as Texture2D. Sampling: Nearest (level 0), Bilinear (level 0), Trilinear
// with lambda from the derivatives of the face coordinates (cube_lambda below).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "lanes/gather.h"
#include "lanes/lanes.h"
#include "textures/sampler.h"
#include "textures/texture2d.h"

namespace textures {

/// Face indices, in storage and file order.
enum CubeFace : int { kPX = 0, kNX = 1, kPY = 2, kNY = 3, kPZ = 4, kNZ = 5 };
/// File stems of the faces, in face order.
inline constexpr std::array<const char*, 6> kCubeFaceNames = {"px", "nx", "py", "ny", "pz", "nz"};

/// A cube map of square RGBA8 faces with bordered mip levels (see header comment).
class CubeMap {
 public:
  CubeMap() = default;
  /// Allocates a black cube map of faces size x size (1..kMaxTextureSize), with a full
  /// mip chain or only level 0.
  explicit CubeMap(int size, bool mipmaps = true);

  bool empty() const { return levels_ == 0; }
  int levels() const { return levels_; }
  int size(int level = 0) const { return size_[level]; }
  /// Row stride of a level in texels (size + 2, the border included).
  int row_stride(int level) const { return size_[level] + 2; }

  /// Texel (0, 0) of the interior of a face level; rows are row_stride(level) apart.
  uint32_t* face_texels(int face, int level) { return data_.data() + interior(face, level); }
  const uint32_t* face_texels(int face, int level) const { return data_.data() + interior(face, level); }
  /// Texel (i, j) of a face level; i, j in [-1, size] reach the border.
  uint32_t texel(int face, int level, int i, int j) const {
    return data_[size_t(interior(face, level) + j * row_stride(level) + i)];
  }

  /// Copies level 0 of one face from RGBA8 texels (row 0 = t = 0 unless flip_rows),
  /// rows `stride` texels apart. Call build_mips() after the six faces are set.
  void set_face(int face, const uint32_t* texels, size_t stride, bool flip_rows = false);
  /// Builds levels [first_level, last_level] (last_level < 0: to the last) from the level
  /// above, faces in parallel, and fills the borders of levels first_level-1..last_level.
  void build_mips(int first_level = 1, int last_level = -1);
  /// Refreshes the border texels of one level from the neighbouring faces.
  void fill_borders(int level);

  /// Builds a cube map from six RGBA8 faces (face order, tightly packed rows).
  static CubeMap from_faces(const std::array<const uint32_t*, 6>& faces, int size, bool flip_rows = false,
                            bool mipmaps = true);

  // ---- tables for the samplers ----
  const int32_t* texels() const { return reinterpret_cast<const int32_t*>(data_.data()); }
  const int32_t* size_table() const { return size_.data(); }
  /// Offset of texel (-1, -1) of face f, level l at [f * kMaxLevels + l].
  const int32_t* offset_table() const { return offset_.data(); }

 private:
  int32_t interior(int face, int level) const { return offset_[face * kMaxLevels + level] + row_stride(level) + 1; }

  int levels_ = 0;
  std::array<int32_t, kMaxLevels> size_{};
  std::array<int32_t, 6 * kMaxLevels> offset_{};
  std::vector<uint32_t> data_;
  /// Per level: border copies (destination, source) and corners (dst, a, b, c).
  std::vector<std::vector<std::array<int32_t, 2>>> edge_copies_;
  std::vector<std::vector<std::array<int32_t, 4>>> corner_averages_;
};

/// Loads six face images named px, nx, py, ny, pz, nz (any extension OIIO reads) from
/// a directory; rows are not flipped. Throws std::runtime_error for a missing face,
/// unreadable file, non-square or mismatched sizes.
CubeMap load_cube_map(const std::string& directory, bool mipmaps = true);
/// Writes the six level-`level` faces as <directory>/<name>.png (rows not flipped).
void save_cube_map(const CubeMap& cube, int level, const std::string& directory);

/// Direction (not normalized, major component +-1) of face coordinates (s, t).
glm::vec3 cube_face_direction(int face, float s, float t);
/// Face coordinates (s, t) of direction d on the given face, by that face's row of the
/// table: (sc / |ma| + 1) / 2 with sc, tc, ma of that face, whether or not it is d's
/// major-axis face (the inverse of cube_face_direction). d's component along the face
/// axis must not be 0.
glm::vec2 cube_face_st(int face, glm::vec3 d);

/// Face selection of a direction: face index (as F), s, t, and the selected sc, tc
/// and |ma| (unnormalized), per the table in the header comment.
template <class F>
struct CubeCoord {
  F face, s, t, sc, tc, ma;
};

/// Face and face coordinates of direction d (need not be normalized).
template <class F>
inline CubeCoord<F> cube_face_coord(const lanes::Vec3<F>& d) {
  using lanes::select;
  const F ax = lanes::abs(d.x), ay = lanes::abs(d.y), az = lanes::abs(d.z);
  const auto is_x = (ax >= ay) && (ax >= az);
  const auto is_y = !is_x && (ay >= az);
  const auto nx = d.x < F(0.f), ny = d.y < F(0.f), nz = d.z < F(0.f);
  CubeCoord<F> c;
  c.sc = select(is_x, select(nx, d.z, -d.z), select(is_y, d.x, select(nz, -d.x, d.x)));
  c.tc = select(is_y, select(ny, -d.z, d.z), -d.y);
  c.ma = select(is_x, ax, select(is_y, ay, az));
  c.face =
      select(is_x, select(nx, F(1.f), F(0.f)), select(is_y, select(ny, F(3.f), F(2.f)), select(nz, F(5.f), F(4.f))));
  const F inv = F(0.5f) / c.ma;
  c.s = lanes::fma(c.sc, inv, F(0.5f));
  c.t = lanes::fma(c.tc, inv, F(0.5f));
  return c;
}

/// rho^2 of a cube lookup: rho from the derivatives of (s, t) on the selected face,
/// derived from the direction derivatives dx, dy (d(dir)/dx, d(dir)/dy), times size.
template <class F>
inline F cube_rho2(int size, const lanes::Vec3<F>& d, const lanes::Vec3<F>& dx, const lanes::Vec3<F>& dy) {
  using lanes::select;
  const F ax = lanes::abs(d.x), ay = lanes::abs(d.y), az = lanes::abs(d.z);
  const auto is_x = (ax >= ay) && (ax >= az);
  const auto is_y = !is_x && (ay >= az);
  const auto nx = d.x < F(0.f), ny = d.y < F(0.f), nz = d.z < F(0.f);
  // the same linear maps as cube_face_coord, applied to a vector (sc, tc, signed ma)
  struct Stm {
    F sc, tc, ma;
  };
  const auto pick = [&](const lanes::Vec3<F>& v) {
    return Stm{select(is_x, select(nx, v.z, -v.z), select(is_y, v.x, select(nz, -v.x, v.x))),
               select(is_y, select(ny, -v.z, v.z), -v.y),
               select(is_x, select(nx, -v.x, v.x), select(is_y, select(ny, -v.y, v.y), select(nz, -v.z, v.z)))};
  };
  const Stm p = pick(d), px = pick(dx), py = pick(dy);
  // d(sc/ma) = (dsc * ma - sc * dma) / ma^2; s = (sc/ma + 1) / 2
  const F k = F(0.5f * float(size)) / (p.ma * p.ma);
  const F sx = (px.sc * p.ma - p.sc * px.ma) * k, tx = (px.tc * p.ma - p.tc * px.ma) * k;
  const F sy = (py.sc * p.ma - p.sc * py.ma) * k, ty = (py.tc * p.ma - p.tc * py.ma) * k;
  return lanes::max(sx * sx + tx * tx, sy * sy + ty * ty);
}

/// GL lambda = log2(rho) of a cube lookup (see cube_rho2).
template <class F>
inline F cube_lambda(int size, const lanes::Vec3<F>& d, const lanes::Vec3<F>& dx, const lanes::Vec3<F>& dy,
                     bool fast_log2 = false) {
  return F(0.5f) * lod_log2(cube_rho2(size, d, dx, dy), fast_log2);
}

namespace detail {

/// Bilinear lookup on a bordered face level, in byte units. `level` is per lane
/// (lanes::IntOf<F>: sizes and offsets gathered from the tables) or one int for the
/// whole packet (the level's size is then a constant).
template <class F, class Face, class Level>
[[gnu::always_inline]] inline Texel4<F> cube_bilinear_at(const CubeMap& c, const Face& face, F s, F t,
                                                         const Level& level) {
  using I = lanes::IntOf<F>;
  constexpr bool kUniformLevel = std::is_same_v<Level, int>;
  constexpr bool kUniformFace = std::is_same_v<Face, int>;
  I n;
  if constexpr (kUniformLevel)
    n = I(c.size(level));
  else
    n = lanes::gather(c.size_table(), level);
  const I stride = n + 2;
  const F nf = lanes::to_f<F>(n);
  // +0.5 = -0.5 to texel centres, +1 for the border
  const F x = lanes::fma(s, nf, F(0.5f)), y = lanes::fma(t, nf, F(0.5f));
  const F x0 = lanes::clamp_index(lanes::floor(x), nf), y0 = lanes::clamp_index(lanes::floor(y), nf);
  const F fx = lanes::clamp(x - x0, F(0.f), F(1.f)), fy = lanes::clamp(y - y0, F(0.f), F(1.f));
  const int32_t* p = c.texels();
  I q00, q10, q01, q11, origin;
  bool done = false;
  if constexpr (kUniformFace && kUniformLevel) {
    // one face and level: a coherent packet reads one window of rows (no gathers)
    const int32_t o = c.offset_table()[face * kMaxLevels + level];
    origin = I(o);
    done =
        lanes::window_pairs(p + o, c.row_stride(level), lanes::to_index(x0), lanes::to_index(y0), q00, q10, q01, q11);
  } else {
    origin = lanes::gather(c.offset_table(), I(face) * kMaxLevels + I(level));
  }
  // The bordered layout keeps x0 + 1 next to x0, so each row is one texel pair.
  if (!done) {
    const I base = origin + lanes::to_index(y0) * stride + lanes::to_index(x0);
    lanes::gather_pair(p, base, q00, q10);
    lanes::gather_pair(p, base + stride, q01, q11);
  }
  const auto unpack = [](const auto& q) {
    return Texel4<F>{lanes::byte_of<F, 0>(q), lanes::byte_of<F, 1>(q), lanes::byte_of<F, 2>(q),
                     lanes::byte_of<F, 3>(q)};
  };
  return lerp4(lerp4(unpack(q00), unpack(q10), fx), lerp4(unpack(q01), unpack(q11), fx), fy);
}

}  // namespace detail

namespace detail {

/// The filters on face coordinates: face per lane (lanes::IntOf<F>) or one for the
/// packet (int), (s, t) on that face, lod for Trilinear.
template <class F, class Face>
[[gnu::always_inline]] inline lanes::Rgba<F> sample_cube_at(const CubeMap& c, const Sampler& smp, const Face& face,
                                                            const CubeCoord<F>& cc, F lod) {
  using I = lanes::IntOf<F>;
  if (smp.filter == Filter::kNearest) {
    const int n = c.size(0);
    const F nf = F(float(n));
    const I i = lanes::to_index(lanes::clamp_index(lanes::floor(cc.s * nf), nf - F(1.f)));
    const I j = lanes::to_index(lanes::clamp_index(lanes::floor(cc.t * nf), nf - F(1.f)));
    I origin;
    if constexpr (std::is_same_v<Face, int>)
      origin = I(c.offset_table()[face * kMaxLevels]);
    else
      origin = lanes::gather(c.offset_table(), face * kMaxLevels);
    const I idx = origin + (j + 1) * (n + 2) + (i + 1);
    const auto q = lanes::gather(c.texels(), idx);
    const F k = F(255.f);
    return {lanes::byte_of<F, 0>(q) / k, lanes::byte_of<F, 1>(q) / k, lanes::byte_of<F, 2>(q) / k,
            lanes::byte_of<F, 3>(q) / k};
  }
  if (smp.filter == Filter::kBilinear) return to_rgba<Format::kRgba8, F>(cube_bilinear_at<F>(c, face, cc.s, cc.t, 0));
  const F max_l = F(std::min(float(c.levels() - 1), std::max(smp.max_lod, 0.f)));
  const F lam = lanes::clamp(lod, F(0.f), max_l);
  const F l0 = lanes::floor(lam);
  const F f = lam - l0;
  int lvl;
  if (uniform_level(l0, lvl)) {
    // common case: one level pair for the whole packet, no table gathers
    const Texel4<F> a = cube_bilinear_at<F>(c, face, cc.s, cc.t, lvl);
    if (lanes::none(f > F(0.f))) return to_rgba<Format::kRgba8, F>(a);
    const int lvl1 = std::min(lvl + 1, int(std::min(float(c.levels() - 1), std::max(smp.max_lod, 0.f))));
    const Texel4<F> b = cube_bilinear_at<F>(c, face, cc.s, cc.t, lvl1);
    return to_rgba<Format::kRgba8, F>(lerp4(a, b, f));
  }
  const Texel4<F> a = cube_bilinear_at<F>(c, face, cc.s, cc.t, lanes::to_index(l0));
  if (lanes::none(f > F(0.f))) return to_rgba<Format::kRgba8, F>(a);
  const Texel4<F> b = cube_bilinear_at<F>(c, face, cc.s, cc.t, lanes::to_index(lanes::min(l0 + F(1.f), max_l)));
  return to_rgba<Format::kRgba8, F>(lerp4(a, b, f));
}

}  // namespace detail

/// Cube lookup at an explicit level of detail (Trilinear only uses it).
template <class F>
inline lanes::Rgba<F> sample_cube_lod(const CubeMap& c, const Sampler& smp, const lanes::Vec3<F>& dir, F lod) {
  const CubeCoord<F> cc = cube_face_coord(dir);
  const lanes::IntOf<F> face = lanes::to_index(lanes::clamp_index(cc.face, F(5.f)));
  return detail::sample_cube_at(c, smp, face, cc, lod);
}

namespace detail {
/// The trilinear LOD 0.5 log2(rho^2), or 0 without the log2 when the whole packet is
/// magnified (rho <= 1: lambda <= 0 clamps to level 0 anyway).
template <class F>
inline F lod_of_rho2(F rho2, bool fast_log2) {
  if (lanes::all(rho2 <= F(1.f))) return F(0.f);
  return F(0.5f) * lod_log2(rho2, fast_log2);
}
}  // namespace detail

/// Cube lookup with the LOD from the direction's screen-space derivatives.
template <class F>
inline lanes::Rgba<F> sample_cube(const CubeMap& c, const Sampler& smp, const lanes::Vec3<F>& dir,
                                  const lanes::Vec3<F>& ddx, const lanes::Vec3<F>& ddy) {
  if (smp.filter != Filter::kTrilinear) return sample_cube_lod(c, smp, dir, F(0.f));
  return sample_cube_lod(c, smp, dir, detail::lod_of_rho2(cube_rho2(c.size(0), dir, ddx, ddy), smp.fast_log2));
}

/// Lookup on one given face at face coordinates (s, t), with their screen-space
/// derivatives (sx, tx) = d(s, t)/dx and (sy, ty) = d(s, t)/dy for the LOD: for a
/// direction whose major axis is that face, the same lookup as sample_cube (the LOD
/// of cube_rho2 is the 2D texture LOD of (s, t)), without face selection and with one
/// table offset for the packet. For geometry known to lie on one face's plane, such
/// as each face of a sky box, where (s, t) interpolate linearly.
template <class F>
inline lanes::Rgba<F> sample_cube_face(const CubeMap& c, const Sampler& smp, int face, F s, F t, F sx, F tx, F sy,
                                       F ty) {
  CubeCoord<F> cc{};
  cc.s = s, cc.t = t;
  face = std::clamp(face, 0, 5);
  if (smp.filter != Filter::kTrilinear) return detail::sample_cube_at(c, smp, face, cc, F(0.f));
  const F n2 = F(float(c.size(0)) * float(c.size(0)));
  const F rho2 = n2 * lanes::max(sx * sx + tx * tx, sy * sy + ty * ty);
  // magnified everywhere (lambda <= 0): level 0, no blend, as sample_cube_at gives
  if (lanes::all(rho2 <= F(1.f))) return to_rgba<Format::kRgba8, F>(detail::cube_bilinear_at<F>(c, face, s, t, 0));
  return detail::sample_cube_at(c, smp, face, cc, detail::lod_of_rho2(rho2, smp.fast_log2));
}

/// Axis-aligned affine resampling of one face into an RGBA8 image: texel (i, j) of
/// `out` (rows `stride` texels apart) is sample_cube_face(c, smp, face, s, t, ds, 0, 0,
/// dt) at s = s0 + i ds, t = t0 + j dt, stored with a colour target's rounding
/// (clamp to [0, 1], * 255 + 0.5, truncated); opaque: alpha 255 whatever the texels'
/// alpha (a shader returning alpha 1, as the sky box's). The derivatives are constant, so are the
/// level pair and blend: each source row is filtered along s once, then rows are
/// blended along t (the same operations in the same order as the per-lane lookup).
/// What a camera sees of a plane parallel to its image plane, such as the sky box face
/// a cube-map camera looks at. Bilinear and Trilinear; throws std::invalid_argument
/// for Nearest and for a coordinate or step that is not finite.
void resample_cube_face(const CubeMap& c, const Sampler& smp, int face, float s0, float ds, float t0, float dt,
                        uint32_t* out, int width, int height, size_t stride, bool opaque = false);

}  // namespace textures
