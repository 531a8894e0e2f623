// draw.h: a recorded draw call, replayed into each tile it touches.
//
// Frame::draw records the program, its state and its binned primitives in a
// DrawOf<P, ...>, whose kernels are compiled for that program. A tile replays each
// draw through the DrawRecord interface; there the options fixed for the frame or
// the draw (depth test and write, float colour, the reference path, adaptive
// refinement) pick one compile-time variant of the kernel (dispatch), so that no
// per-block or per-sample loop tests them.
#pragma once

#include <cstdint>
#include <type_traits>
#include <vector>

#include "raster/binning.h"
#include "raster/coverage.h"
#include "raster/deferred.h"
#include "raster/lines.h"
#include "raster/options.h"
#include "raster/reference.h"
#include "raster/setup.h"
#include "raster/tile.h"

namespace raster {
namespace detail {

/// A draw call's type-erased record: replayed into each tile it touches.
struct DrawRecord {
  virtual ~DrawRecord() = default;
  /// Rasterizes the draw's primitives binned to `tile`.
  virtual void raster_tile(const TileContext& tc, int tile) const = 0;
  /// Whether raster_tile() only records visibility (shading comes later).
  virtual bool deferrable() const = 0;
  /// Whether any primitive of the draw is binned to `tile`.
  virtual bool touches(int tile) const = 0;
  /// Shades the pixels the draw won in the tile's visibility buffer.
  virtual void shade_deferred(const TileContext& tc, const DeferredTile::Pending& p) const = 0;
};

/// Calls fn(std::bool_constant<b>...) with one compile-time constant per runtime
/// flag, in order: the variant is chosen once per draw and tile, never per fragment.
template <class Fn>
void dispatch(Fn&& fn) {
  fn();
}
template <class Fn, class... Flags>
void dispatch(Fn&& fn, bool first, Flags... rest) {
  if (first)
    dispatch([&](auto... b) { fn(std::true_type{}, b...); }, rest...);
  else
    dispatch([&](auto... b) { fn(std::false_type{}, b...); }, rest...);
}

template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef, bool kRefine>
struct TriangleKernel {
  static void run(const P& prog, const TriSetup<N>& t, const TileContext& tc) {
    // the interpolation path, chosen once per triangle (setup.h)
    if (t.exact)
      raster_triangle<P, N, kTest, kWrite, kFloat, kRef, false, kRefine, true>(prog, t, tc, 0);
    else
      raster_triangle<P, N, kTest, kWrite, kFloat, kRef, false, kRefine, false>(prog, t, tc, 0);
  }
};
template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef, bool kRefine>
struct LineKernel {
  static void run(const P& prog, const LineSetup<N>& l, const TileContext& tc) {
    raster_line<P, N, kTest, kWrite, kFloat, kRef, kRefine>(prog, l, tc);
  }
};

template <class P, template <class, int, bool, bool, bool, bool, bool> class Kernel, class Prim>
struct DrawOf final : DrawRecord {
  static constexpr int N = P::kVaryings;
  static constexpr bool kTriangles = std::is_same_v<Prim, TriSetup<N>>;
  P prog;
  DrawState state;
  bool float_target = false;
  bool reference = false;
  bool deferred = false;
  std::vector<float> verts;  // vertex-stage output, (4 + N) floats per vertex
  std::vector<Chunk<Prim>> chunks;

  bool deferrable() const override { return kTriangles && deferred; }
  bool touches(int tile) const override {
    for (const auto& ch : chunks)
      if (ch.bins.offsets[tile + 1] > ch.bins.offsets[tile]) return true;
    return false;
  }

  void raster_tile(const TileContext& tc, int tile) const override {
    const bool ref = reference && HasDoubleInstance<P>;
    const bool refine = tc.refine != nullptr;
    if constexpr (kTriangles) {
      if (deferred) {
        // Visibility pass: ids and attributes into the tile's deferred state.
        DeferredTile& ds = *tc.deferred;
        const int32_t first = ds.next_id, first_exact = ds.next_exact_id;
        const size_t base = ds.attrs.size(), exact_base = ds.exact_attrs.size();
        auto run = [&](auto test, auto write, auto rf) {
          constexpr bool kTest = decltype(test)::value, kWrite = decltype(write)::value, kRf = decltype(rf)::value;
          constexpr int K = P::kDerivatives;
          for (const auto& ch : chunks) {
            const uint32_t b = ch.bins.offsets[tile], e = ch.bins.offsets[tile + 1];
            for (uint32_t i = b; i < e; ++i) {
              const TriSetup<N>& t = ch.prims[ch.bins.items[i]];
              if (!tile_region(t.edge, tc).drawn(tc)) continue;  // before its attributes are stored
              // the interpolation path, chosen once per triangle (setup.h)
              if (t.exact) {
                const size_t at = ds.exact_attrs.size();
                ds.exact_attrs.resize(at + kAttrStride<N, K, true>);
                store_exact_attrs<N, K>(t, tc, ds.exact_attrs.data() + at);
                raster_triangle<P, N, kTest, kWrite, false, false, true, kRf, true>(prog, t, tc, ds.next_exact_id++);
              } else {
                const size_t at = ds.attrs.size();
                ds.attrs.resize(at + kAttrStride<N, K, false>);
                store_planes<N>(t, ds.attrs.data() + at);
                raster_triangle<P, N, kTest, kWrite, false, false, true, kRf, false>(prog, t, tc, ds.next_id++);
              }
            }
          }
        };
        dispatch(run, state.depth.test, state.depth.write, refine);
        RASTER_ASSERT(ds.next_id < DeferredTile::kExactIds);
        if (ds.next_id > first || ds.next_exact_id > first_exact)
          ds.pending.push_back({this, first, ds.next_id, base, first_exact, ds.next_exact_id, exact_base});
        return;
      }
    }
    auto run = [&](auto test, auto write, auto flt, auto rf, auto refn) {
      for (const auto& ch : chunks) {
        const uint32_t b = ch.bins.offsets[tile], e = ch.bins.offsets[tile + 1];
        for (uint32_t i = b; i < e; ++i)
          Kernel<P, N, decltype(test)::value, decltype(write)::value, decltype(flt)::value, decltype(rf)::value,
                 decltype(refn)::value>::run(prog, ch.prims[ch.bins.items[i]], tc);
      }
    };
    dispatch(run, state.depth.test, state.depth.write, float_target || tc.float_colour, ref, refine);
  }

  void shade_deferred(const TileContext& tc, const DeferredTile::Pending& p) const override {
    if constexpr (kTriangles) {
      const bool ref = reference && HasDoubleInstance<P>;
      auto run = [&](auto flt, auto rf, auto refn) {
        constexpr bool kFlt = decltype(flt)::value, kRf = decltype(rf)::value, kRefn = decltype(refn)::value;
        const DeferredTile& ds = *tc.deferred;
        // one pass per interpolation path; each shades only its own triangles' pixels
        if (p.end > p.first)
          raster::detail::shade_deferred<P, N, kFlt, kRf, kRefn, false>(prog, tc, ds.attrs.data() + p.attr_base,
                                                                        p.first, p.end);
        if (p.end_exact > p.first_exact)
          raster::detail::shade_deferred<P, N, kFlt, kRf, kRefn, true>(prog, tc, ds.exact_attrs.data() + p.exact_base,
                                                                       p.first_exact, p.end_exact);
      };
      dispatch(run, float_target || tc.float_colour, ref, tc.refine != nullptr);
    }
  }
};

}  // namespace detail
}  // namespace raster
