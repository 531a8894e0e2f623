// pipeline.h: frames, draw calls and the scheduler.
//
// A Frame collects draw calls for one render target. Each draw runs at once, in
// parallel over fixed-size chunks of its input: the vertex stage (one call per
// vertex), then the geometry stage per chunk (binning.h: the non-finite check,
// clipping, setup and binning into the chunk's per-tile lists). Rendering then
// takes every tile of the frame (or of several frames together, e.g. the six faces
// of a cube map) as one task: the tile's buffers are cleared in cache, the draws
// are replayed in submission order, each from its chunks in order (draw.h:
// coverage.h, forward.h, deferred.h, lines.h), and the tile is written to the
// target. Supersampling renders a tile once per sample and resolves the average in
// cache (src/supersample.cpp). Nothing depends on which thread runs what, so the
// output is bit-identical for any thread count.
//
// The stages, a file each: clip.h (clipping), setup.h (triangle setup), binning.h,
// coverage.h, packet.h (interpolation and the packet write), forward.h, deferred.h,
// lines.h, reference.h (the double-precision path), src/supersample.cpp.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "raster/binning.h"
#include "raster/clip.h"
#include "raster/draw.h"
#include "raster/framebuffer.h"
#include "raster/lines.h"
#include "raster/options.h"
#include "raster/program.h"
#include "raster/renderer.h"
#include "raster/setup.h"
#include "raster/tile.h"
#include "raster/tsan.h"

namespace raster {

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
    // GL pairs rows into 2x2 quads from the window's bottom row: at an odd height, the
    // image rows 1-2, 3-4, ... (row 0 alone). The tile grid starts one row above the
    // image then, so that the packets' quads are GL's (the quad derivatives of
    // programs that take them, lanes::quad_dfdx_coarse, differ otherwise). Frames
    // whose rows already run upwards (FrameOptions::rows_up) need no shift; sample and
    // supersample frames keep row 0 (their resolve and PixelMask tile from row 0).
    row_offset_ = (target.height & 1) && !options.rows_up && !options.sample_offsets && !options.float_colour ? 1 : 0;
    tiles_x_ = (target.width + kTileSize - 1) / kTileSize;
    tiles_y_ = (target.height + row_offset_ + kTileSize - 1) / kTileSize;
    used_ = 0;
    counters_ = {};
  }

  const RenderTarget& target() const { return target_; }
  int tiles() const { return tiles_x_ * tiles_y_; }
  /// Rows the tile grid starts above the image: 0, or 1 at an odd height (begin()).
  int row_offset() const { return row_offset_; }
  const FrameCounters& counters() const { return counters_; }
  const FrameOptions& options() const { return options_; }

  /// Draws indexed triangles (three indices each). Indices past the vertex array
  /// drop their triangle (counted as non-finite input).
  template <Program P>
  void draw(Renderer& r, const P& prog, std::span<const typename P::Vertex> vertices, std::span<const uint32_t> indices,
            const DrawState& st = {}) {
    constexpr int N = P::kVaryings;
    auto& d = start_draw<detail::DrawOf<P, detail::TriangleKernel, TriSetup<N>>>(r, prog, vertices, st);
    const size_t ntri = indices.size() / 3;
    const size_t nchunks = (ntri + kChunkSize - 1) / kChunkSize;
    d.chunks.resize(nchunks);
    std::atomic<int64_t> non_finite{0}, clipped{0}, rasterized{0}, box_area{0};
    const detail::BinTarget bt{target_.width, target_.height, st.cull,    options_.sample_offsets,
                               tiles(),       tiles_x_,       row_offset_};
    // per frame, for TSan: frames may record at once (e.g. cube faces)
    const void* const token = this;
    auto chunk_body = [&](size_t c) {
      auto& ch = d.chunks[c];
      const size_t t0 = c * kChunkSize, t1 = std::min(ntri, t0 + kChunkSize);
      const detail::ChunkCounts n = detail::bin_triangles<N>(indices, t0, t1, d.verts, bt, ch);
      non_finite += n.non_finite;
      clipped += n.clipped;
      rasterized += int64_t(ch.prims.size());
      int64_t area = 0;
      for (const auto& t : ch.prims)
        area += int64_t(t.edge.maxx - t.edge.minx + 1) * int64_t(t.edge.maxy - t.edge.miny + 1);
      box_area += area;
    };
    detail::annotated_parallel(token, [&] {
      r.arena().execute([&] { tbb::parallel_for(size_t(0), nchunks, detail::annotated_task(token, chunk_body)); });
    });
    counters_.triangles += int64_t(ntri);
    counters_.non_finite += non_finite;
    counters_.clipped += clipped;
    counters_.rasterized += rasterized;
    d.deferred = defer_draw(rasterized, box_area);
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
      LineSetup<N> l;
      const LineStatus ls = setup_line<N>(&d.verts[size_t(i0) * S], &d.verts[size_t(i1) * S], gb, target_.width,
                                          target_.height, st.smooth_lines, options_.rows_up, l);
      if (ls == LineStatus::kNonFinite) ++counters_.non_finite;
      if (ls != LineStatus::kDrawn) continue;
      ch.prims.push_back(l);
      detail::push_tile_box(ch.boxes, l.minx, l.miny + row_offset_, l.maxx, l.maxy + row_offset_);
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
  /// the samples shade float colours whatever the frame's setting): as render_samples, with sample k of every pixel
  /// taken at offsets[k] (sub-pixel steps from the pixel centre, each in [-128, 127]) instead of from frame k, and the
  /// derivatives scaled by derivative_scale. Vertex work, clipping, setup and binning are done once for all samples.
  /// Throws std::invalid_argument for a frame without sample offsets, an offset out of range or a refine mask not of
  /// the target's size.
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

  /// Forward or deferred (FrameOptions::shading): kAuto defers a draw whose
  /// triangles' boxes average under kAutoDeferredArea pixels, where most lanes of
  /// forward packets would be helpers.
  bool defer_draw(int64_t rasterized, int64_t box_area) const {
    switch (options_.shading) {
      case FrameOptions::Shading::kForward:
        return false;
      case FrameOptions::Shading::kDeferred:
        return true;
      default:
        return rasterized > 0 && box_area < int64_t(kAutoDeferredArea) * rasterized;
    }
  }

  RenderTarget target_{};
  ClearValues clear_{};
  FrameOptions options_{};
  int tiles_x_ = 0, tiles_y_ = 0;
  int row_offset_ = 0;  ///< tile ty holds image rows ty * kTileSize - row_offset_ ...
  size_t used_ = 0;
  std::vector<std::unique_ptr<detail::DrawRecord>> draws_;
  FrameCounters counters_{};
};

}  // namespace raster
