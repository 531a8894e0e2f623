// Image differences and LDR-FLIP (see compare.h).
#include "metrics/compare.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "lanes/lanes.h"
#include "textures/image_io.h"

namespace metrics {

namespace {

// ---------------------------------------------------------------------------
// Colour spaces. Linear sRGB primaries with the D65 white; the reference white
// of CIELab and YyCxCz is linear RGB (1, 1, 1), i.e. the row sums of the matrix.

using Mat3 = std::array<std::array<double, 3>, 3>;

// Linear sRGB -> XYZ as in the FLIP reference implementation (the exact ratios of
// the image-engineering.de sRGB/CIEXYZ technote): white (0.950428545, 1, 1.088900371).
// Lindbloom's 0.4124564, ... (white 0.95047, 1, 1.08883) moves FLIP by up to 1.3e-4.
constexpr Mat3 kRgbToXyz = {{{10135552.0 / 24577794.0, 8788810.0 / 24577794.0, 4435075.0 / 24577794.0},
                             {2613072.0 / 12288897.0, 8788810.0 / 12288897.0, 887015.0 / 12288897.0},
                             {1425312.0 / 73733382.0, 8788810.0 / 73733382.0, 70074185.0 / 73733382.0}}};

Mat3 inverse(const Mat3& m) {
  const double a = m[0][0], b = m[0][1], c = m[0][2];
  const double d = m[1][0], e = m[1][1], f = m[1][2];
  const double g = m[2][0], h = m[2][1], i = m[2][2];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  return {{{(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det},
           {(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det},
           {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det}}};
}

/// Float copies of the matrices and the white point, computed once.
struct ColourConstants {
  float to_xyz[3][3], to_rgb[3][3];
  float white[3], inv_white[3];
  ColourConstants() {
    const Mat3 inv = inverse(kRgbToXyz);
    for (int r = 0; r < 3; ++r) {
      white[r] = float(kRgbToXyz[r][0] + kRgbToXyz[r][1] + kRgbToXyz[r][2]);
      inv_white[r] = 1.0f / white[r];
      for (int c = 0; c < 3; ++c) {
        to_xyz[r][c] = float(kRgbToXyz[r][c]);
        to_rgb[r][c] = float(inv[r][c]);
      }
    }
  }
};

const ColourConstants& colour() {
  static const ColourConstants k;
  return k;
}

// Per-pixel maths written once over the lane type F (lanes/lanes.h): float (rows
// narrower than a packet) or vfloat, 8 pixels at a time whatever the build's packet
// width, so that the sums (and so every figure) do not depend on RASTER_LANES.
constexpr int kWidth = 8;
using vfloat = lanes::Float<kWidth>;
template <class F>
F clamp01(F v) {
  return lanes::min(lanes::max(v, F(0.0f)), F(1.0f));
}

template <class F>
struct V3 {
  F v[3];
};

template <class F>
V3<F> mul(const float m[3][3], const V3<F>& p) {
  V3<F> r;
  for (int i = 0; i < 3; ++i) r.v[i] = m[i][0] * p.v[0] + m[i][1] * p.v[1] + m[i][2] * p.v[2];
  return r;
}

template <class F>
F srgb_to_linear(F v) {
  v = clamp01(v);
  const F hi = lanes::pow((v + 0.055f) * (1.0f / 1.055f), F(2.4f));
  return lanes::select(v <= F(0.04045f), v * (1.0f / 12.92f), hi);
}

/// XYZ -> YyCxCz: y = 116 Y/Yn - 16, cx = 500 (X/Xn - Y/Yn), cz = 200 (Y/Yn - Z/Zn).
template <class F>
V3<F> xyz_to_ycxcz(const V3<F>& xyz) {
  const auto& k = colour();
  const F x = xyz.v[0] * k.inv_white[0], y = xyz.v[1] * k.inv_white[1], z = xyz.v[2] * k.inv_white[2];
  return {{116.0f * y - 16.0f, 500.0f * (x - y), 200.0f * (y - z)}};
}

template <class F>
V3<F> ycxcz_to_xyz(const V3<F>& c) {
  const auto& k = colour();
  const F y = (c.v[0] + 16.0f) * (1.0f / 116.0f);
  const F x = y + c.v[1] * (1.0f / 500.0f);
  const F z = y - c.v[2] * (1.0f / 200.0f);
  return {{x * k.white[0], y * k.white[1], z * k.white[2]}};
}

template <class F>
F lab_f(F t) {
  constexpr float kDelta = 6.0f / 29.0f;
  // cbrt of the clamped value so that the unused branch never sees a negative
  const F root = lanes::cbrt(lanes::max(t, F(0.0f)));
  return lanes::select(t > F(kDelta * kDelta * kDelta), root, t * (1.0f / (3.0f * kDelta * kDelta)) + 4.0f / 29.0f);
}

/// Linear RGB -> CIELab with Hunt's chroma adjustment (a and b scaled by L/100).
template <class F>
V3<F> linear_rgb_to_hunt_lab(const V3<F>& rgb) {
  const auto& k = colour();
  const V3<F> xyz = mul(k.to_xyz, rgb);
  const F fx = lab_f(F(xyz.v[0] * k.inv_white[0]));
  const F fy = lab_f(F(xyz.v[1] * k.inv_white[1]));
  const F fz = lab_f(F(xyz.v[2] * k.inv_white[2]));
  const F l = 116.0f * fy - 16.0f;
  return {{l, (0.01f * 500.0f) * l * (fx - fy), (0.01f * 200.0f) * l * (fy - fz)}};
}

/// HyAB distance: city-block in lightness, Euclidean in chroma.
template <class F>
F hyab(const V3<F>& p, const V3<F>& q) {
  const F da = p.v[1] - q.v[1], db = p.v[2] - q.v[2];
  return lanes::abs(p.v[0] - q.v[0]) + lanes::sqrt(da * da + db * db);
}

/// Runs body.template operator()<F>(x, skip) over a row: vfloat for packets,
/// float only for a row narrower than one packet. A ragged row ends with the
/// packet at w - n, whose first `skip` lanes were done already: the body must
/// write pure per-pixel results and leave those lanes out of sums. So every
/// pixel of a row runs the same code; a float tail differs from the packets in
/// the last bits (std::pow against xsimd::pow, other FMA contractions), and the
/// feature term's square root turns such a 1e-8 step into an error of 1e-4.
template <class Body>
void for_lanes(int w, Body&& body) {
  constexpr int n = kWidth;
  if (w < n) {
    for (int x = 0; x < w; ++x) body.template operator()<float>(x, 0);
    return;
  }
  int x = 0;
  for (; x + n <= w; x += n) body.template operator()<vfloat>(x, 0);
  if (x < w) body.template operator()<vfloat>(w - n, x - (w - n));
}

template <class F>
F get(const float* p) {
  if constexpr (std::is_same_v<F, float>)
    return *p;
  else
    return vfloat::load_unaligned(p);
}

template <class F>
void put(float* p, const F& v) {
  if constexpr (std::is_same_v<F, float>)
    *p = v;
  else
    v.store_unaligned(p);
}

/// Sum of the lanes from `skip` on.
template <class F>
float hsum(const F& v, int skip) {
  if constexpr (std::is_same_v<F, float>) {
    return v;
  } else {
    if (skip == 0) return xsimd::hadd(v);
    alignas(64) float lanes[kWidth];
    v.store_aligned(lanes);
    float s = 0.0f;
    for (int i = skip; i < kWidth; ++i) s += lanes[i];
    return s;
  }
}

// ---------------------------------------------------------------------------
// FLIP parameters (Andersson et al. 2020).

// Spatial contrast sensitivity per opponent channel, in the spatial domain:
// s(x) = a1 sqrt(pi/b1) exp(-pi^2 x^2 / b1) + a2 sqrt(pi/b2) exp(-pi^2 x^2 / b2), x in degrees.
struct CsfParams {
  double a1, b1, a2, b2;
};
constexpr CsfParams kCsfY = {1.0, 0.0047, 0.0, 1e-5};
constexpr CsfParams kCsfCx = {1.0, 0.0053, 0.0, 1e-5};
constexpr CsfParams kCsfCz = {34.1, 0.04, 13.5, 0.025};
constexpr double kCsfBMax = 0.04;

constexpr float kQc = 0.7f;                 // exponent on the HyAB distance
constexpr float kPc = 0.4f;                 // fraction of cmax where the remapping bends
constexpr float kPt = 0.95f;                // error value at the bend
constexpr double kFeatureWidthDeg = 0.082;  // w; the derivative filters have sigma = w/2 in degrees
constexpr float kQf = 0.5f;                 // exponent on the feature difference (a square root below)

/// A 1D kernel of odd length 2r+1, centre at index r. A zero-sum kernel is
/// applied as sum_t w[t] (p[t] - p[r]): exactly 0 on a constant signal, where the
/// float weights (summing to about 1e-8) would leave a residue that the feature
/// term's square root makes a 1e-4 error on uniform images.
struct Kernel {
  std::vector<float> w;
  bool zero_sum = false;
  int radius() const { return int(w.size() / 2); }
};

/// Drops symmetric tails whose weights are all below eps of the largest weight;
/// they change a float sum by less than its rounding.
void trim(Kernel& k, float eps) {
  float peak = 0.0f;
  for (float v : k.w) peak = std::max(peak, std::abs(v));
  int r = k.radius(), cut = 0;
  while (cut < r && std::abs(k.w[cut]) < eps * peak && std::abs(k.w[k.w.size() - 1 - cut]) < eps * peak) ++cut;
  k.w = std::vector<float>(k.w.begin() + cut, k.w.end() - cut);
}

/// The CSF of one channel as a weighted sum of separable Gaussians. The 2D
/// kernel over the square [-r, r]^2 is normalized to sum 1; each 1D Gaussian is
/// normalized to sum 1 and `weight` carries its share of the 2D sum.
struct CsfFilter {
  struct Term {
    Kernel g;
    float weight;
  };
  std::vector<Term> terms;
};

CsfFilter make_csf(const CsfParams& p, double ppd) {
  const int r = int(std::ceil(3.0 * std::sqrt(kCsfBMax / (2.0 * std::numbers::pi * std::numbers::pi)) * ppd));
  const double pi2 = std::numbers::pi * std::numbers::pi;
  CsfFilter f;
  double total = 0.0;
  std::vector<double> shares;
  for (auto [a, b] : {std::pair{p.a1, p.b1}, std::pair{p.a2, p.b2}}) {
    if (a == 0.0) continue;
    // exp(-pi^2 (x^2 + y^2) / b) = e(x) e(y) with e(x) = exp(-pi^2 x^2 / b).
    std::vector<double> e(2 * r + 1);
    double sum = 0.0;
    for (int i = -r; i <= r; ++i) {
      const double x = i / ppd;
      e[i + r] = std::exp(-pi2 * x * x / b);
      sum += e[i + r];
    }
    Kernel g;
    for (double v : e) g.w.push_back(float(v / sum));
    const double share = a * std::sqrt(std::numbers::pi / b) * sum * sum;  // sum of this term over the square
    total += share;
    shares.push_back(share);
    f.terms.push_back({std::move(g), 0.0f});
  }
  for (size_t i = 0; i < f.terms.size(); ++i) {
    f.terms[i].weight = float(shares[i] / total);
    trim(f.terms[i].g, 1e-8f);
  }
  return f;
}

/// Gaussian and its first and second derivatives for feature detection. The
/// Gaussian sums to 1; each derivative has its positive weights scaled to sum 1
/// and its negative weights to sum -1 (so the 2D kernels u(x) g(y) do too).
struct FeatureFilters {
  Kernel g, d1, d2;
};

FeatureFilters make_feature_filters(double ppd) {
  const double sigma = 0.5 * kFeatureWidthDeg * ppd;
  const int r = int(std::ceil(3.0 * sigma));
  std::vector<double> g(2 * r + 1), d1(2 * r + 1), d2(2 * r + 1);
  double gsum = 0.0;
  for (int i = -r; i <= r; ++i) {
    const double x = i, e = std::exp(-x * x / (2.0 * sigma * sigma));
    g[i + r] = e;
    d1[i + r] = -x * e;
    d2[i + r] = (x * x / (sigma * sigma) - 1.0) * e;
    gsum += e;
  }
  auto balance = [](const std::vector<double>& v) {
    double pos = 0.0, neg = 0.0;
    for (double x : v) (x > 0 ? pos : neg) += x;
    Kernel k;
    for (double x : v) k.w.push_back(float(x > 0 ? x / pos : (x < 0 ? x / -neg : 0.0)));
    k.zero_sum = true;
    return k;
  };
  FeatureFilters f;
  for (double v : g) f.g.w.push_back(float(v / gsum));
  f.d1 = balance(d1);
  f.d2 = balance(d2);
  return f;
}

// ---------------------------------------------------------------------------
// Band processing. The image is cut into bands of rows processed in parallel;
// each band converts and filters horizontally its rows plus a halo of R rows
// above and below (R = the largest kernel radius), filters vertically into its
// own rows, and computes the error there. Edges are clamped.
//
//        halo  ----------------  y0 - R
//        band  ================  y0
//              ================  y1 - 1
//        halo  ----------------  y1 + R - 1

constexpr int kBandRows = 96;

/// Which horizontally filtered plane reads which input plane with which kernel.
struct HPass {
  int src;  // 0..2 = y, cx, cz; 3 = Y/Yn for the features
  const Kernel* k;
};

/// The filters of one viewing condition, and the passes that apply them.
struct FlipFilters {
  CsfFilter csf[3];
  FeatureFilters ff;
  std::vector<HPass> hpass;
  int csf_first[3];  // hpass index of each channel's first CSF term
  int fg, fd1, fd2;  // hpass indices of the feature filters
  int radius = 0;    // largest kernel radius
  explicit FlipFilters(double ppd)
      : csf{make_csf(kCsfY, ppd), make_csf(kCsfCx, ppd), make_csf(kCsfCz, ppd)}, ff(make_feature_filters(ppd)) {
    for (int c = 0; c < 3; ++c) {
      csf_first[c] = int(hpass.size());
      for (const auto& t : csf[c].terms) hpass.push_back({c, &t.g});
    }
    fg = int(hpass.size());
    hpass.push_back({3, &ff.g});
    fd1 = fg + 1;
    hpass.push_back({3, &ff.d1});
    fd2 = fg + 2;
    hpass.push_back({3, &ff.d2});
    for (const HPass& p : hpass) radius = std::max(radius, p.k->radius());
  }
};

/// Per-thread buffers for one band (reused from band to band, left uninitialized:
/// every pass writes what it reads later).
struct BandBuffers {
  size_t span = 0;  // rows of band plus halo
  std::unique_ptr<float[]> in, hf, out, rows, padded;
  void reserve(int w, int nh, int radius) {
    if (span) return;
    span = size_t(kBandRows) + 2 * size_t(radius);
    in.reset(new float[4 * span * w]);
    hf.reset(new float[size_t(nh) * span * w]);
    out.reset(new float[2 * 5 * size_t(kBandRows) * w]);
    rows.reset(new float[7 * size_t(w)]);
    padded.reset(new float[size_t(w) + 2 * size_t(radius)]);
  }
};

/// dst[x] = sum_t k[t] src[clamp(x + t - r)] for one row (src[.] - src[x] in
/// place of src[.] for a zero-sum kernel); padded is scratch.
void hconv_row(const float* src, int w, const Kernel& k, float* dst, float* padded) {
  const int r = k.radius();
  for (int i = 0; i < r; ++i) padded[i] = src[0], padded[w + r + i] = src[w - 1];
  std::copy(src, src + w, padded + r);
  if (k.zero_sum) {
    std::fill(dst, dst + w, 0.0f);
    for (int t = 0; t < int(k.w.size()); ++t) {
      if (t == r) continue;  // its term is w[r] (src[x] - src[x]) = 0
      const float wt = k.w[t];
      const float* p = padded + t;
      for (int x = 0; x < w; ++x) dst[x] += wt * (p[x] - src[x]);
    }
    return;
  }
  const float w0 = k.w[0];
  for (int x = 0; x < w; ++x) dst[x] = w0 * padded[x];
  for (int t = 1; t < int(k.w.size()); ++t) {
    const float wt = k.w[t];
    const float* p = padded + t;
    for (int x = 0; x < w; ++x) dst[x] += wt * p[x];
  }
}

/// The five planes of one image over a band: Hunt Lab of the CSF-filtered image,
/// edge and point strength. Writes them to out (5 planes of band rows). rgb is
/// sRGB-encoded, or linear (HDR-FLIP's tone-mapped exposures) when `linear`.
void band_planes(const float* rgb, bool linear, int w, int h, int y0, int y1, const FlipFilters& f, BandBuffers& bb,
                 float* out) {
  const auto& k = colour();
  const int R = f.radius;
  const int ys = std::max(0, y0 - R), ye = std::min(h, y1 + R);
  const size_t span = bb.span;
  auto in_row = [&](int plane, int y) { return bb.in.get() + (plane * span + (y - ys)) * w; };
  auto hf_row = [&](int pass, int y) { return bb.hf.get() + (pass * span + (y - ys)) * w; };
  const int band = y1 - y0;
  auto out_row = [&](int plane, int y) { return out + (size_t(plane) * band + (y - y0)) * w; };

  // sRGB -> linear RGB (clamped) -> YyCxCz and Y/Yn, then the horizontal passes, for band and halo
  float* r = bb.rows.get();
  float* g = r + w;
  float* b = g + w;
  for (int y = ys; y < ye; ++y) {
    const float* p = rgb + size_t(y) * w * 3;
    for (int x = 0; x < w; ++x) r[x] = p[3 * x], g[x] = p[3 * x + 1], b[x] = p[3 * x + 2];
    float *oy = in_row(0, y), *ocx = in_row(1, y), *ocz = in_row(2, y), *olum = in_row(3, y);
    for_lanes(w, [&]<class F>(int x, int) {
      const auto decode = [&](const float* q) { return linear ? clamp01(get<F>(q)) : srgb_to_linear(get<F>(q)); };
      const V3<F> lin = {{decode(r + x), decode(g + x), decode(b + x)}};
      const V3<F> c = xyz_to_ycxcz(mul(k.to_xyz, lin));
      put(oy + x, c.v[0]);
      put(ocx + x, c.v[1]);
      put(ocz + x, c.v[2]);
      put(olum + x, F((c.v[0] + 16.0f) * (1.0f / 116.0f)));
    });
    for (size_t j = 0; j < f.hpass.size(); ++j)
      hconv_row(in_row(f.hpass[j].src, y), w, *f.hpass[j].k, hf_row(int(j), y), bb.padded.get());
  }

  // vertical passes row by row, then Lab, edge and point strength
  float* fc[3] = {bb.rows.get(), bb.rows.get() + w, bb.rows.get() + 2 * size_t(w)};
  float* ex = fc[2] + w;
  float* ey = ex + w;
  float* px = ey + w;
  float* py = px + w;
  auto vconv = [&](int pass, const Kernel& kern, float scale, bool accumulate, int y, float* dst) {
    const int kr = kern.radius();
    if (!accumulate) std::fill(dst, dst + w, 0.0f);
    const float* centre = hf_row(pass, y);
    for (int t = 0; t < int(kern.w.size()); ++t) {
      const float wt = scale * kern.w[t];
      const float* s = hf_row(pass, std::clamp(y + t - kr, 0, h - 1));
      if (!kern.zero_sum)
        for (int x = 0; x < w; ++x) dst[x] += wt * s[x];
      else if (t != kr)
        for (int x = 0; x < w; ++x) dst[x] += wt * (s[x] - centre[x]);
    }
  };
  for (int y = y0; y < y1; ++y) {
    for (int c = 0; c < 3; ++c) {
      const auto& terms = f.csf[c].terms;
      for (size_t t = 0; t < terms.size(); ++t)
        vconv(f.csf_first[c] + int(t), terms[t].g, terms[t].weight, t > 0, y, fc[c]);
    }
    vconv(f.fd1, f.ff.g, 1.0f, false, y, ex);
    vconv(f.fg, f.ff.d1, 1.0f, false, y, ey);
    vconv(f.fd2, f.ff.g, 1.0f, false, y, px);
    vconv(f.fg, f.ff.d2, 1.0f, false, y, py);
    float *l0 = out_row(0, y), *l1 = out_row(1, y), *l2 = out_row(2, y), *oe = out_row(3, y), *op = out_row(4, y);
    for_lanes(w, [&]<class F>(int x, int) {
      // back to linear RGB, clamped to the displayable range, then Hunt-adjusted Lab
      const V3<F> c = {{get<F>(fc[0] + x), get<F>(fc[1] + x), get<F>(fc[2] + x)}};
      V3<F> lin = mul(k.to_rgb, ycxcz_to_xyz(c));
      for (F& v : lin.v) v = clamp01(v);
      const V3<F> lab = linear_rgb_to_hunt_lab(lin);
      put(l0 + x, lab.v[0]);
      put(l1 + x, lab.v[1]);
      put(l2 + x, lab.v[2]);
      const F exv = get<F>(ex + x), eyv = get<F>(ey + x), pxv = get<F>(px + x), pyv = get<F>(py + x);
      put(oe + x, F(lanes::sqrt(exv * exv + eyv * eyv)));
      put(op + x, F(lanes::sqrt(pxv * pxv + pyv * pyv)));
    });
  }
}

/// The largest colour difference FLIP expects: between green and blue, raised to qc.
float flip_cmax() {
  const V3<float> g = linear_rgb_to_hunt_lab(V3<float>{{0.0f, 1.0f, 0.0f}});
  const V3<float> b = linear_rgb_to_hunt_lab(V3<float>{{0.0f, 0.0f, 1.0f}});
  return std::pow(hyab(g, b), kQc);
}

void check_buffers(const float* a, const float* b, int width, int height, const char* who) {
  if (!a || !b) throw std::invalid_argument(std::string(who) + ": null image buffer");
  if (width <= 0 || height <= 0)
    throw std::invalid_argument(std::string(who) + ": image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is not positive");
}

// ---------------------------------------------------------------------------
// Loading.

struct LoadedRgb {
  int width = 0, height = 0;
  bool exr = false;  // an OpenEXR file (HDR-FLIP's input)
  std::vector<float> rgb;
};

LoadedRgb load_rgb(const std::string& path) {
  OIIO::ImageBuf buf(path);
  bool read = false;
  {
    textures::QuietStderr quiet;  // not libpng's own lines: the error is reported below, in one line
    read = buf.read(0, 0, true, OIIO::TypeDesc::FLOAT);
  }
  if (!read) {
    std::string msg = buf.geterror();
    if (msg.empty()) msg = "unknown error";
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    throw std::runtime_error("cannot read image '" + path + "': " + msg);
  }
  const OIIO::ROI roi = buf.roi();
  const int nch = buf.nchannels();
  if (roi.width() <= 0 || roi.height() <= 0 || nch <= 0) throw std::runtime_error("image '" + path + "' is empty");
  LoadedRgb img;
  img.exr = std::string(buf.file_format_name()) == "openexr";
  img.width = roi.width();
  img.height = roi.height();
  img.rgb.resize(size_t(img.width) * img.height * 3);
  // RGB are channels 0-2; a grey image (with or without alpha) gives its channel 0 to all three
  const int take = nch >= 3 ? 3 : 1;
  std::vector<float> tmp(size_t(img.width) * img.height * take);
  OIIO::ROI sub = roi;
  sub.chbegin = 0;
  sub.chend = take;
  if (!buf.get_pixels(sub, OIIO::TypeDesc::FLOAT, tmp.data()))
    throw std::runtime_error("cannot read the pixels of image '" + path + "': " + buf.geterror());
  const size_t n = size_t(img.width) * img.height;
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) img.rgb[3 * i + c] = tmp[i * take + (take == 3 ? c : 0)];
  return img;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

double pixels_per_degree(double distance_m, double monitor_width_m, double monitor_width_px) {
  return distance_m * (monitor_width_px / monitor_width_m) * (std::numbers::pi / 180.0);
}

namespace {

void check_ppd(double ppd, const char* who) {
  if (!(ppd > 0.0) || !std::isfinite(ppd))
    throw std::invalid_argument(std::string(who) + ": pixels per degree must be finite and > 0, not " +
                                std::to_string(ppd));
}

/// LDR-FLIP of sRGB-encoded (or, with `linear`, linear) images; see flip_ldr.
double flip_core(const float* a, const float* b, bool linear, int width, int height, double ppd,
                 std::vector<float>* error_map, const char* who) {
  const FlipFilters filters(ppd);
  if (filters.radius > 4096)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(ppd) +
                                " pixels per degree is too many (filters wider than 4096 pixels)");
  const float cmax = flip_cmax();
  const float bend = kPc * cmax;
  const int w = width;
  if (error_map) error_map->resize(size_t(width) * height);

  std::vector<double> row_sums(height, 0.0);
  tbb::enumerable_thread_specific<BandBuffers> buffers;
  const int nbands = (height + kBandRows - 1) / kBandRows;
  tbb::parallel_for(tbb::blocked_range<int>(0, nbands, 1), [&](const tbb::blocked_range<int>& range) {
    BandBuffers& bb = buffers.local();
    bb.reserve(w, int(filters.hpass.size()), filters.radius);
    for (int band = range.begin(); band != range.end(); ++band) {
      const int y0 = band * kBandRows, y1 = std::min(height, y0 + kBandRows), n = y1 - y0;
      float* oa = bb.out.get();
      float* ob = oa + 5 * size_t(kBandRows) * w;
      band_planes(a, linear, w, height, y0, y1, filters, bb, oa);
      band_planes(b, linear, w, height, y0, y1, filters, bb, ob);
      auto plane = [&](float* o, int p, int y) { return o + (size_t(p) * n + (y - y0)) * w; };
      for (int y = y0; y < y1; ++y) {
        const float *la0 = plane(oa, 0, y), *la1 = plane(oa, 1, y), *la2 = plane(oa, 2, y);
        const float *lb0 = plane(ob, 0, y), *lb1 = plane(ob, 1, y), *lb2 = plane(ob, 2, y);
        const float *ea = plane(oa, 3, y), *eb = plane(ob, 3, y), *pa = plane(oa, 4, y), *pb = plane(ob, 4, y);
        float* map = error_map ? error_map->data() + size_t(y) * w : nullptr;
        double sum = 0.0;
        for_lanes(w, [&]<class F>(int x, int skip) {
          // colour error: HyAB^qc remapped so that pc * cmax maps to pt and cmax to 1
          const V3<F> la = {{get<F>(la0 + x), get<F>(la1 + x), get<F>(la2 + x)}};
          const V3<F> lb = {{get<F>(lb0 + x), get<F>(lb1 + x), get<F>(lb2 + x)}};
          const F dc = lanes::pow(hyab(la, lb), F(kQc));
          const F de = lanes::min(
              lanes::select(dc < F(bend), dc * (kPt / bend), kPt + (dc - bend) * ((1.0f - kPt) / (cmax - bend))),
              F(1.0f));

          // feature error: the larger difference of edge or point strength
          static_assert(kQf == 0.5f, "the feature exponent is applied as a square root");
          const F dedge = lanes::abs(get<F>(ea + x) - get<F>(eb + x));
          const F dpoint = lanes::abs(get<F>(pa + x) - get<F>(pb + x));
          const F df = lanes::sqrt(lanes::min(F(1.0f), lanes::max(dedge, dpoint) * float(1.0 / std::numbers::sqrt2)));

          // combined: d_e^(1 - d_f); exactly 0 where the colours agree
          const F e = lanes::select(de == F(0.0f), F(0.0f), lanes::pow(de, 1.0f - df));
          if (map) put(map + x, e);
          sum += hsum(e, skip);
        });
        row_sums[y] = sum;
      }
    }
  });
  double total = 0.0;
  for (double v : row_sums) total += v;
  return total / (double(width) * height);
}

// FLIP's ACES coefficients: (k0 x^2 + k1 x + k2) / (k3 x^2 + k4 x + k5), the 0.6
// pre-exposure of Narkowicz's fit folded in.
constexpr double kAces[6] = {0.6 * 0.6 * 2.51, 0.6 * 0.03, 0.0, 0.6 * 0.6 * 2.43, 0.6 * 0.59, 0.14};

/// An HDR input value as HDR-FLIP reads it: NaN and negatives 0, at most 65536.
double hdr_value(float v) { return v > 0.0f ? std::min(double(v), 65536.0) : 0.0; }

}  // namespace

double flip_ldr(const float* a, const float* b, int width, int height, double ppd, std::vector<float>* error_map) {
  check_buffers(a, b, width, height, "flip_ldr");
  check_ppd(ppd, "flip_ldr");
  return flip_core(a, b, false, width, height, ppd, error_map, "flip_ldr");
}

double aces_tone_map(double x) {
  if (!(x > 0.0)) return 0.0;
  if (x > 1e100) return 1.0;  // the limit k0 / k3 > 1, clamped (and no inf / inf)
  const double y = (x * (kAces[0] * x + kAces[1]) + kAces[2]) / (x * (kAces[3] * x + kAces[4]) + kAces[5]);
  return std::clamp(y, 0.0, 1.0);
}

ExposureRange hdr_exposure_range(const float* reference, int width, int height) {
  check_buffers(reference, reference, width, height, "hdr_exposure_range");
  const size_t n = size_t(width) * height;
  std::vector<double> lum(n);
  for (size_t i = 0; i < n; ++i)
    lum[i] = 0.2126 * hdr_value(reference[3 * i]) + 0.7152 * hdr_value(reference[3 * i + 1]) +
             0.0722 * hdr_value(reference[3 * i + 2]);
  const double y_max = *std::max_element(lum.begin(), lum.end());
  ExposureRange r;
  if (y_max == 0.0) return r;  // all black: exposure 0 only
  // the median (numpy's percentile 50: the mean of the middle two for an even count)
  std::nth_element(lum.begin(), lum.begin() + n / 2, lum.end());
  double median = lum[n / 2];
  if (n % 2 == 0) median = 0.5 * (median + *std::max_element(lum.begin(), lum.begin() + n / 2));
  if (median == 0.0) {
    median = y_max;
    for (double v : lum)
      if (v > 0.0) median = std::min(median, v);
  }
  // x85: the larger root of (k0 - t k3) x^2 + (k1 - t k4) x + (k2 - t k5) = 0, t = 0.85
  constexpr double t = 0.85;
  const double qa = kAces[0] - t * kAces[3], qb = kAces[1] - t * kAces[4], qc = kAces[2] - t * kAces[5];
  const double x85 = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  r.start = std::log2(x85 / y_max);
  r.stop = std::log2(x85 / median);
  r.count = r.start == r.stop ? 1 : std::max(2, int(std::ceil(r.stop - r.start)));
  return r;
}

double flip_hdr(const float* a, const float* b, int width, int height, const ExposureRange& range, double ppd,
                std::vector<float>* error_map) {
  check_buffers(a, b, width, height, "flip_hdr");
  check_ppd(ppd, "flip_hdr");
  if (range.count < 1 || !std::isfinite(range.start) || !std::isfinite(range.stop))
    throw std::invalid_argument("flip_hdr: the exposure range needs finite ends and at least one exposure, not " +
                                std::to_string(range.start) + ".." + std::to_string(range.stop) + " in " +
                                std::to_string(range.count));
  const size_t n = size_t(width) * height;
  std::vector<float> ta(3 * n), tb(3 * n), map(n, 0.0f), one;
  for (int i = 0; i < range.count; ++i) {
    const double scale = std::exp2(range.exposure(i));
    for (size_t k = 0; k < 3 * n; ++k) {
      ta[k] = float(aces_tone_map(scale * hdr_value(a[k])));
      tb[k] = float(aces_tone_map(scale * hdr_value(b[k])));
    }
    flip_core(ta.data(), tb.data(), true, width, height, ppd, &one, "flip_hdr");
    for (size_t k = 0; k < n; ++k) map[k] = std::max(map[k], one[k]);
  }
  double total = 0.0;
  for (float e : map) total += e;
  if (error_map) *error_map = std::move(map);
  return total / double(n);
}

std::vector<uint32_t> magma_rgba8(const std::vector<float>& errors, int width, int height) {
  if (width <= 0 || height <= 0 || errors.size() != size_t(width) * height)
    throw std::invalid_argument("magma_rgba8: " + std::to_string(errors.size()) + " errors for a " +
                                std::to_string(width) + "x" + std::to_string(height) + " image");
  // the reference tool's 256 levels: round(255 e), then the colour map at that level
  std::vector<float> levels(errors.size());
  for (size_t i = 0; i < errors.size(); ++i) {
    const float e = std::isnan(errors[i]) ? 0.0f : std::clamp(errors[i], 0.0f, 1.0f);
    levels[i] = std::round(e * 255.0f) / 255.0f;
  }
  const OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::FLOAT);
  const OIIO::ImageBuf src(spec, levels.data());
  const OIIO::ImageBuf rgb = OIIO::ImageBufAlgo::color_map(src, 0, "magma");
  if (rgb.has_error() || rgb.nchannels() != 3)
    throw std::runtime_error("magma_rgba8: colour map failed: " + rgb.geterror());
  std::vector<float> c(errors.size() * 3);
  rgb.get_pixels(rgb.roi(), OIIO::TypeDesc::FLOAT, c.data());
  std::vector<uint32_t> out(errors.size());
  // OpenImageIO's maps are linear light: encoded to sRGB, the map's published values
  const auto byte = [](float v) {
    const double l = std::clamp(double(v), 0.0, 1.0);
    const double e = l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
    return uint32_t(std::lround(e * 255.0));
  };
  for (size_t i = 0; i < out.size(); ++i)
    out[i] = byte(c[3 * i]) | byte(c[3 * i + 1]) << 8 | byte(c[3 * i + 2]) << 16 | 0xFF000000u;
  return out;
}

ImageDiff compare_images(const float* a, const float* b, int width, int height, const CompareOptions& options) {
  check_buffers(a, b, width, height, "compare_images");
  ImageDiff d;
  d.width = width;
  d.height = height;
  d.channels = 3;

  // mean, RMS, PSNR and maximum from OIIO on the stored values
  const OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
  const OIIO::ImageBuf ba(spec, const_cast<float*>(a));  // wrapped, only read
  const OIIO::ImageBuf bb(spec, const_cast<float*>(b));
  const auto cr = OIIO::ImageBufAlgo::compare(ba, bb, 1.0f, 1.0f);
  d.mean_abs = cr.meanerror;
  d.rms = cr.rms_error;
  d.max_abs = cr.maxerror;
  // infinite only for identical images: a NaN RMS (a NaN value) stays NaN
  d.psnr = cr.rms_error == 0.0 ? std::numeric_limits<double>::infinity() : 20.0 * std::log10(1.0 / cr.rms_error);

  // pixels whose largest channel difference exceeds 1/255 and 4/255 (a margin of
  // 1e-5 keeps 8-bit differences of exactly 1 or 4 levels inside); a NaN difference
  // is over both
  constexpr double kMargin = 1e-5;
  const size_t n = size_t(width) * height;
  bool nan = false;
  for (size_t i = 0; i < n; ++i) {
    double m = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double diff = std::abs(double(a[3 * i + c]) - double(b[3 * i + c]));
      m = std::isnan(diff) || std::isnan(m) ? std::numeric_limits<double>::quiet_NaN() : std::max(m, diff);
    }
    nan |= std::isnan(m);
    d.pixels_over_1 += !(m <= 1.0 / 255.0 + kMargin);
    d.pixels_over_4 += !(m <= 4.0 / 255.0 + kMargin);
  }
  if (nan) {
    // OpenImageIO's compare skips NaN values (an RMS of 0, an "infinite" PSNR): the
    // statistics of an image holding NaN are NaN (null in JSON), never identical's "inf"
    d.mean_abs = d.rms = d.psnr = d.max_abs = std::numeric_limits<double>::quiet_NaN();
  }
  d.frac_within_1 = 1.0 - double(d.pixels_over_1) / double(n);
  d.frac_within_4 = 1.0 - double(d.pixels_over_4) / double(n);

