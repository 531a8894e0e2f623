// Tile scheduling (see pipeline.h): every tile of one or more frames is one task;
// a tile is cleared in cache, each draw replayed into it in submission order
// (deferred draws shaded before the next forward draw and at the end, so the order
// of the draws holds), then written to the target once.
#include <memory>
#include <stdexcept>

#include "raster/pipeline.h"

namespace raster {

bool Frame::shade_tile(int tile, TileBuffers& tb, DeferredTile& ds, const TileSample& s) const {
  const int tx = tile % tiles_x_, ty = tile / tiles_x_;
  TileContext tc{&tb, tx * kTileSize, ty * kTileSize - row_offset_, 0, 0, options_.derivative_scale, &ds, s.refine, s.x,
                 s.y, s.float_colour};
  const bool fc = float_colour() || s.float_colour;
  if (s.derivative_scale > 0.f) tc.derivative_scale = s.derivative_scale;
  tc.x1 = std::min(target_.width, tc.x0 + kTileSize) - 1;
  tc.y1 = std::min(target_.height, tc.y0 + kTileSize) - 1;
  // A tile no primitive touches is the clear values; the visibility buffer is
  // needed only when a deferred draw touches the tile.
  bool empty = true, deferred = false;
  for (size_t i = 0; i < used_; ++i)
    if (draws_[i]->touches(tile)) empty = false, deferred |= draws_[i]->deferrable();
  if (empty) return false;
  clear_tile(tb, clear_, fc, deferred, s.refine);
  if (options_.background) load_tile(tb, background(), tc.x0, tc.y0);
  ds.reset();
  // Shade what the deferred draws won so far: before a forward draw (lines) and at
  // the end of the tile, so the order of the draws is kept.
  auto flush = [&] {
    for (const auto& p : ds.pending) p.draw->shade_deferred(tc, p);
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
  const int x0 = tile % tiles_x_ * kTileSize, y0 = tile / tiles_x_ * kTileSize - row_offset_;
  const bool touched = shade_tile(tile, tb, ds);
  if (touched)
    write_tile(tb, target_, x0, y0);
  else
    fill_tile(target_, clear_, x0, y0, !options_.background);  // written straight out
  if (!touched && options_.background && options_.background != target_.rgba8) copy_tile(background(), target_, x0, y0);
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

}  // namespace raster
