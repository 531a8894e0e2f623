// A user's mesh of one million triangles: load time (OBJ and GLB, scenes/mesh_io.h)
// and whole frames of each scene with it in place of the scene's object (--mesh), at
// 1920x1080 on 1 and 2 threads. The mesh is a finely tessellated torus (500 x 1000
// segments: 1,000,000 triangles, 502,501 vertices) written by the benchmark to the
// temporary directory on first use.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "raster/pipeline.h"
#include "scenes/geometry.h"
#include "scenes/mesh_io.h"
#include "scenes/output.h"
#include "scenes/registry.h"

namespace {

namespace fs = std::filesystem;

/// The torus written as OBJ and GLB on first use, removed at exit.
struct MeshFiles {
  fs::path dir = fs::temp_directory_path() / ("bench_mesh_" + std::to_string(::getpid()));
  std::string obj = (dir / "torus_1m.obj").string(), glb = (dir / "torus_1m.glb").string();
  MeshFiles() {
    fs::create_directories(dir);
    scenes::MeshData torus = scenes::torus_geometry(2.f, 0.5f, 500, 1000);
    scenes::compute_tangents(torus);  // a file with tangents: normal mapping takes them as they are
    scenes::write_obj(torus, obj);
    scenes::write_gltf(torus, glb);
  }
  ~MeshFiles() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const std::string& mesh_file(const std::string& ext) {
  static const MeshFiles files;
  return ext == "obj" ? files.obj : files.glb;
}

void BM_LoadMesh(benchmark::State& state, const std::string& ext) {
  const std::string& path = mesh_file(ext);
  std::size_t triangles = 0;
  for (auto _ : state) {
    const scenes::MeshData m = scenes::load_mesh(path);
    triangles = m.triangle_count();
    benchmark::DoNotOptimize(m.positions.data());
  }
  state.counters["triangles"] = double(triangles);
  state.counters["MB"] = double(fs::file_size(path)) / 1e6;
}

void BM_MeshFrame(benchmark::State& state, const std::string& name) {
  const int threads = int(state.range(0));
  scenes::ParamValues values = {{"mesh", mesh_file("glb")}};
  auto scene = scenes::make_scene(name, values);
  raster::Renderer r(threads);
  scenes::FrameImage img(1920, 1080, false);
  scene->render(r, img.target(), 1.0);  // warm up: allocations, caches
  double t = 1.0;
  for (auto _ : state) {
    scene->render(r, img.target(), t);
    t += 1.0 / 60.0;
    benchmark::ClobberMemory();
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(BM_LoadMesh, obj, std::string("obj"))->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_LoadMesh, glb, std::string("glb"))->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_MeshFrame, toon, std::string("toon"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MeshFrame, bump, std::string("bump"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MeshFrame, texture, std::string("texture"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MeshFrame, normal, std::string("normal"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MeshFrame, parallax, std::string("parallax"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MeshFrame, env, std::string("env"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
