// bench_textures: 2D and cube sampling, cube mip building, the bump fragment programs.
// Times are per sample / per fragment (items_per_second -> ns = 1e9 / rate).
#include <benchmark/benchmark.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <vector>

#include "shading/bump.h"
#include "textures/cubemap.h"
#include "textures/procedural.h"
#include "textures/sampler.h"

using lanes::vfloat;
using namespace textures;

namespace {

constexpr int kN = 4096;  // samples per iteration (multiple of 8)

const BrickTextures& bricks() {
  static const BrickTextures b = make_brick_textures(512);
  return b;
}
const CubeMap& sky() {
  static const CubeMap c = make_desert_sky_cube(512);
  return c;
}

/// Inputs of kN samples. Coherent (the default, as a rasterizer produces them): a 64x64
/// pixel block in packet order (4x2 pixels per packet) covering uv with 1.5 texels per
/// pixel on a 512 texture (lambda ~0.6), directions sweeping a cube face region.
/// Random: uv uniform in [0, 4), lambda 0..1.6: every sample a cache miss.
struct Inputs {
  alignas(32) float v[8][kN];
  explicit Inputs(bool random) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> uv(0.f, 4.f), d(0.5f / 512, 3.f / 512), n(-1.f, 1.f);
    const float step = 1.5f / 512;
    for (int i = 0; i < kN; ++i) {
      const int packet = i / 8, lane = i % 8;
      const int px = (packet % 16) * 4 + 2 * (lane / 4) + (lane & 1), py = (packet / 16) * 2 + ((lane >> 1) & 1);
      if (random) {
        v[0][i] = uv(rng), v[1][i] = uv(rng);
        v[2][i] = d(rng), v[5][i] = d(rng);
        v[6][i] = n(rng), v[7][i] = n(rng);
      } else {
        v[0][i] = 0.3f + px * step, v[1][i] = 0.6f - py * step;
        v[2][i] = step, v[5][i] = -step;
        v[6][i] = -0.5f + px / 64.f, v[7][i] = -0.5f + py / 64.f;
      }
      v[3][i] = 0.f, v[4][i] = 0.f;
    }
  }
};
const Inputs& inputs(bool random = false) {
  static const Inputs coherent(false), scattered(true);
  return random ? scattered : coherent;
}

template <class F>
F load(const float* p) {
  if constexpr (lanes::kIsScalar<F>)
    return *p;
  else
    return F::load_aligned(p);
}
template <class F>
constexpr int width() {
  if constexpr (lanes::kIsScalar<F>)
    return 1;
  else
    return lanes::kLanes;
}

