// The env scene: whole frames at 1920x1080 (cube pass included) with and without the
// skips, the cube pass alone, and the fragment hot loops of its three programs
// (scalar reference against the SIMD instance).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "scenes/env.h"
#include "scenes/output.h"
#include "scenes/scene.h"
#include "shading/env.h"
#include "textures/procedural.h"

namespace {

// Args: threads, skips (bit 0 frustum, bit 1 faces, bit 2 mips, bit 3 the cube faces'
// sky resampled, bit 4 the main view's sky kept), time t * 10, width (height 1080).
// At 1920 wide the sphere is on screen at every t (its orbit stays in the 16:9 view);
// a narrow 304-wide image loses it at t = 1 and 3.5 (the frustum skip then drops the
// cube pass).
void BM_EnvFrame1080p(benchmark::State& state) {
  const int threads = int(state.range(0));
  const int skips = int(state.range(1));
  const double t = double(state.range(2)) / 10.0;
  const int width = int(state.range(3));
  auto scene = scenes::make_env_scene();
  scenes::EnvSkips s{bool(skips & 1), bool(skips & 2), bool(skips & 4), false};
  s.resample_sky = skips & 8;
  s.reuse_sky = skips & 16;
  scenes::set_env_skips(*scene, s);
  raster::Renderer r(threads);
  scenes::FrameImage img(width, 1080, false);
  scene->render(r, img.target(), t);  // warm-up: allocations, the kept sky
  for (auto _ : state) scene->render(r, img.target(), t);
  const auto st = scenes::env_frame_stats(*scene);
  state.counters["cube_pass"] = st.cube_pass;
  state.counters["faces"] = st.faces_rendered;
  state.counters["levels"] = st.levels_built;
  state.counters["sky_kept"] = st.sky_from_cache;
}
BENCHMARK(BM_EnvFrame1080p)
    ->ArgNames({"threads", "skips", "t10", "w"})
    ->Args({1, 25, 10, 1920})  // the default: frustum skip, sky resampled and kept
    ->Args({2, 25, 10, 1920})
    ->Args({1, 9, 10, 1920})  // the main view's sky drawn every frame
    ->Args({2, 9, 10, 1920})
    ->Args({2, 1, 10, 1920})   // and the cube faces' sky drawn
    ->Args({2, 24, 10, 1920})  // no frustum skip
    ->Args({2, 27, 10, 1920})  // + faces skip (its feedback pass)
    ->Args({2, 31, 10, 1920})  // + mips skip
    ->Args({2, 25, 10, 304})   // sphere off screen: frustum skip
    ->Args({2, 24, 10, 304})
    ->Args({2, 25, 45, 304})  // sphere on screen in the narrow view
    ->Args({2, 31, 45, 304})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// The cube pass alone: all skips off and a 8x8 main view (its cost is negligible).
void BM_EnvCubePass(benchmark::State& state) {
  auto scene = scenes::make_env_scene();
  scenes::set_env_skips(*scene, scenes::EnvSkips{false, false, false, false});
  raster::Renderer r(int(state.range(0)));
  scenes::FrameImage img(8, 8, false);
  scene->render(r, img.target(), 1.0);
  for (auto _ : state) scene->render(r, img.target(), 1.0);
}
BENCHMARK(BM_EnvCubePass)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

// ---- fragment hot loops ----------------------------------------------------------
constexpr int kFragments = 4096;
constexpr int W = lanes::kLanes;

const textures::CubeMap& sky() {
  static const textures::CubeMap c = textures::make_desert_sky_cube(512);
  return c;
}

// SoA varyings v[c * kFragments + i]: directions/normals in [-1, 1], positions in
// [-20, 20], derivatives small (a few texels per pixel).
struct Inputs {
  std::vector<float> v, dx, dy;
  explicit Inputs(int nv, int nd) : v(nv * kFragments), dx(nd * kFragments), dy(nd * kFragments) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    for (auto& x : v) x = u(rng);
    for (auto& x : dx) x = 0.01f * u(rng);
    for (auto& x : dy) x = 0.01f * u(rng);
  }
};

template <class P, class F>
float run(const P& p, const Inputs& in, int i) {
  constexpr int N = P::kVaryings, K = P::kDerivatives > 0 ? P::kDerivatives : 1;
  F v[N], dx[K], dy[K];
  const auto ld = [&](const std::vector<float>& a, int c) {
    if constexpr (std::is_same_v<F, float>)
      return a[c * kFragments + i];
    else
      return F::load_unaligned(&a[c * kFragments + i]);
  };
  for (int c = 0; c < N; ++c) v[c] = ld(in.v, c);
  for (int c = 0; c < P::kDerivatives; ++c) dx[c] = ld(in.dx, c), dy[c] = ld(in.dy, c);
  const auto col = p.template fragment<F>(v, dx, dy);
  if constexpr (std::is_same_v<F, float>)
    return col.r + col.g + col.b;
  else
    return xsimd::hadd(col.r + col.g + col.b);
}

template <class P, class F>
void fragment_loop(benchmark::State& state, const P& p, int nv, int nd) {
  const Inputs in(nv, nd);
  const int step = std::is_same_v<F, float> ? 1 : W;
  for (auto _ : state) {
    float acc = 0.f;
    for (int i = 0; i < kFragments; i += step) acc += run<P, F>(p, in, i);
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kFragments);
}

