// Tile scheduling (see pipeline.h).
#include "raster/pipeline.h"

#include <memory>
#include <stdexcept>


namespace raster {

bool Frame::shade_tile(int tile, TileBuffers& tb, DeferredTile& ds) const {
  const int tx = tile % tiles_x_, ty = tile / tiles_x_;
  TileContext tc{&tb, tx * kTileSize, ty * kTileSize, 0, 0, options_.derivative_scale, &ds};
  tc.x1 = std::min(target_.width, tc.x0 + kTileSize) - 1;
  tc.y1 = std::min(target_.height, tc.y0 + kTileSize) - 1;
  // A tile no primitive touches is the clear values; the visibility buffer is
  // needed only when a deferred draw touches the tile.
  bool empty = true, deferred = false;
  for (size_t i = 0; i < used_; ++i)
    if (draws_[i]->touches(tile)) empty = false, deferred |= draws_[i]->deferrable();
  if (empty) return false;
  tb.clear(clear_, float_colour());
  ds.reset();
  if (deferred) tb.clear_vis();
  // Shade what the deferred draws won so far: before a forward draw (lines) and at
  // the end of the tile, so the order of the draws is kept.
  auto flush = [&] {
    for (const auto& p : ds.pending) static_cast<const detail::DrawRecord*>(p.draw)->shade_deferred(tc, p);
    ds.pending.clear();
  };
  for (size_t i = 0; i < used_; ++i) {
    if (!draws_[i]->deferrable()) flush();
    draws_[i]->raster_tile(tc, tile);
  }
  flush();
  return true;
}

void Frame::render_tile(int tile, TileBuffers& tb, DeferredTile& ds) const {
  const int x0 = tile % tiles_x_ * kTileSize, y0 = tile / tiles_x_ * kTileSize;
  if (shade_tile(tile, tb, ds))
    write_tile(tb, target_, x0, y0);
  else
    fill_tile(target_, clear_, x0, y0);  // written straight out
}

void Frame::render_frames(Renderer& r, std::span<Frame* const> frames) {
  // Flatten (frame, tile) pairs into one index space.
  std::vector<int> first(frames.size() + 1, 0);
  for (size_t f = 0; f < frames.size(); ++f) first[f + 1] = first[f] + frames[f]->tiles();
  struct Scratch {
    std::unique_ptr<TileBuffers> tb = std::make_unique<TileBuffers>();
    DeferredTile ds;
  };
  static const char token = 0;
  auto body = [&](const tbb::blocked_range<int>& rg) {
    // per worker thread, in C++ thread-local storage: LeakSanitizer sees the buffers
    // through it (tbb::enumerable_thread_specific keeps its elements where it does
    // not look, and the fuzzer's leak checks reported them)
    static thread_local Scratch sc;
    for (int i = rg.begin(); i < rg.end(); ++i) {
      const size_t f = std::upper_bound(first.begin(), first.end(), i) - first.begin() - 1;
      frames[f]->render_tile(i - first[f], *sc.tb, sc.ds);
    }
  };
  detail::annotated_parallel(&token, [&] {
    r.arena().execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, first.back(), 1), detail::annotated_task(&token, body),
                        tbb::simple_partitioner());
    });
  });
}

void Frame::render_samples(Renderer& r, std::span<Frame* const> samples, const SampleSums& sums) {
  if (samples.empty()) return;
  const Frame& f0 = *samples[0];
  const RenderTarget& out = f0.target_;
  for (const Frame* f : samples) {
    if (f->target_.width != out.width || f->target_.height != out.height)
      throw std::invalid_argument("Frame::render_samples: the samples' sizes differ");
    if (!f->float_colour()) throw std::invalid_argument("Frame::render_samples: a sample shades 8-bit colours");
  }
  if ((sums.add || !sums.resolve) && !sums.rgba)
    throw std::invalid_argument("Frame::render_samples: sums across calls need SampleSums::rgba");
  struct Scratch {
    std::unique_ptr<TileBuffers> tb = std::make_unique<TileBuffers>();
    std::unique_ptr<TileBuffers> sum = std::make_unique<TileBuffers>();  // colourf: the sum; depth
    DeferredTile ds;
  };
  static const char token = 0;
  constexpr int kPx = kTileSize * kTileSize;
  const float inv = 1.f / float(sums.count > 0 ? sums.count : int(samples.size()));
  // the first call writes the depth (of the first sample), the last the colours
  RenderTarget colourOut = out, depthOut{out.width, out.height, nullptr, nullptr, out.depth};
  if (sums.add) colourOut.depth = nullptr;
  auto body = [&](const tbb::blocked_range<int>& rg) {
    // per worker thread, in C++ thread-local storage: LeakSanitizer sees the buffers
    // through it (tbb::enumerable_thread_specific keeps its elements where it does
    // not look, and the fuzzer's leak checks reported them)
    static thread_local Scratch sc;
    TileBuffers &tb = *sc.tb, &sum = *sc.sum;
    for (int tile = rg.begin(); tile < rg.end(); ++tile) {
      const int x0 = tile % f0.tiles_x_ * kTileSize, y0 = tile / f0.tiles_x_ * kTileSize;
      const int w = std::min(kTileSize, out.width - x0), h = std::min(kTileSize, out.height - y0);
      // tile pixel (x, y) <-> sums.rgba, in both directions
      const auto carry = [&](bool load) {
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) {
            float* p = sums.rgba + 4 * (size_t(y0 + y) * out.width + x0 + x);
            const int i = tile_index(x, y);
            for (int c = 0; c < 4; ++c) load ? (void)(sum.colourf[c][i] += p[c]) : (void)(p[c] = sum.colourf[c][i]);
          }
      };
      // sample 0 straight into sum (its depth is the one written), the others added
      // in order: the sums are those of adding the samples one by one
      for (size_t k = 0; k < samples.size(); ++k) {
        const Frame& f = *samples[k];
        TileBuffers& dst = k == 0 ? sum : tb;
        if (!f.shade_tile(tile, dst, sc.ds)) dst.clear(f.clear_, true);
        if (k == 0 && sums.add) carry(true);
        if (k > 0)
          for (int c = 0; c < 4; ++c)
            for (int i = 0; i < kPx; i += kLanes)
              (vfloat::load_aligned(sum.colourf[c] + i) + vfloat::load_aligned(tb.colourf[c] + i))
                  .store_aligned(sum.colourf[c] + i);
      }
      if (!sums.resolve) {
        carry(false);
        if (!sums.add && out.depth) write_tile(sum, depthOut, x0, y0);
        continue;
      }
      // the average, and its bytes (pack_rgba8: the same rounding as the scalar one)
      const vfloat vinv(inv);
      for (int i = 0; i < kPx; i += kLanes) {
        vfloat v[4];
        for (int c = 0; c < 4; ++c) {
          v[c] = vfloat::load_aligned(sum.colourf[c] + i) * vinv;
          v[c].store_aligned(sum.colourf[c] + i);
        }
        pack_rgba8(v[0], v[1], v[2], v[3]).store_aligned(reinterpret_cast<int32_t*>(sum.colour8 + i));
      }
      write_tile(sum, colourOut, x0, y0);
    }
  };
  detail::annotated_parallel(&token, [&] {
    r.arena().execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, f0.tiles(), 1), detail::annotated_task(&token, body),
                        tbb::simple_partitioner());
    });
  });
}

}  // namespace raster
