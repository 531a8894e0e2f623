// pipeline.h: frames, draw calls and the scheduler.
//
// A Frame collects draw calls for one render target. Each draw runs at once, in
// parallel over fixed-size chunks of its input: the vertex stage (one call per
// vertex), then per triangle the non-finite check, clipping, setup and binning
// into the chunk's per-tile lists. Rendering then takes every tile of the frame
// (or of several frames together, e.g. the six faces of a cube map) as one task:
// the tile's buffers are cleared in cache, the draws are replayed in submission
// order, each from its chunks in order, and the tile is written to the target.
// Nothing depends on which thread runs what, so the output is bit-identical for
// any thread count.
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "raster/clip.h"
#include "raster/framebuffer.h"
#include "raster/program.h"
#include "raster/rasterize.h"
#include "raster/setup.h"
#include "raster/tsan.h"

namespace raster {

/// Fixed state of one draw call.
struct DrawState {
  CullMode cull = CullMode::kBack;
  DepthOps depth{};
  /// Lines: box-filtered across their width, two pixels per step blended by
  /// coverage (see raster_line), instead of GL's aliased 1-pixel lines.
  bool smooth_lines = false;
};

/// Sums carried across Frame::render_samples calls, for more samples than are recorded
/// at once: each call adds its samples to the sums of the earlier ones.
struct SampleSums {
  float* rgba = nullptr;  ///< width*height*4 float sums, interleaved (needed unless one call)
  bool add = false;       ///< start from rgba's sums (an earlier call's samples)
  bool resolve = true;    ///< the last call: write the average of `count` to the target
  int count = 0;          ///< samples over all calls (0: this call's)
  /// Adaptive supersampling: the pixels to sample, a mask of the target's size (its
  /// tile_any up to date). Only these pixels are rasterized, shaded and, at the
  /// resolve, written (colour planes only); every other pixel of the target keeps
  /// what it holds (the 1-sample image), and tiles without such a pixel are not
  /// rendered at all. Null: every pixel. With sums carried across calls, rgba holds
  /// meaningful sums at these pixels only.
  const PixelMask* refine = nullptr;
};

/// Counters of a frame's input (summed over draws).
struct FrameCounters {
  int64_t triangles = 0;     ///< triangles submitted
  int64_t non_finite = 0;    ///< dropped: a vertex with NaN or Inf in clip space
  int64_t clipped = 0;       ///< triangles that needed clipping
  int64_t rasterized = 0;    ///< set-up triangles after clipping and culling
  int64_t lines = 0;         ///< line segments submitted
};

/// Frame-wide quality settings.
struct FrameOptions {
  /// Shade through the programs' double-precision scalar instance (where they have
  /// one), one fragment at a time: the reference renderer's mode.
  bool reference = false;
  /// Scale of the derivatives handed to fragment(): 1 / sqrt(samples per pixel)
  /// when supersampling, so that texture filters match the sample spacing (and
  /// smooth lines their footprint; values outside (0, 1] are taken as 1 there).
  float derivative_scale = 1.f;
  /// Shade into the tiles' float colour planes even when the target has no
  /// rgba32f: what Frame::render_samples averages.
  bool float_colour = false;
  /// Deferred shading: rasterize every triangle of a tile first, recording the
  /// visible triangle per pixel, then shade each visible pixel once, in full packets.
  /// The image is byte-identical to forward shading (tested); deferred is faster
  /// where triangles are small (forward shades whole 4x2 packets per triangle),
  /// forward where they are large (no visibility pass). kAuto picks per draw from
  /// the mean bounding-box area of its triangles.
  enum class Shading : uint8_t { kAuto, kForward, kDeferred };
  Shading shading = Shading::kAuto;
  /// Triangles binned with conservative boxes (setup_triangle): the frame can then
  /// also be rendered at samples away from the pixel centres (Frame::render_offsets).
  /// The image at the centres is the same; the larger boxes can tip kAuto shading
  /// from forward to deferred (the same bytes) and count triangles between pixel
  /// centres as rasterized.
  bool sample_offsets = false;
  /// A background: tiles start from this RGBA8 image of the target's size (rows
  /// background_stride texels apart, 0: the width) instead of the clear colour (the
  /// clear depth still applies), and tiles no draw touches are copied from it. It may
  /// be the target's own colour buffer, filled beforehand (nothing is copied then; the
  /// strides must agree). Only for frames of 8-bit colour without sample offsets,
  /// rendered with render() or render_frames(); begin() refuses it otherwise.
  const uint32_t* background = nullptr;
  int background_stride = 0;
};

/// How one tile is sampled (Frame::shade_tile): which pixels, and where in them.
struct TileSample {
  const RefineTile* refine = nullptr;  ///< TileContext::refine (null: every pixel)
  int32_t x = 0, y = 0;             ///< TileContext::sample_x, sample_y
  float derivative_scale = 0.f;     ///< 0: the frame's (FrameOptions)
  bool float_colour = false;        ///< shade float colours too (TileContext::float_colour)
};

/// FrameOptions::Shading::kAuto defers a draw whose triangles' bounding boxes
/// average less than this many pixels.
inline constexpr int kAutoDeferredArea = 256;

/// Work unit size of the geometry stages; fixed so results do not depend on threads.
inline constexpr int kChunkSize = 512;

/// Runs the pipeline's parallel work on a fixed number of threads.
class Renderer {
 public:
  /// threads <= 0: all cores. More threads than cores are allowed (they are
  /// oversubscribed, e.g. to test determinism).
  explicit Renderer(int threads)
      : threads_(threads > 0 ? threads : tbb::info::default_concurrency()),
        limit_(tbb::global_control::max_allowed_parallelism, std::max<size_t>(threads_, tbb::info::default_concurrency())),
        arena_(threads_) {}
  int threads() const { return threads_; }
  tbb::task_arena& arena() { return arena_; }

