// setup.h: triangle setup: viewport transform, snapping, culling, edge functions
// and the interpolation planes.
//
// Edge function of the directed edge a -> b at a sub-pixel point p:
//   E(p) = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x) = A p.x + B p.y + C,
// with the vertices ordered so that the interior is E > 0 for all three edges.
// At pixel centres p = (256 i + 128, 256 j + 128) this is 256 (A i + B j) + E(0, 0),
// so "E + bias >= 0" (bias = 0 on top-left edges, -1 elsewhere: the fill rule) is
// exactly the integer test  e(i, j) = A i + B j + c >= 0,  c = floor((E(0,0) + bias) / 256).
// e steps by A per pixel in x and by B in y.
//
// Interpolation: z (window depth) is stored as a plane  z(x, y) = z0 + zx (x - x0) +
// zy (y - y0)  around vertex 0 (x0, y0), computed from the snapped positions. 1/w
// and the varyings are interpolated from the exact edge functions instead
// (packet.h): E_k at a sample, divided by the doubled area, is the barycentric
// weight of the vertex opposite edge k, so the set-up triangle keeps, per edge k,
// E_k at the centre of pixel (0, 0) (exact, without the fill rule's bias) and that
// vertex's 1/w and varyings. A plane evaluated far from its origin loses the digits
// a sliver's steep gradient needs (issue 17: the interpolated 1/w of long slivers
// went to 0 and below); the edge functions are exact integers. The planes of 1/w
// and of varying/w are kept for their gradients, the derivatives of packet.h.
//
// Two interpolation paths, chosen once per triangle (TriSetup::exact, a compile-time
// variant of the rasterizer): the plane path evaluates those planes (q0 + qx dx +
// qy dy, cheaper; the bytes of before) and is taken where its error is proven within
// the bound; the exact path above everywhere else. The proof, u = 2^-24: the
// offsets dx, dy of a sample from vertex 0 are exact in float (multiples of 2^-8
// below 2^16 pixels: the image and the vertices below 2^15 pixels, else the exact
// path); a plane's coefficients, from d_k = q_k - q0 and the exact vertex offsets,
// err by at most 8u Sx in qx (Sx = (|d1 y20| + |d2 y10|) / |area|, likewise Sy:
// this is the term that grows with a sliver's condition), and its evaluation by 3u
// (|q0| + |qx| X + |qy| Y), X and Y the largest |dx|, |dy| over the bounding box.
// The 1/w of a covered sample is at least min_k 1/w_k (convex combination), so the
// plane path is taken when  u (3 (|q0| + |qx| X + |qy| Y) + 8 (Sx X + Sy Y)) <=
// 2^-20 min_k 1/w_k  for 1/w, and, for each finite varying, the same bound of its
// plane of v/w (plus u max_k |v_k / w_k| for rounding the vertex values) is <=
// 2^-19 min_k 1/w_k max_k |v_k|. Then |q - q*| <= 2^-20 q* and |v - v*| <= 2^-18
// max_k |v_k|; the exact path keeps the stronger  2^-18 sum_k l_k |v_k|  (packet.h).
#pragma once

#include <cmath>
#include <cstdint>

#include "raster/check.h"
#include "raster/fixed_point.h"

