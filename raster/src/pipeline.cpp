// Tile scheduling (see pipeline.h).
#include "raster/pipeline.h"

#include <tbb/enumerable_thread_specific.h>

namespace raster {

void Frame::render_tile(int tile, TileBuffers& tb, DeferredTile& ds) const {
  const int tx = tile % tiles_x_, ty = tile / tiles_x_;
  TileContext tc{&tb, tx * kTileSize, ty * kTileSize, 0, 0, options_.derivative_scale, &ds};
  tc.x1 = std::min(target_.width, tc.x0 + kTileSize) - 1;
  tc.y1 = std::min(target_.height, tc.y0 + kTileSize) - 1;
  // A tile no primitive touches is the clear values, written straight out; the
  // visibility buffer is needed only when a deferred draw touches the tile.
  bool empty = true, deferred = false;
  for (size_t i = 0; i < used_; ++i)
    if (draws_[i]->touches(tile)) empty = false, deferred |= draws_[i]->deferrable();
  if (empty) {
    fill_tile(target_, clear_, tc.x0, tc.y0);
    return;
  }
  tb.clear(clear_, target_.rgba32f != nullptr);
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
  write_tile(tb, target_, tc.x0, tc.y0);
}

void Frame::render_frames(Renderer& r, std::span<Frame* const> frames) {
  // Flatten (frame, tile) pairs into one index space.
  std::vector<int> first(frames.size() + 1, 0);
  for (size_t f = 0; f < frames.size(); ++f) first[f + 1] = first[f] + frames[f]->tiles();
  struct Scratch {
    std::unique_ptr<TileBuffers> tb = std::make_unique<TileBuffers>();
    DeferredTile ds;
  };
  static tbb::enumerable_thread_specific<Scratch> buffers;
  static const char token = 0;
  auto body = [&](const tbb::blocked_range<int>& rg) {
    Scratch& sc = buffers.local();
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