 private:
  int threads_;
  tbb::global_control limit_;
  tbb::task_arena arena_;
};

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

/// Per-chunk bins: entries of tile t are items[offsets[t] .. offsets[t+1]).
struct Bins {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> items;
  void build(int num_tiles, std::span<const int32_t> boxes /* 4 per prim: tile x0,y0,x1,y1 */,
             int tiles_x) {
    offsets.assign(num_tiles + 1, 0);
    const size_t n = boxes.size() / 4;
    for (size_t i = 0; i < n; ++i)
      for (int ty = boxes[4 * i + 1]; ty <= boxes[4 * i + 3]; ++ty)
        for (int tx = boxes[4 * i]; tx <= boxes[4 * i + 2]; ++tx) ++offsets[ty * tiles_x + tx + 1];
    for (int t = 0; t < num_tiles; ++t) offsets[t + 1] += offsets[t];
    items.resize(offsets[num_tiles]);
    std::vector<uint32_t>& cursor = scratch_;
    cursor.assign(offsets.begin(), offsets.end() - 1);
    for (size_t i = 0; i < n; ++i)
      for (int ty = boxes[4 * i + 1]; ty <= boxes[4 * i + 3]; ++ty)
        for (int tx = boxes[4 * i]; tx <= boxes[4 * i + 2]; ++tx) items[cursor[ty * tiles_x + tx]++] = uint32_t(i);
  }

