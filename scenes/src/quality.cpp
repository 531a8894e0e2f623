// Supersampling and the reference renderer (see quality.h).
#include "scenes/quality.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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
  if (q.spp == 1) {
    scene.set_render_settings(rs);
    scene.render(r, out.target(), t);
    return;
  }
  const int n = int(std::lround(std::sqrt(double(q.spp))));
  const size_t px = size_t(out.width) * out.height;
  // The samples' float colours are summed straight into acc by the tile writes
  // (RenderTarget::accumulate). Kept across calls: a fresh allocation of this size
  // costs more in page faults than the rendering.
  static thread_local std::vector<float> acc_storage;  // float: 4096 samples of [0, 1] lose < 1e-4
  acc_storage.resize(px * 4);
  float* const acc = acc_storage.data();  // (the parallel loops below run on other threads)
  // Fixed-seed jitter inside each cell (a 32-bit LCG: the same on every platform).
  uint32_t seed = 0x9E3779B9u;
  auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return float(seed >> 8) * (1.f / 16777216.f);
  };
  rs.frame.derivative_scale = 1.f / float(n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      rs.jitter_x = (float(i) + next()) / float(n) - 0.5f;
      rs.jitter_y = (float(j) + next()) / float(n) - 0.5f;
      rs.same_frame = i > 0 || j > 0;
      scene.set_render_settings(rs);
      const bool first = i == 0 && j == 0;
      raster::RenderTarget target{out.width, out.height, nullptr, acc,
                                  first && !out.depth.empty() ? out.depth.data() : nullptr};
      target.accumulate = !first;  // the first sample stores, the others add
      scene.render(r, target, t);
    }
  const float inv = 1.f / float(q.spp);
  r.arena().execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, px, 1 << 14), [&](const tbb::blocked_range<size_t>& b) {
      for (size_t p = b.begin(); p < b.end(); ++p) {
        float c[4];
        for (int k = 0; k < 4; ++k) c[k] = acc[4 * p + k] * inv;
        if (!out.rgba32f.empty())
          for (int k = 0; k < 4; ++k) out.rgba32f[4 * p + k] = c[k];
        out.rgba8[p] = raster::pack_rgba8(c);
      }
    });
  });
  scene.set_render_settings({});
}

}  // namespace scenes