template <class F, Filter Fl>
void BM_Sample2D(benchmark::State& state) {
  const Texture2D& t = bricks().albedo;
  const Inputs& in = inputs(state.range(0) != 0);
  Sampler s;
  s.filter = Fl;
  for (auto _ : state) {
    F acc(0.f);
    for (int i = 0; i < kN; i += width<F>()) {
      const auto c = sample<F>(t, s, load<F>(&in.v[0][i]), load<F>(&in.v[1][i]), load<F>(&in.v[2][i]),
                               load<F>(&in.v[3][i]), load<F>(&in.v[4][i]), load<F>(&in.v[5][i]));
      acc += c.r + c.g;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kN);
}

template <class F, Filter Fl>
void BM_SampleCube(benchmark::State& state) {
  const CubeMap& c = sky();
  const Inputs& in = inputs();
  Sampler s;
  s.filter = Fl;
  const F dd(2.f / 512);
  for (auto _ : state) {
    F acc(0.f);
    for (int i = 0; i < kN; i += width<F>()) {
      const lanes::Vec3<F> d(load<F>(&in.v[6][i]), load<F>(&in.v[7][i]), load<F>(&in.v[0][i]) - F(2.f));
      const auto r = sample_cube<F>(c, s, d, {dd, F(0.f), F(0.f)}, {F(0.f), dd * load<F>(&in.v[1][i]), F(0.f)});
      acc += r.r + r.g;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kN);
}

// The texel fetch of one bilinear cube lookup alone (two row pairs per lane), as
// lanes::gather_pair (two 64-bit gathers per row) against lanes::window_pairs (row loads
// and permutes, gathers as fallback): packets of 4x2 pixels at `rho` texels per pixel
// (arg / 100), rotated by a random angle, at random places on a 512 face level.
template <bool kWindow>
void BM_CubeTexelPairs(benchmark::State& state) {
  using I = lanes::IntOf<vfloat>;
  const CubeMap& c = sky();
  const float rho = float(state.range(0)) / 100.f;
  const int n = c.size(0), stride = c.row_stride(0);
  constexpr int kPackets = kN / 8;
  std::vector<int32_t> xs(kN), ys(kN);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> pos(8.f, float(n) - 8.f), ang(0.f, 6.2831853f);
  for (int k = 0; k < kPackets; ++k) {
    const float x = pos(rng), y = pos(rng), a = ang(rng), ca = std::cos(a) * rho, sa = std::sin(a) * rho;
    for (int lane = 0; lane < 8; ++lane) {
      const float lx = float(2 * (lane / 4) + (lane & 1)), ly = float((lane >> 1) & 1);
      xs[size_t(8 * k + lane)] = int32_t(std::floor(x + ca * lx - sa * ly));
      ys[size_t(8 * k + lane)] = int32_t(std::floor(y + sa * lx + ca * ly));
    }
  }
  const int32_t* p = c.texels() + c.offset_table()[0];
  int64_t windows = 0;
  for (auto _ : state) {
    I acc(0);
    for (int k = 0; k < kPackets; ++k) {
      const I x0 = I::load_unaligned(&xs[size_t(8 * k)]), y0 = I::load_unaligned(&ys[size_t(8 * k)]);
      I q00, q10, q01, q11;
      bool done = false;
      if constexpr (kWindow) done = lanes::window_pairs(p, stride, x0, y0, q00, q10, q01, q11);
      windows += done;
      if (!done) {
        const I base = y0 * I(stride) + x0;
        lanes::gather_pair(p, base, q00, q10);
        lanes::gather_pair(p, base + I(stride), q01, q11);
      }
      acc ^= q00 ^ q10 ^ q01 ^ q11;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kN);
  state.counters["window_share"] = double(windows) / double(state.iterations() * kPackets);
}
BENCHMARK_TEMPLATE(BM_CubeTexelPairs, false)->Arg(40)->Arg(100)->Arg(200);
BENCHMARK_TEMPLATE(BM_CubeTexelPairs, true)->Arg(40)->Arg(100)->Arg(200);

void BM_CubeMipBuild512(benchmark::State& state) {
  CubeMap c = make_desert_sky_cube(512);
  for (auto _ : state) {
    c.build_mips();
    benchmark::ClobberMemory();
  }
}

void BM_CubeSetFacesAndMips512(benchmark::State& state) {
  CubeMap c(512);
  std::vector<uint32_t> face(512 * 512);
  for (size_t i = 0; i < face.size(); ++i) face[i] = uint32_t(i * 2654435761u);
  for (auto _ : state) {
    for (int f = 0; f < 6; ++f) c.set_face(f, face.data(), 512, true);
    c.build_mips();
    benchmark::ClobberMemory();
  }
}

template <class P>
P program() {
  P p;
  p.model = glm::mat4(1.f);
  p.normal_matrix = glm::mat3(1.f);
  p.albedo = &bricks().albedo;
  p.normal_map = &bricks().normal;
  p.height_map = &bricks().height;
  return p;
}

template <class P, class F>
void BM_Fragment(benchmark::State& state) {
  P p = program<P>();
  p.specular_pow = shading::SpecularPow(state.range(0));
  const Inputs& in = inputs();
  // varyings: uv, L, E in tangent space (E above the plane)
  alignas(32) static float lv[3][kN], ev[3][kN];
  for (int i = 0; i < kN; ++i) {
    lv[0][i] = 10.f - 15.f * in.v[6][i], lv[1][i] = 10.f - 15.f * in.v[7][i], lv[2][i] = 20.f;
    ev[0][i] = -15.f * in.v[6][i], ev[1][i] = -15.f * in.v[7][i], ev[2][i] = 40.f;
  }
  for (auto _ : state) {
    F acc(0.f);
    for (int i = 0; i < kN; i += width<F>()) {
      F v[8] = {load<F>(&in.v[0][i]), load<F>(&in.v[1][i]), load<F>(&lv[0][i]), load<F>(&lv[1][i]),
                load<F>(&lv[2][i]),   load<F>(&ev[0][i]),   load<F>(&ev[1][i]), load<F>(&ev[2][i])};
      // (eight: ParallaxProgram differentiates all its varyings; L and E held constant)
      const F dx[8] = {load<F>(&in.v[2][i]), load<F>(&in.v[3][i]), F(0.f), F(0.f), F(0.f), F(0.f), F(0.f), F(0.f)};
      const F dy[8] = {load<F>(&in.v[4][i]), load<F>(&in.v[5][i]), F(0.f), F(0.f), F(0.f), F(0.f), F(0.f), F(0.f)};
      const auto c = p.template fragment<F>(v, dx, dy);
      acc += c.r + c.b;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kN);
}

}  // namespace

// Arg: 0 = coherent inputs, 1 = random inputs
BENCHMARK_TEMPLATE(BM_Sample2D, float, Filter::kTrilinear)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_Sample2D, vfloat, Filter::kTrilinear)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_Sample2D, float, Filter::kBilinear)->Arg(0);
BENCHMARK_TEMPLATE(BM_Sample2D, vfloat, Filter::kBilinear)->Arg(0);
BENCHMARK_TEMPLATE(BM_SampleCube, float, Filter::kTrilinear);
BENCHMARK_TEMPLATE(BM_SampleCube, vfloat, Filter::kTrilinear);
BENCHMARK(BM_CubeMipBuild512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CubeSetFacesAndMips512)->Unit(benchmark::kMillisecond)->UseRealTime();
// Arg: 0 = SpecularPow::kExact, 1 = SpecularPow::kSquaring (ignored by TextureMap)
BENCHMARK_TEMPLATE(BM_Fragment, shading::TextureMapProgram, float)->Arg(0);
BENCHMARK_TEMPLATE(BM_Fragment, shading::TextureMapProgram, vfloat)->Arg(0);
BENCHMARK_TEMPLATE(BM_Fragment, shading::NormalMapProgram, float)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_Fragment, shading::NormalMapProgram, vfloat)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_Fragment, shading::ParallaxProgram, float)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_Fragment, shading::ParallaxProgram, vfloat)->Arg(0)->Arg(1);

BENCHMARK_MAIN();