 private:
  std::vector<uint32_t> scratch_;
};

template <class Prim>
struct Chunk {
  std::vector<Prim> prims;
  std::vector<int32_t> boxes;
  Bins bins;
};

/// Calls fn(std::bool_constant<b>...) for four runtime flags: the compile-time
/// variant is chosen once per draw and tile, never per fragment.
template <class Fn>
void dispatch4(Fn&& fn, bool a, bool b, bool c, bool d) {
  auto l3 = [&](auto A, auto B, auto C) {
    if (d) fn(A, B, C, std::true_type{});
    else fn(A, B, C, std::false_type{});
  };
  auto l2 = [&](auto A, auto B) {
    if (c) l3(A, B, std::true_type{});
    else l3(A, B, std::false_type{});
  };
  auto l1 = [&](auto A) {
    if (b) l2(A, std::true_type{});
    else l2(A, std::false_type{});
  };
  if (a) l1(std::true_type{});
  else l1(std::false_type{});
}

template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef>
struct TriangleKernel {
  static void run(const P& prog, const TriSetup<N>& t, const TileContext& tc) {
    raster_triangle<P, N, kTest, kWrite, kFloat, kRef, false>(prog, t, tc, 0);
  }
};
template <class P, int N, bool kTest, bool kWrite, bool kFloat, bool kRef>
struct LineKernel {
  static void run(const P& prog, const LineSetup<N>& l, const TileContext& tc) {
    raster_line<P, N, kTest, kWrite, kFloat, kRef>(prog, l, tc);
  }
};

template <class P, template <class, int, bool, bool, bool, bool> class Kernel, class Prim>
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
    if constexpr (kTriangles) {
      if (deferred) {
        // Visibility pass: ids and attributes into the tile's deferred state.
        DeferredTile& ds = *tc.deferred;
        const int32_t first = ds.next_id;
        const size_t base = ds.attrs.size();
        auto run = [&](auto test, auto write, auto, auto) {
          for (const auto& ch : chunks) {
            const uint32_t b = ch.bins.offsets[tile], e = ch.bins.offsets[tile + 1];
            for (uint32_t i = b; i < e; ++i) {
              const TriSetup<N>& t = ch.prims[ch.bins.items[i]];
              if (!tile_region(t.edge, tc).drawn(tc)) continue;  // before its attributes are stored
              const size_t at = ds.attrs.size();
              ds.attrs.resize(at + kAttrStride<N>);
              store_attrs(t, ds.attrs.data() + at);
              raster_triangle<P, N, decltype(test)::value, decltype(write)::value, false, false, true>(prog, t, tc,
                                                                                                   ds.next_id++);
            }
          }
        };
        dispatch4(run, state.depth.test, state.depth.write, false, false);
        if (ds.next_id > first) ds.pending.push_back({this, first, ds.next_id, base});
        return;
      }
    }
    auto run = [&](auto test, auto write, auto flt, auto rf) {
      for (const auto& ch : chunks) {
        const uint32_t b = ch.bins.offsets[tile], e = ch.bins.offsets[tile + 1];
        for (uint32_t i = b; i < e; ++i)
          Kernel<P, N, decltype(test)::value, decltype(write)::value, decltype(flt)::value, decltype(rf)::value>::run(
              prog, ch.prims[ch.bins.items[i]], tc);
      }
    };
    dispatch4(run, state.depth.test, state.depth.write, float_target || tc.float_colour, ref);
  }

  void shade_deferred(const TileContext& tc, const DeferredTile::Pending& p) const override {
    if constexpr (kTriangles) {
      const bool ref = reference && HasDoubleInstance<P>;
      auto run = [&](auto, auto, auto flt, auto rf) {
        raster::detail::shade_deferred<P, N, decltype(flt)::value, decltype(rf)::value>(
            prog, tc, tc.deferred->attrs.data() + p.attr_base, p.first, p.end);
      };
      dispatch4(run, false, false, float_target || tc.float_colour, ref);
    }
  }
};

inline bool finite4(const float* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
}

}  // namespace detail

/// One frame into one render target.
class Frame {
 public:
  Frame() = default;

  /// Starts a new frame; keeps the memory of earlier frames for reuse.
  void begin(const RenderTarget& target, const ClearValues& clear, const FrameOptions& options = {}) {
    if (options.background && (!target.rgba8 || target.rgba32f || options.float_colour || options.sample_offsets))
      throw std::invalid_argument(
          "Frame::begin: a background needs an 8-bit colour target, no float colour and no sample offsets");
    if (options.background == target.rgba8 && options.background &&
        (options.background_stride > 0 ? options.background_stride : target.width) != target.rgba8_stride())
      throw std::invalid_argument("Frame::begin: the target's own colours as background with another row stride");
    target_ = target;
    clear_ = clear;
    options_ = options;
    tiles_x_ = (target.width + kTileSize - 1) / kTileSize;
    tiles_y_ = (target.height + kTileSize - 1) / kTileSize;
    used_ = 0;
    counters_ = {};
  }

  const RenderTarget& target() const { return target_; }
  int tiles() const { return tiles_x_ * tiles_y_; }
  const FrameCounters& counters() const { return counters_; }
  const FrameOptions& options() const { return options_; }