  d.flip_ppd = options.ppd == 0.0 ? pixels_per_degree(0.7, 0.7, 3840.0) : options.ppd;
  check_ppd(d.flip_ppd, "compare_images");
  d.flip_hdr = options.flip_mode == FlipMode::kHdr;
  // FLIP reads NaN as 0, as the reference tool does
  std::vector<float> clean_a, clean_b;
  if (nan) {
    const auto clean = [&](const float* p, std::vector<float>& out) {
      out.assign(p, p + 3 * n);
      for (float& v : out)
        if (std::isnan(v)) v = 0.0f;
      return out.data();
    };
    a = clean(a, clean_a);
    b = clean(b, clean_b);
  }
  if (d.flip_hdr) {
    const ExposureRange range = hdr_exposure_range(a, width, height);
    d.flip_start_exposure = range.start;
    d.flip_stop_exposure = range.stop;
    d.flip_exposures = range.count;
    d.flip_mean = flip_hdr(a, b, width, height, range, d.flip_ppd, options.error_map);
  } else {
    d.flip_mean = flip_ldr(a, b, width, height, d.flip_ppd, options.error_map);
  }
  return d;
}

ImageDiff compare_images(const std::string& a, const std::string& b, const CompareOptions& options) {
  const LoadedRgb ia = load_rgb(a);
  const LoadedRgb ib = load_rgb(b);
  if (ia.width != ib.width || ia.height != ib.height)
    throw std::runtime_error("image sizes differ: '" + a + "' is " + std::to_string(ia.width) + "x" +
                             std::to_string(ia.height) + ", '" + b + "' is " + std::to_string(ib.width) + "x" +
                             std::to_string(ib.height));
  CompareOptions o = options;
  if (o.flip_mode == FlipMode::kAuto) o.flip_mode = ia.exr && ib.exr ? FlipMode::kHdr : FlipMode::kLdr;
  return compare_images(ia.rgb.data(), ib.rgb.data(), ia.width, ia.height, o);
}

std::string to_json(const ImageDiff& d) {
  std::string s = "{";
  auto field = [&](const char* name, const std::string& value) {
    if (s.size() > 1) s += ",";
    s += "\"";
    s += name;
    s += "\":";
    s += value;
  };
  field("width", std::to_string(d.width));
  field("height", std::to_string(d.height));
  field("channels", std::to_string(d.channels));
  field("mean_abs", json_number(d.mean_abs));
  field("rms", json_number(d.rms));
  // identical images: an infinite PSNR, the string "inf" (JSON has no infinity);
  // null stays what it is in every field, a statistic that is NaN
  field("psnr", std::isinf(d.psnr) && d.psnr > 0 ? std::string("\"inf\"") : json_number(d.psnr));
  field("max_abs", json_number(d.max_abs));
  field("pixels_over_1", std::to_string(d.pixels_over_1));
  field("pixels_over_4", std::to_string(d.pixels_over_4));
  field("frac_within_1", json_number(d.frac_within_1));
  field("frac_within_4", json_number(d.frac_within_4));
  field("flip_mean", json_number(d.flip_mean));
  field("flip_mode", d.flip_hdr ? "\"hdr\"" : "\"ldr\"");
  field("flip_ppd", json_number(d.flip_ppd));
  if (d.flip_hdr)
    field("flip_exposures", "{\"start\":" + json_number(d.flip_start_exposure) +
                                ",\"stop\":" + json_number(d.flip_stop_exposure) +
                                ",\"count\":" + std::to_string(d.flip_exposures) + "}");
  return s + "}";
}

}  // namespace metrics