namespace raster {

enum class CullMode : uint8_t { kNone, kBack, kFront };

/// Coverage part of a set-up triangle.
struct EdgeSetup {
  int32_t A[3], B[3];
  int64_t c[3];
  /// E(128, 128) + bias: c of a sample moved by (ox, oy) sub-pixel steps from the
  /// pixel centres is (e00 + A ox + B oy) >> 8 (floor division by 256).
  int64_t e00[3];
  int32_t minx, miny, maxx, maxy;  // inclusive pixel bounding box, inside the image
};

/// A plane over window space.
struct Plane {
  float q0, qx, qy;
};

/// A triangle ready to rasterize, with N interpolated varyings.
template <int N>
struct TriSetup {
  EdgeSetup edge;
  float x0, y0;  // reference point of the depth plane (vertex 0, window pixels)
  Plane z;       // window depth
  // Vertex k is the one opposite edge k (edge.A[k], edge.B[k]); the edge functions
  // at a sample are its barycentric weights times `area`.
  int64_t e_centre[3];          // E_k at the centre of pixel (0, 0), exact, no bias
  float area;                   // E_0 + E_1 + E_2 (anywhere): the doubled area, in sub-pixels^2
  float inv_w[3];               // 1 / w of vertex k
  float var[N > 0 ? N : 1][3];  // varying i of vertex k
  bool exact;                   // interpolation path: exact edge functions, else planes
  Plane w;                      // 1 / w: its gradient (the derivatives)
  Plane v[N > 0 ? N : 1];       // varying / w: their gradients
};

/// The interpolation bound of the relative error of 1/w (packet.h): 2^-20.
inline constexpr double kInterpBoundW = 0x1p-20;

inline int64_t floor_div(int64_t a, int64_t b) {  // b > 0
  int64_t q = a / b;
  if ((a % b) != 0 && a < 0) --q;
  return q;
}

/// Window-space vertex: snapped position and the attributes to interpolate.
struct WindowVertex {
  int32_t X, Y;  // sub-pixel fixed point
  float z;       // window depth 0.5 * z/w + 0.5
  float inv_w;   // 1 / w
};

/// Maps a clipped clip-space vertex to the window (row 0 on top).
inline WindowVertex to_window(const float* v, int width, int height) {
  WindowVertex o;
  o.inv_w = 1.f / v[3];
  const float xn = v[0] * o.inv_w, yn = v[1] * o.inv_w, zn = v[2] * o.inv_w;
  const float xw = (xn + 1.f) * 0.5f * float(width);
  const float yw = (1.f - yn) * 0.5f * float(height);
  o.X = static_cast<int32_t>(std::lrint(xw * float(kSubPixel)));
  o.Y = static_cast<int32_t>(std::lrint(yw * float(kSubPixel)));
  o.z = 0.5f * zn + 0.5f;
  return o;
}

/// Sets up the triangle (p[0], p[1], p[2]) whose clip-space vertices (stride floats
/// each, varyings from index 4) lie inside the guard band. Returns false when it
/// is culled, degenerate, or covers no pixel centre.
/// conservative: the bounding box holds every pixel that a sample anywhere in the
/// pixel could find covered (TileContext::sample_x/y), not only the pixel centres:
/// one pixel wider at most, and a triangle between centres is kept.
template <int N>
bool setup_triangle(const float* const p[3], int width, int height, CullMode cull, TriSetup<N>& t,
                    bool conservative = false) {
  WindowVertex wv[3] = {to_window(p[0], width, height), to_window(p[1], width, height), to_window(p[2], width, height)};
  // Signed doubled area in the y-down window: counter-clockwise in NDC (front) is
  // clockwise here, i.e. negative.
  const int64_t area = (int64_t(wv[1].X) - wv[0].X) * (int64_t(wv[2].Y) - wv[0].Y) -
                       (int64_t(wv[2].X) - wv[0].X) * (int64_t(wv[1].Y) - wv[0].Y);
  if (area == 0) return false;
  const bool front = area < 0;
  if ((cull == CullMode::kBack && !front) || (cull == CullMode::kFront && front)) return false;
  int order[3] = {0, 1, 2};
  if (area < 0) std::swap(order[1], order[2]);  // make the interior E > 0

  // Bounding box of the pixel centres inside the triangle, clipped to the image.
  int32_t min_x = std::min({wv[0].X, wv[1].X, wv[2].X}), max_x = std::max({wv[0].X, wv[1].X, wv[2].X});
  int32_t min_y = std::min({wv[0].Y, wv[1].Y, wv[2].Y}), max_y = std::max({wv[0].Y, wv[1].Y, wv[2].Y});
  const int64_t half = kSubPixel / 2;
  EdgeSetup& e = t.edge;
  // (samples of pixel i lie in [256 i, 256 i + 255] when moved within the pixel)
  const int64_t lo = conservative ? kSubPixel - 1 : half, hi = conservative ? 0 : half;
  e.minx = static_cast<int32_t>(std::max<int64_t>(0, -floor_div(-(min_x - lo), kSubPixel)));
  e.miny = static_cast<int32_t>(std::max<int64_t>(0, -floor_div(-(min_y - lo), kSubPixel)));
  e.maxx = static_cast<int32_t>(std::min<int64_t>(width - 1, floor_div(max_x - hi, kSubPixel)));
  e.maxy = static_cast<int32_t>(std::min<int64_t>(height - 1, floor_div(max_y - hi, kSubPixel)));
  if (e.minx > e.maxx || e.miny > e.maxy) return false;

  // Edge functions with the top-left rule.
  for (int k = 0; k < 3; ++k) {
    const WindowVertex& a = wv[order[k]];
    const WindowVertex& b = wv[order[(k + 1) % 3]];
    // clipped to the guard band: |X|, |Y| <= 2^22 sub-pixels (fixed_point.h; twice
    // that checked, for the clipper's rounding), so |A|, |B| stay near 2^23
    RASTER_ASSERT(std::abs(int64_t(a.X)) <= 2 * int64_t(kGuardBand) * kSubPixel &&
                  std::abs(int64_t(a.Y)) <= 2 * int64_t(kGuardBand) * kSubPixel);
    const int32_t A = a.Y - b.Y;
    const int32_t B = b.X - a.X;
    const int64_t C = -(int64_t(A) * a.X + int64_t(B) * a.Y);
    const bool top_left = A > 0 || (A == 0 && B > 0);
    const int64_t e00 = int64_t(A) * half + int64_t(B) * half + C;
    e.A[k] = A;
    e.B[k] = B;
    e.e00[k] = e00 + (top_left ? 0 : -1);
    e.c[k] = floor_div(e.e00[k], kSubPixel);
    // the vertex opposite edge k, its attributes at slot k
    const int opp = order[(k + 2) % 3];
    t.e_centre[k] = e00;
    t.inv_w[k] = wv[opp].inv_w;
    for (int i = 0; i < N; ++i) t.var[i][k] = p[opp][4 + i];
  }
  RASTER_ASSERT(t.e_centre[0] + t.e_centre[1] + t.e_centre[2] == std::abs(area));
  t.area = float(std::abs(area));

  // Interpolation planes from the snapped positions (vertex order as given: the
  // planes do not depend on the winding).
  const float x0 = wv[0].X * (1.f / kSubPixel), y0 = wv[0].Y * (1.f / kSubPixel);
  const float x10 = wv[1].X * (1.f / kSubPixel) - x0, y10 = wv[1].Y * (1.f / kSubPixel) - y0;
  const float x20 = wv[2].X * (1.f / kSubPixel) - x0, y20 = wv[2].Y * (1.f / kSubPixel) - y0;
  // 1 / area in pixels^2 from the exact integer area (no cancellation on slivers).
  const float inv_area = float(double(kSubPixel) * double(kSubPixel) / double(area));
  auto plane = [&](float q0, float q1, float q2) {
    const float d1 = q1 - q0, d2 = q2 - q0;
    return Plane{q0, (d1 * y20 - d2 * y10) * inv_area, (d2 * x10 - d1 * x20) * inv_area};
  };
  t.x0 = x0;
  t.y0 = y0;
  t.z = plane(wv[0].z, wv[1].z, wv[2].z);
  t.w = plane(wv[0].inv_w, wv[1].inv_w, wv[2].inv_w);
  for (int i = 0; i < N; ++i)
    t.v[i] = plane(p[0][4 + i] * wv[0].inv_w, p[1][4 + i] * wv[1].inv_w, p[2][4 + i] * wv[2].inv_w);

  // The interpolation path (see the design paragraph): the plane path where its
  // error bound over the bounding box is within the stated bound, else the exact one.
  // X, Y: the largest offset of a sample in the box from the plane origin.
  const double X = std::max(std::abs(double(e.minx) - x0), std::abs(double(e.maxx) + 1 - x0));
  const double Y = std::max(std::abs(double(e.miny) - y0), std::abs(double(e.maxy) + 1 - y0));
  const double ia = std::abs(double(inv_area));
  // error bound of the plane (q0, q1, q2) as computed by `plane` and evaluated by
  // packet.h, against the exact plane through the same three values
  auto plane_error = [&](float q0, float q1, float q2, const Plane& pl) {
    const double d1 = std::abs(double(q1 - q0)), d2 = std::abs(double(q2 - q0));
    const double sx = (d1 * std::abs(y20) + d2 * std::abs(y10)) * ia;
    const double sy = (d2 * std::abs(x10) + d1 * std::abs(x20)) * ia;
    const double eval = std::abs(double(pl.q0)) + std::abs(double(pl.qx)) * X + std::abs(double(pl.qy)) * Y;
    return 0x1p-24 * (3 * eval + 8 * (sx * X + sy * Y));
  };
  const double q_min = std::min({double(wv[0].inv_w), double(wv[1].inv_w), double(wv[2].inv_w)});
  // the plane path's offsets are exact in float (see the design paragraph) below 2^15 pixels
  constexpr int32_t kExactFloat = int32_t(1) << 23;  // 2^15 pixels in sub-pixels
  bool exact = width > (1 << 15) || height > (1 << 15) || !(q_min >= 0x1p-100);
  for (const WindowVertex& v : wv) exact = exact || std::abs(v.X) >= kExactFloat || std::abs(v.Y) >= kExactFloat;
  exact = exact || !(plane_error(wv[0].inv_w, wv[1].inv_w, wv[2].inv_w, t.w) <= kInterpBoundW * q_min);
  for (int i = 0; i < N && !exact; ++i) {
    const float pv[3] = {p[0][4 + i] * wv[0].inv_w, p[1][4 + i] * wv[1].inv_w, p[2][4 + i] * wv[2].inv_w};
    const double v_max =
        std::max({std::abs(double(p[0][4 + i])), std::abs(double(p[1][4 + i])), std::abs(double(p[2][4 + i]))});
    const double p_max = std::max({std::abs(double(pv[0])), std::abs(double(pv[1])), std::abs(double(pv[2]))});
    // + the rounding of the vertex values v_k / w_k
    const double err = plane_error(pv[0], pv[1], pv[2], t.v[i]) + 0x1p-24 * p_max;
    // a varying whose plane overflows has no bound to keep, and must not change the
    // path of the others (their values stay those of the same triangle without it)
    if (!std::isfinite(err) || !std::isfinite(v_max)) continue;
    exact = !(err <= kInterpBoundW * 2 * q_min * v_max);
  }
  t.exact = exact;
  return true;
}

}  // namespace raster