  /// Draws indexed triangles (three indices each). Indices past the vertex array
  /// drop their triangle (counted as non-finite input).
  template <Program P>
  void draw(Renderer& r, const P& prog, std::span<const typename P::Vertex> vertices,
            std::span<const uint32_t> indices, const DrawState& st = {}) {
    constexpr int N = P::kVaryings;
    constexpr int S = 4 + N;
    auto& d = start_draw<detail::DrawOf<P, detail::TriangleKernel, TriSetup<N>>>(r, prog, vertices, st);
    const size_t ntri = indices.size() / 3;
    const size_t nchunks = (ntri + kChunkSize - 1) / kChunkSize;
    d.chunks.resize(nchunks);
    const GuardBand gb(target_.width, target_.height);
    std::atomic<int64_t> non_finite{0}, clipped{0}, rasterized{0}, box_area{0};
    const int W = target_.width, H = target_.height;
    const size_t nverts = vertices.size();
    // per frame, for TSan: frames may record at once (e.g. cube faces)
    const void* const token = this;
    auto chunk_body = [&](size_t c) {
        auto& ch = d.chunks[c];
        ch.prims.clear();
        ch.boxes.clear();
        int64_t nf = 0, cl = 0;
        const size_t t0 = c * kChunkSize, t1 = std::min(ntri, t0 + kChunkSize);
        float poly[kMaxClipVertices * S];
        for (size_t t = t0; t < t1; ++t) {
          const uint32_t i0 = indices[3 * t], i1 = indices[3 * t + 1], i2 = indices[3 * t + 2];
          if (i0 >= nverts || i1 >= nverts || i2 >= nverts) {
            ++nf;
            continue;
          }
          const float* v[3] = {&d.verts[size_t(i0) * S], &d.verts[size_t(i1) * S], &d.verts[size_t(i2) * S]};
          if (!detail::finite4(v[0]) || !detail::finite4(v[1]) || !detail::finite4(v[2])) {
            ++nf;
            continue;
          }
          const uint32_t o0 = gb.outcode(v[0]), o1 = gb.outcode(v[1]), o2 = gb.outcode(v[2]);
          if (o0 & o1 & o2) continue;  // entirely outside one plane
          if ((o0 | o1 | o2) == 0) {
            emit_triangle<N>(v, W, H, st.cull, ch);
            continue;
          }
          ++cl;
          const int n = clip_polygon(v[0], v[1], v[2], S, o0 | o1 | o2, gb, poly);
          for (int k = 1; k + 1 < n; ++k) {
            const float* f[3] = {poly, poly + k * S, poly + (k + 1) * S};
            emit_triangle<N>(f, W, H, st.cull, ch);
          }
        }
        ch.bins.build(tiles(), ch.boxes, tiles_x_);
        non_finite += nf;
        clipped += cl;
        rasterized += int64_t(ch.prims.size());
        int64_t area = 0;
        for (const auto& t : ch.prims)
          area += int64_t(t.edge.maxx - t.edge.minx + 1) * int64_t(t.edge.maxy - t.edge.miny + 1);
        box_area += area;
    };
    detail::annotated_parallel(token, [&] {
      r.arena().execute(
          [&] { tbb::parallel_for(size_t(0), nchunks, detail::annotated_task(token, chunk_body)); });
    });
    counters_.triangles += int64_t(ntri);
    counters_.non_finite += non_finite;
    counters_.clipped += clipped;
    counters_.rasterized += rasterized;
    // Forward or deferred: see FrameOptions::shading. Triangles whose boxes average
    // under 16x16 pixels waste most lanes of forward packets.
    switch (options_.shading) {
      case FrameOptions::Shading::kForward: d.deferred = false; break;
      case FrameOptions::Shading::kDeferred: d.deferred = true; break;
      default: d.deferred = rasterized > 0 && box_area < int64_t(kAutoDeferredArea) * rasterized; break;
    }
  }

