// reference.h: the reference path: fragments shaded through a program's
// double-precision scalar instance.
//
// A program may have, beside its lane instance, a fragment<double>() (exact powers,
// normalizations and per-sample filtering). The reference renderer
// (FrameOptions::reference) interpolates as the fast path does, then shades each
// covered lane alone through it: the same coverage and varyings, the shading
// arithmetic exact to double. Programs without one shade through their lane instance.
#pragma once

#include "lanes/lanes.h"
#include "raster/program.h"

namespace raster {

/// The reference instance of a program: fragment() over double, one lane at a time.
template <class P>
concept HasDoubleInstance = requires(const P& p, const double* v) {
  p.template fragment<double>(v, v, v);
}
|| requires(const P& p, const double* v) { p.template fragment<double>(v, v, v, true); };

namespace detail {
/// Shades the lanes of `cover` one at a time through fragment<double>.
template <class P, int N, int K, class Colour>
inline void shade_lanes_double(const P& prog, const lanes::vfloat* v, const lanes::vfloat* dvdx,
                               const lanes::vfloat* dvdy, lanes::vmask cover, Colour& out) {
  if constexpr (HasDoubleInstance<P>) {
    alignas(32) float lv[N > 0 ? N : 1][lanes::kLanes], ldx[K > 0 ? K : 1][lanes::kLanes],
        ldy[K > 0 ? K : 1][lanes::kLanes];
    alignas(32) float o[4][lanes::kLanes], m[lanes::kLanes];
    for (int i = 0; i < N; ++i) v[i].store_aligned(lv[i]);
    for (int i = 0; i < K; ++i) {
      dvdx[i].store_aligned(ldx[i]);
      dvdy[i].store_aligned(ldy[i]);
    }
    xsimd::select(cover, lanes::vfloat(1.f), lanes::vfloat(0.f)).store_aligned(m);
    for (int l = 0; l < lanes::kLanes; ++l) {
      o[0][l] = o[1][l] = o[2][l] = 0.f;
      o[3][l] = 1.f;
      if (m[l] == 0.f) continue;
      double dv[N > 0 ? N : 1], dx[K > 0 ? K : 1], dy[K > 0 ? K : 1];
      for (int i = 0; i < N; ++i) dv[i] = lv[i][l];
      for (int i = 0; i < K; ++i) dx[i] = ldx[i][l], dy[i] = ldy[i][l];
      const auto c = call_fragment(prog, dv, dx, dy, true);
      o[0][l] = float(c.r), o[1][l] = float(c.g), o[2][l] = float(c.b), o[3][l] = float(c.a);
    }
    out.r = lanes::vfloat::load_aligned(o[0]);
    out.g = lanes::vfloat::load_aligned(o[1]);
    out.b = lanes::vfloat::load_aligned(o[2]);
    out.a = lanes::vfloat::load_aligned(o[3]);
  }
}
}  // namespace detail

}  // namespace raster
