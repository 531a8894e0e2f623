// Supersampling and the reference renderer (see quality.h).
#include "scenes/quality.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

namespace scenes {

bool valid_spp(int n) {
  if (n < 1 || n > 4096) return false;
  const int r = int(std::lround(std::sqrt(double(n))));
  return r * r == n;
}

void render_quality(Scene& scene, raster::Renderer& r, FrameImage& out, double t, const QualitySettings& q) {
  if (!valid_spp(q.spp)) throw std::invalid_argument("samples per pixel must be a square 1..4096, got " + std::to_string(q.spp));
  RenderSettings rs;
  rs.frame.reference = q.reference;
  rs.frame.shading = q.shading;
  // the scene's settings back to the defaults however this returns
  struct Reset {
    Scene& s;
    ~Reset() { s.set_render_settings({}); }
  } reset{scene};
  if (q.spp == 1) {
    scene.set_render_settings(rs);
    scene.render(r, out.target(), t);
    return;
  }
  const int n = int(std::lround(std::sqrt(double(q.spp))));
  // The samples recorded as frames, kBatch at a time, and rendered together tile by
  // tile: a tile's samples are summed in cache (raster::Frame::render_samples); more
  // than kBatch carry their sums in a full-size float buffer between batches. Both
  // kept across calls (frames reuse their draw records; a fresh 33 MB buffer costs
  // page faults), so calls on one thread must not nest (e.g. from q.progress).
  // kBatch bounds the memory of the recorded frames.
  constexpr int kBatch = 16;
  static thread_local std::vector<std::unique_ptr<raster::Frame>> frames;
  static thread_local std::vector<float> sums;
  while (frames.size() < size_t(std::min(q.spp, kBatch))) frames.push_back(std::make_unique<raster::Frame>());
  if (q.spp > kBatch) sums.resize(size_t(out.width) * out.height * 4);
  std::vector<raster::Frame*> batch;
  // Fixed-seed jitter inside each cell (a 32-bit LCG: the same on every platform).
  uint32_t seed = 0x9E3779B9u;
  auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return float(seed >> 8) * (1.f / 16777216.f);
  };
  rs.frame.derivative_scale = 1.f / float(n);
  rs.frame.float_colour = true;  // the samples are averaged in float
  for (int k = 0; k < q.spp; ++k) {
    const int i = k % n, j = k / n;
    rs.jitter_x = (float(i) + next()) / float(n) - 0.5f;
    rs.jitter_y = (float(j) + next()) / float(n) - 0.5f;
    rs.same_frame = k > 0;
    scene.set_render_settings(rs);
    raster::Frame* f = frames[batch.size()].get();
    scene.record(r, *f, out.target(), t);
    batch.push_back(f);
    if (int(batch.size()) == kBatch || k + 1 == q.spp) {
      raster::SampleSums s;
      s.rgba = sums.empty() ? nullptr : sums.data();
      s.add = k + 1 > kBatch;
      s.resolve = k + 1 == q.spp;
      s.count = q.spp;
      raster::Frame::render_samples(r, batch, s);
      batch.clear();
      if (q.progress) q.progress(k + 1, q.spp);
    }
  }
}

}  // namespace scenes