  /// Draws indexed line segments (two indices each), 1 pixel wide.
  template <Program P>
  void draw_lines(Renderer& r, const P& prog, std::span<const typename P::Vertex> vertices,
                  std::span<const uint32_t> indices, const DrawState& st = {}) {
    constexpr int N = P::kVaryings;
    constexpr int S = 4 + N;
    auto& d = start_draw<detail::DrawOf<P, detail::LineKernel, LineSetup<N>>>(r, prog, vertices, st);
    d.chunks.resize(1);
    auto& ch = d.chunks[0];
    ch.prims.clear();
    ch.boxes.clear();
    const GuardBand gb(target_.width, target_.height);
    const size_t nseg = indices.size() / 2;
    for (size_t s = 0; s < nseg; ++s) {
      const uint32_t i0 = indices[2 * s], i1 = indices[2 * s + 1];
      if (i0 >= vertices.size() || i1 >= vertices.size()) continue;
      float a[S], b[S];
      std::copy_n(&d.verts[size_t(i0) * S], S, a);
      std::copy_n(&d.verts[size_t(i1) * S], S, b);
      if (!detail::finite4(a) || !detail::finite4(b)) {
        ++counters_.non_finite;
        continue;
      }
      const uint32_t oa = gb.outcode(a), ob = gb.outcode(b);
      if (oa & ob) continue;
      if ((oa | ob) && !clip_segment(a, b, S, oa | ob, gb)) continue;
      LineSetup<N> l;
      l.smooth = st.smooth_lines;
      const WindowVertex wa = to_window(a, target_.width, target_.height);
      const WindowVertex wb = to_window(b, target_.width, target_.height);
      l.xa = wa.X * (1.f / kSubPixel);
      l.ya = wa.Y * (1.f / kSubPixel);
      l.xb = wb.X * (1.f / kSubPixel);
      l.yb = wb.Y * (1.f / kSubPixel);
      l.za = wa.z;
      l.zb = wb.z;
      l.wa = wa.inv_w;
      l.wb = wb.inv_w;
      for (int k = 0; k < N; ++k) {
        l.va[k] = a[4 + k] * wa.inv_w;
        l.vb[k] = b[4 + k] * wb.inv_w;
      }
      l.minx = std::max(0, int(std::floor(std::min(l.xa, l.xb))) - 1);
      l.maxx = std::min(target_.width - 1, int(std::floor(std::max(l.xa, l.xb))) + 1);
      l.miny = std::max(0, int(std::floor(std::min(l.ya, l.yb))) - 1);
      l.maxy = std::min(target_.height - 1, int(std::floor(std::max(l.ya, l.yb))) + 1);
      if (l.minx > l.maxx || l.miny > l.maxy) continue;
      ch.prims.push_back(l);
      push_box(ch.boxes, l.minx, l.miny, l.maxx, l.maxy);
    }
    ch.bins.build(tiles(), ch.boxes, tiles_x_);
    counters_.lines += int64_t(nseg);
  }

  /// Renders every tile of the frame into its target.
  void render(Renderer& r) {
    Frame* f[1] = {this};
    render_frames(r, f);
  }

  /// Renders the tiles of several frames as one parallel job.
  static void render_frames(Renderer& r, std::span<Frame* const> frames);

  /// Renders frames recorded on the same target as the samples of one image (the
  /// supersampling of scenes::render_quality): tile by tile, each sample's tile is
  /// rendered in turn and the float colours summed in cache in sample order, then
  /// the tile is written once into the first frame's target: rgba32f = sum / count,
  /// rgba8 from it, depth the first sample's. The frames must shade float colours
  /// (float_colour()); their other targets are not written. Throws
  /// std::invalid_argument when the frames' sizes differ, one shades 8-bit colours,
  /// sums carried across calls have no SampleSums::rgba, or a refine mask is not of
  /// the target's size.
  static void render_samples(Renderer& r, std::span<Frame* const> samples, const SampleSums& sums = {});

  /// Supersampling from this one recorded frame (FrameOptions::sample_offsets needed;
  /// the samples shade float colours whatever the frame's setting): as render_samples, with sample k of every pixel taken at
  /// offsets[k] (sub-pixel steps from the pixel centre, each in [-128, 127]) instead
  /// of from frame k, and the derivatives scaled by derivative_scale. Vertex work,
  /// clipping, setup and binning are done once for all samples. Throws
  /// std::invalid_argument for a frame without sample offsets, an offset out of range
  /// or a refine mask not of the target's size.
  void render_offsets(Renderer& r, std::span<const std::array<int32_t, 2>> offsets, float derivative_scale,
                      const SampleSums& sums = {}) const;

