// URDF import of the PartNet-Mobility door (door_8966: 3 joints, 36 mesh shapes over 18 OBJ files,
// 2 of them missing) with a warm mesh cache, a cold one, and without meshes; and Qhull alone.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>
#include <string>

#include "uamp/model_io/mesh.h"
#include "uamp/model_io/urdf.h"

namespace uamp::planner {
namespace {

std::string DoorUrdf() {
  const char* dir = std::getenv("UAMP_SHARED_ASSETS_DIR");
  return std::string(dir ? dir : UAMP_BENCH_ASSETS_DIR) +
         "/partnet-mobility/door_8966/mobility.urdf";
}

// Every mesh already in the cache: parsing, checking and building the model.
void BM_LoadDoorWarmCache(benchmark::State& state) {
  const std::string path = DoorUrdf();
  ClearMeshCache();
  LoadUrdfFile(path);
  for (auto _ : state) benchmark::DoNotOptimize(LoadUrdfFile(path));
  state.counters["cache_entries"] = static_cast<double>(GetMeshCacheStats().entries);
}
BENCHMARK(BM_LoadDoorWarmCache)->Unit(benchmark::kMillisecond);

// The cache emptied before every import: every OBJ file is read and hulled once per import.
void BM_LoadDoorColdCache(benchmark::State& state) {
  const std::string path = DoorUrdf();
  for (auto _ : state) {
    state.PauseTiming();
    ClearMeshCache();
    state.ResumeTiming();
    benchmark::DoNotOptimize(LoadUrdfFile(path));
  }
  state.counters["misses_per_import"] = static_cast<double>(GetMeshCacheStats().misses);
}
BENCHMARK(BM_LoadDoorColdCache)->Unit(benchmark::kMillisecond);

// The robot description alone (no mesh files touched).
void BM_LoadDoorWithoutMeshes(benchmark::State& state) {
  const std::string path = DoorUrdf();
  UrdfImportOptions options;
  options.load_meshes = false;
  for (auto _ : state) benchmark::DoNotOptimize(LoadUrdfFile(path, options));
}
BENCHMARK(BM_LoadDoorWithoutMeshes)->Unit(benchmark::kMillisecond);

// Qhull on a cloud of n points on a sphere (every point a hull vertex).
void BM_ConvexHullSphere(benchmark::State& state) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < state.range(0); ++i) {
    points.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
  }
  for (auto _ : state) benchmark::DoNotOptimize(ConvexHull(points));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ConvexHullSphere)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace uamp::planner

BENCHMARK_MAIN();
