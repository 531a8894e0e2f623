// program.h: what the pipeline asks of a shader program (a vertex + fragment pair).
//
// The pipeline is a template over the program type and never includes a shader.
// A program P is a plain struct (its members are the uniforms) that provides:
//
//   using Vertex = ...;                    // element type of the draw's vertex array
//   static constexpr int kVaryings = N;    // floats passed from vertex to fragment,
//                                          // interpolated perspective-correctly
//   static constexpr int kDerivatives = K; // the first K varyings (K <= N) also get
//                                          // analytic screen-space derivatives
//   void vertex(const Vertex& in, float clip[4], float* varyings) const;
//   template <class F>
//   Colour fragment(const F* v, const F* dvdx, const F* dvdy) const;
//
// vertex() writes the clip-space position (x, y, z, w, OpenGL conventions) and the
// N varyings. fragment() is written once over the lane type F: the pipeline calls it
// with F = lanes::vfloat (a packet of fragments, see below) and tests call it with
// F = float. v[i] is varying i at the pixel centres; dvdx[i], dvdy[i] (i < K) are its
// exact derivatives per pixel in x (rightwards) and y (downwards, image rows),
// computed from the interpolation's plane equations, not by differences (so the
// scalar instance has them too). The returned Colour has members r, g, b, a of type F.
//
// Packet layout (raster/framebuffer.h, from the width lanes::kLanes): a packet is
// kLanes / 4 2x2 quads, quad q at (2*(q & 1), 2*(q >> 1)), and lane 4*q + 2*dy + dx
// is pixel (dx, dy) of quad q: 8 lanes cover 4x2 pixels (two quads side by side),
// 16 lanes 4x4 (two rows of two). F is lanes::vfloat, or float for tests. Lanes of pixels outside
// the primitive are shaded too ("helper" lanes, as on GPUs) and then discarded, so
// fragment() must not fault on any input (it may return garbage there).
//
// A program that differentiates values it computes itself (GLSL's dFdx/dFdy, e.g. the
// coordinates of a dependent texture lookup, lanes::quad_dfdx_coarse) declares
//   static constexpr bool kQuadDerivatives = true;
// Its packets then always hold whole 2x2 quads of one triangle: every lane of a quad
// is interpolated from the triangle that covers the quad's shaded pixel, the
// uncovered ones as helper lanes (deferred shading shades a quad of mixed triangles
// once per triangle, and its adaptive pass shades whole packets instead of packing
// pixels), as a GPU runs helper invocations. Lines have no quads (their lanes step
// along the line), so such a program is for triangles.
// Its fragment() takes a fourth argument, float derivative_scale (the frame's scale of
// dvdx, 1/n at n x n samples), to bring its one-pixel differences to the same unit.
//
// A program with side effects (e.g. one that records what its fragments read) must
// not count helper lanes. It declares
//   static constexpr bool kLiveMask = true;
// and provides instead
//   template <class F>
//   Colour fragment(const F* v, const F* dvdx, const F* dvdy, const lanes::Mask<F>& live) const;
// live is true in exactly the lanes whose pixels are covered and pass the depth test
// (bool for scalar instances), like GLSL's !gl_HelperInvocation.
#pragma once

#include <concepts>

namespace raster {

template <class P>
concept Program = requires {
  typename P::Vertex;
  { P::kVaryings } -> std::convertible_to<int>;
  { P::kDerivatives } -> std::convertible_to<int>;
}
&&(P::kDerivatives <= P::kVaryings) && (P::kVaryings >= 0);

/// P takes the mask of live (non-helper) lanes as a fourth fragment() argument.
template <class P>
concept WantsLiveMask = requires {
  requires P::kLiveMask;
};

/// P differentiates computed values over 2x2 quads: its packets hold whole quads of one triangle.
template <class P>
concept WantsQuadDerivatives = requires {
  requires P::kQuadDerivatives;
};

/// Calls prog.fragment<F>, with the live-lane mask if P wants it, or with the frame's
/// derivative scale if it takes quad derivatives (fragment(v, dvdx, dvdy, scale): its
/// quad differences span one pixel, scale makes them per sample spacing, as dvdx).
template <class P, class F, class M>
inline auto call_fragment(const P& prog, const F* v, const F* dvdx, const F* dvdy, const M& live,
                          float derivative_scale = 1.f) {
  static_assert(!(WantsLiveMask<P> && WantsQuadDerivatives<P>), "a program takes the live mask or the quad scale");
  if constexpr (WantsQuadDerivatives<P>)
    return prog.template fragment<F>(v, dvdx, dvdy, derivative_scale);
  else if constexpr (WantsLiveMask<P>)
    return prog.template fragment<F>(v, dvdx, dvdy, live);
  else
    return prog.template fragment<F>(v, dvdx, dvdy);
}

}  // namespace raster
