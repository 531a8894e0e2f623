// Fragment hot loops: each program's fragment() over a buffer of varyings, the
// scalar reference instance against the SIMD instance. Reports fragments/s.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "shading/toon.h"

namespace {

constexpr int kFragments = 4096;

std::vector<float> random_normals() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(3 * kFragments);
  for (auto& x : v) x = u(rng);
  return v;
}

// SoA: v[c * kFragments + i].
void BM_ToonFragmentScalar(benchmark::State& state) {
  const auto v = random_normals();
  shading::ToonProgram p;
  for (auto _ : state) {
    float acc = 0.f;
    for (int i = 0; i < kFragments; ++i) {
      const float in[3] = {v[i], v[kFragments + i], v[2 * kFragments + i]};
      acc += p.fragment<float>(in, nullptr, nullptr).b;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kFragments);
}
BENCHMARK(BM_ToonFragmentScalar);

void BM_ToonFragmentSimd(benchmark::State& state) {
  const auto v = random_normals();
  shading::ToonProgram p;
  constexpr int W = lanes::kLanes;
  for (auto _ : state) {
    lanes::vfloat acc(0.f);
    for (int i = 0; i < kFragments; i += W) {
      const lanes::vfloat in[3] = {lanes::vfloat::load_unaligned(&v[i]),
                                   lanes::vfloat::load_unaligned(&v[kFragments + i]),
                                   lanes::vfloat::load_unaligned(&v[2 * kFragments + i])};
      acc += p.fragment<lanes::vfloat>(in, nullptr, nullptr).b;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kFragments);
}
BENCHMARK(BM_ToonFragmentSimd);

}  // namespace

BENCHMARK_MAIN();