shading::EnvProgram env_program() {
  shading::EnvProgram p;
  p.env_map = &sky();
  return p;
}
shading::PhongProgram phong_program() {
  shading::PhongProgram p;
  p.eye = {-10.f, 20.f, 30.f};
  p.colour = {1.f, 0.f, 0.f};
  return p;
}
shading::SkyboxProgram sky_program() {
  shading::SkyboxProgram p;
  p.sky = &sky();
  return p;
}

void BM_EnvFragmentScalar(benchmark::State& s) { fragment_loop<shading::EnvProgram, float>(s, env_program(), 4, 3); }
void BM_EnvFragmentSimd(benchmark::State& s) {
  fragment_loop<shading::EnvProgram, lanes::vfloat>(s, env_program(), 4, 3);
}
void BM_PhongFragmentScalar(benchmark::State& s) {
  fragment_loop<shading::PhongProgram, float>(s, phong_program(), 6, 0);
}
void BM_PhongFragmentSimd(benchmark::State& s) {
  fragment_loop<shading::PhongProgram, lanes::vfloat>(s, phong_program(), 6, 0);
}
void BM_SkyboxFragmentScalar(benchmark::State& s) {
  fragment_loop<shading::SkyboxProgram, float>(s, sky_program(), 3, 3);
}
void BM_SkyboxFragmentSimd(benchmark::State& s) {
  fragment_loop<shading::SkyboxProgram, lanes::vfloat>(s, sky_program(), 3, 3);
}
// SkyFaceProgram as the 8-lane rasterizer calls it: packets of 4x2 pixels in tile
// order (64x64 tiles, 16x16 and 4x4 blocks, two packets per 4x4 block) over a
// 512x512 view of face +X; arg = texels per pixel x 100 (100: the cube pass's 1:1,
// 103: slightly minified, trilinear; 40: the main view's magnification).
void BM_SkyFaceTiles(benchmark::State& state) {
  using V = lanes::Float<8>;  // the 8-lane packets whatever the build width
  shading::SkyFaceProgram p;
  p.sky = &sky();
  p.sampler.filter = textures::Filter::kTrilinear;
  const float k = float(state.range(0)) / 100.f / 512.f;                                     // d(s, t) per pixel
  const float o = 0.5f - 256.f * k;                                                          // view centred on the face
  constexpr int kQuadX[8] = {0, 1, 0, 1, 2, 3, 2, 3}, kQuadY[8] = {0, 0, 1, 1, 0, 0, 1, 1};  // two 2x2 quads
  alignas(32) float xs[8], ys[8];
  float acc = 0.f;
  for (auto _ : state) {
    for (int ty = 0; ty < 512; ty += 64)
      for (int tx = 0; tx < 512; tx += 64)
        for (int by = ty; by < ty + 64; by += 16)
          for (int bx = tx; bx < tx + 64; bx += 16)
            for (int qy = by; qy < by + 16; qy += 2)
              for (int qx = bx; qx < bx + 16; qx += 4) {
                for (int l = 0; l < 8; ++l) xs[l] = float(qx + kQuadX[l]) + 0.5f, ys[l] = float(qy + kQuadY[l]) + 0.5f;
                const V v[2] = {xsimd::fma(V::load_aligned(xs), V(k), V(o)),
                                xsimd::fma(V::load_aligned(ys), V(k), V(o))};
                const V dx[2] = {V(k), V(0.f)};
                const V dy[2] = {V(0.f), V(k)};
                const auto c = p.fragment<V>(v, dx, dy);
                acc += xsimd::hadd(c.r + c.g + c.b);
              }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * 512 * 512);
}
BENCHMARK(BM_SkyFaceTiles)->Arg(100)->Arg(103)->Arg(40);

// The same views resampled (textures::resample_cube_face, what the cube pass does for
// the sky box face each cube face looks at): the same bytes as BM_SkyFaceTiles' lookups
// rounded to a colour target (tests/textures_cubemap_test.cpp).
void BM_SkyFaceResample(benchmark::State& state) {
  textures::Sampler smp;
  smp.filter = textures::Filter::kTrilinear;
  const float k = float(state.range(0)) / 100.f / 512.f;
  const float o = 0.5f - 256.f * k + 0.5f * k;  // pixel centres, as above
  std::vector<uint32_t> out(512 * 512);
  for (auto _ : state) {
    textures::resample_cube_face(sky(), smp, 0, o, k, o, k, out.data(), 512, 512, 512, true);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * 512 * 512);
}
BENCHMARK(BM_SkyFaceResample)->Arg(100)->Arg(103)->Arg(40);

BENCHMARK(BM_EnvFragmentScalar);
BENCHMARK(BM_EnvFragmentSimd);
BENCHMARK(BM_PhongFragmentScalar);
BENCHMARK(BM_PhongFragmentSimd);
BENCHMARK(BM_SkyboxFragmentScalar);
BENCHMARK(BM_SkyboxFragmentSimd);

}  // namespace

BENCHMARK_MAIN();
