// Supersampling and resolve (see pipeline.h: Frame::render_samples, render_offsets).
//
// A supersampled tile is rendered once per sample, from one recorded frame per
// sample or from one frame at per-sample offsets, into a second tile buffer, and its
// float colours summed in cache in sample order (the same sums for any threads);
// the resolve divides by the count and writes the tile once: the average in float
// and its bytes (pack_rgba8, the scalar rounding). Under adaptive supersampling only
// the refined packets are summed and only the refined pixels written; sums may be
// carried across calls for more samples than are recorded at once.
#include <algorithm>
#include <memory>
#include <stdexcept>

#include "raster/pipeline.h"

namespace raster {

void Frame::render_samples(Renderer& r, std::span<Frame* const> samples, const SampleSums& sums) {
  if (samples.empty()) return;
  const RenderTarget& out = samples[0]->target_;
  for (const Frame* f : samples) {
    if (f->target_.width != out.width || f->target_.height != out.height)
      throw std::invalid_argument("Frame::render_samples: the samples' sizes differ");
    if (!f->float_colour()) throw std::invalid_argument("Frame::render_samples: a sample shades 8-bit colours");
    if (f->row_offset_ != 0)  // the resolve tiles from row 0
      throw std::invalid_argument(
          "Frame::render_samples: a sample's tile grid is shifted (FrameOptions::float_colour)");
  }
  if ((sums.add || !sums.resolve) && !sums.rgba)
    throw std::invalid_argument("Frame::render_samples: sums across calls need SampleSums::rgba");
  if (sums.refine && !sums.refine->fits(out.width, out.height))
    throw std::invalid_argument("Frame::render_samples: the refine mask's size is not the target's");
  sample_tiles(r, samples, {}, 0.f, sums);
}

void Frame::render_offsets(Renderer& r, std::span<const std::array<int32_t, 2>> offsets, float derivative_scale,
                           const SampleSums& sums) const {
  if (offsets.empty()) return;
  if (!options_.sample_offsets) throw std::invalid_argument("Frame::render_offsets: the frame has no sample offsets");
  for (const auto& o : offsets)
    if (o[0] < -kSubPixel / 2 || o[0] >= kSubPixel / 2 || o[1] < -kSubPixel / 2 || o[1] >= kSubPixel / 2)
      throw std::invalid_argument("Frame::render_offsets: a sample offset leaves the pixel");
  if ((sums.add || !sums.resolve) && !sums.rgba)
    throw std::invalid_argument("Frame::render_offsets: sums across calls need SampleSums::rgba");
  if (sums.refine && !sums.refine->fits(target_.width, target_.height))
    throw std::invalid_argument("Frame::render_offsets: the refine mask's size is not the target's");
  const Frame* self[1] = {this};
  sample_tiles(r, self, offsets, derivative_scale, sums);
}

void Frame::sample_tiles(Renderer& r, std::span<const Frame* const> frames,
                         std::span<const std::array<int32_t, 2>> offsets, float derivative_scale,
                         const SampleSums& sums) {
  // sample k: frame k at the pixel centres, or frame 0 at offsets[k]
  const Frame& f0 = *frames[0];
  const RenderTarget& out = f0.target_;
  const size_t nsamples = offsets.empty() ? frames.size() : offsets.size();
  struct Scratch {
    std::unique_ptr<TileBuffers> tb = std::make_unique<TileBuffers>();
    std::unique_ptr<TileBuffers> sum = std::make_unique<TileBuffers>();  // colourf: the sum; depth
    DeferredTile ds;
    std::unique_ptr<RefineTile> refine = std::make_unique<RefineTile>();
  };
  static const char token = 0;
  constexpr int kPx = kTileSize * kTileSize;
  const float inv = 1.f / float(sums.count > 0 ? sums.count : int(nsamples));
  // the first call writes the depth (of the first sample), the last the colours
  RenderTarget colour_out = out, depth_out{out.width, out.height, nullptr, nullptr, out.depth};
  if (sums.add) colour_out.depth = nullptr;
  auto body = [&](const tbb::blocked_range<int>& rg) {
    // per worker thread, in C++ thread-local storage: LeakSanitizer sees the buffers
    // through it (tbb::enumerable_thread_specific keeps its elements where it does
    // not look, and the fuzzer's leak checks reported them)
    static thread_local Scratch sc;
    TileBuffers &tb = *sc.tb, &sum = *sc.sum;
    RefineTile& refine = *sc.refine;
    for (int tile = rg.begin(); tile < rg.end(); ++tile) {
      const int x0 = tile % f0.tiles_x_ * kTileSize, y0 = tile / f0.tiles_x_ * kTileSize;
      const int w = std::min(kTileSize, out.width - x0), h = std::min(kTileSize, out.height - y0);
      // adaptive: nothing to sample leaves the target's pixels as they are
      if (sums.refine && !refine.build(*sums.refine, tile)) continue;
      const RefineTile* tile_refine = sums.refine ? &refine : nullptr;
      // the packets the sums are kept for: every one, or the sampled ones
      const auto each_packet = [&](auto&& fn) {
        if (tile_refine)
          for (int p = 0; p < refine.npackets; ++p) fn(int(refine.packets[p]));
        else
          for (int i = 0; i < kPx; i += lanes::kLanes) fn(i);
      };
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
      for (size_t k = 0; k < nsamples; ++k) {
        const Frame& f = offsets.empty() ? *frames[k] : f0;
        TileSample ts{tile_refine, 0, 0, derivative_scale, true};
        if (!offsets.empty()) ts.x = offsets[k][0], ts.y = offsets[k][1];
        TileBuffers& dst = k == 0 ? sum : tb;
        if (!f.shade_tile(tile, dst, sc.ds, ts)) clear_tile(dst, f.clear_, true, false, tile_refine);
        if (k == 0 && sums.add) carry(true);
        if (k > 0)
          each_packet([&](int i) {
            for (int c = 0; c < 4; ++c)
              (lanes::vfloat::load_aligned(sum.colourf[c] + i) + lanes::vfloat::load_aligned(tb.colourf[c] + i))
                  .store_aligned(sum.colourf[c] + i);
          });
      }
      if (!sums.resolve) {
        carry(false);
        if (!sums.add && out.depth && !sums.refine) write_tile(sum, depth_out, x0, y0);
        continue;
      }
      // the average, and its bytes (pack_rgba8: the same rounding as the scalar one)
      const lanes::vfloat vinv(inv);
      each_packet([&](int i) {
        lanes::vfloat v[4];
        for (int c = 0; c < 4; ++c) {
          v[c] = lanes::vfloat::load_aligned(sum.colourf[c] + i) * vinv;
          v[c].store_aligned(sum.colourf[c] + i);
        }
        pack_rgba8(v[0], v[1], v[2], v[3]).store_aligned(reinterpret_cast<int32_t*>(sum.colour8 + i));
      });
      if (!sums.refine) {
        write_tile(sum, colour_out, x0, y0);
        continue;
      }
      // only the sampled pixels, colour planes only
      each_packet([&](int i0) {
        const TilePixel o = packet_origin(i0);
        for (int l = 0; l < lanes::kLanes; ++l) {
          const int i = i0 + l;
          if (!refine.pixel[i]) continue;
          const int x = x0 + o.x + kLaneX[l], y = y0 + o.y + kLaneY[l];
          const size_t p = size_t(y) * out.width + x;
          if (out.rgba8) out.rgba8[size_t(y) * out.rgba8_stride() + x] = sum.colour8[i];
          if (out.rgba32f)
            for (int c = 0; c < 4; ++c) out.rgba32f[4 * p + c] = sum.colourf[c][i];
        }
      });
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