  /// Renders one tile (index tile) of this frame with the given buffers.
  void render_tile(int tile, TileBuffers& tb, DeferredTile& ds) const;
  /// Rasterizes and shades one tile into tb without writing it out; false (tb
  /// untouched) when no primitive touches the tile, which then holds the clear values
  /// (the background's pixels with FrameOptions::background).
  /// s: which pixels are drawn and where they are sampled (default: all, at the centres).
  bool shade_tile(int tile, TileBuffers& tb, DeferredTile& ds, const TileSample& s = {}) const;
  /// Whether a primitive of this frame touches the tile (by its binning box); a tile
  /// none touches is rendered as the clear values, every pixel alike (without a
  /// FrameOptions::background).
  bool touched(int tile) const {
    for (size_t i = 0; i < used_; ++i)
      if (draws_[i]->touches(tile)) return true;
    return false;
  }
  const ClearValues& clear_values() const { return clear_; }
  /// Whether the tiles shade float colours (an rgba32f target or FrameOptions::float_colour).
  bool float_colour() const { return target_.rgba32f != nullptr || options_.float_colour; }
  Rgba8Image background() const {
    return {options_.background, target_.width, target_.height,
            size_t(options_.background_stride > 0 ? options_.background_stride : target_.width)};
  }

 private:
  /// render_samples and render_offsets: the tiles of sample k from frames[k] at the
  /// pixel centres, or (offsets not empty) from frames[0] at offsets[k].
  static void sample_tiles(Renderer& r, std::span<const Frame* const> frames,
                           std::span<const std::array<int32_t, 2>> offsets, float derivative_scale,
                           const SampleSums& sums);

  template <class D>
  D& record() {
    if (used_ < draws_.size()) {
      if (auto* d = dynamic_cast<D*>(draws_[used_].get())) {
        ++used_;
        return *d;
      }
      draws_[used_] = std::make_unique<D>();
    } else {
      draws_.push_back(std::make_unique<D>());
    }
    return static_cast<D&>(*draws_[used_++]);
  }

  /// The draw record of the next draw, filled with the program and state, and
  /// the vertex stage run.
  template <class D, class P>
  D& start_draw(Renderer& r, const P& prog, std::span<const typename P::Vertex> vertices, const DrawState& st) {
    D& d = record<D>();
    d.prog = prog;
    d.state = st;
    d.float_target = float_colour();
    d.reference = options_.reference;
    run_vertex_stage(r, prog, vertices, d.verts);
    return d;
  }

  template <class P>
  void run_vertex_stage(Renderer& r, const P& prog, std::span<const typename P::Vertex> vertices,
                        std::vector<float>& out) {
    constexpr int S = 4 + P::kVaryings;
    out.resize(vertices.size() * S);
    // per frame, for TSan: frames may record at once (e.g. cube faces)
    const void* const token = this;
    auto body = [&](const tbb::blocked_range<size_t>& rg) {
      for (size_t i = rg.begin(); i < rg.end(); ++i) prog.vertex(vertices[i], &out[i * S], &out[i * S + 4]);
    };
    detail::annotated_parallel(token, [&] {
      r.arena().execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, vertices.size(), 2048), detail::annotated_task(token, body));
      });
    });
  }

  void push_box(std::vector<int32_t>& boxes, int minx, int miny, int maxx, int maxy) const {
    boxes.push_back(minx / kTileSize);
    boxes.push_back(miny / kTileSize);
    boxes.push_back(maxx / kTileSize);
    boxes.push_back(maxy / kTileSize);
  }

  template <int N>
  void emit_triangle(const float* const v[3], int W, int H, CullMode cull, detail::Chunk<TriSetup<N>>& ch) const {
    TriSetup<N> t;
    if (!setup_triangle<N>(v, W, H, cull, t, options_.sample_offsets)) return;
    ch.prims.push_back(t);
    push_box(ch.boxes, t.edge.minx, t.edge.miny, t.edge.maxx, t.edge.maxy);
  }

  RenderTarget target_{};
  ClearValues clear_{};
  FrameOptions options_{};
  int tiles_x_ = 0, tiles_y_ = 0;
  size_t used_ = 0;
  std::vector<std::unique_ptr<detail::DrawRecord>> draws_;
  FrameCounters counters_{};
};

}  // namespace raster
