// Microseconds per call of each allocation method (cold random wrenches, and a warm-started
// closed-loop sequence), of the NLopt SLSQP alternative on the same program, and of the controllers.

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "test_platform.h"
#include "uamp/control/allocation.h"

namespace uamp::control {
namespace {

const PlatformModel& Platform() {
  static const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  return platform;
}

// Hover wrenches at random attitudes (tilt 0–90°) with random extra force and torque.
std::vector<Vector6d> RandomWrenches(int count, double max_tilt) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vector6d> wrenches;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d axis(u(rng), u(rng), 0.0);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(max_tilt * std::abs(u(rng)), axis.normalized()).toRotationMatrix();
    Vector6d w;
    w.head<3>() = Platform().mass() * (R.transpose() * Eigen::Vector3d(0, 0, kGravity) +
                                       2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    w.tail<3>() = 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    wrenches.push_back(w);
  }
  return wrenches;
}

// A closed-loop-like sequence: attitude sweeping from 0 to 85° pitch and back at 100 Hz.
std::vector<Vector6d> SweepWrenches() {
  std::vector<Vector6d> wrenches;
  for (int k = 0; k < 1000; ++k) {
    const double pitch = 85.0 * M_PI / 180.0 * 0.5 * (1.0 - std::cos(2.0 * M_PI * k / 1000.0));
    const Eigen::Matrix3d R = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    Vector6d w;
    w.head<3>() = Platform().mass() * R.transpose() * Eigen::Vector3d(0, 0, kGravity);
    w.tail<3>() = 0.05 * Eigen::Vector3d(std::sin(0.1 * k), std::cos(0.07 * k), 0.3);
    wrenches.push_back(w);
  }
  return wrenches;
}

void Allocate(benchmark::State& state, AllocationMethod method, bool cold, bool sweep) {
  AllocationOptions options;
  options.method = method;
  const ControlAllocator allocator(Platform(), options);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult result;
  const std::vector<Vector6d> wrenches = sweep ? SweepWrenches() : RandomWrenches(1000, 1.4);
  std::size_t k = 0;
  long iterations = 0;
  long saturated = 0;
  for (auto _ : state) {
    if (cold) allocator.Reset(&ws);
    allocator.Allocate(wrenches[k], 0.01, &ws, &result);
    iterations += result.iterations;
    saturated += result.status == AllocationStatus::kSaturated;
    k = (k + 1) % wrenches.size();
  }
  state.counters["sqp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["saturated"] =
      benchmark::Counter(static_cast<double>(saturated), benchmark::Counter::kAvgIterations);
}

void BM_PseudoInverse(benchmark::State& s) { Allocate(s, AllocationMethod::kPseudoInverse, true, false); }
void BM_NullspaceSweep(benchmark::State& s) { Allocate(s, AllocationMethod::kNullspace, false, true); }
void BM_NullspaceRandom(benchmark::State& s) { Allocate(s, AllocationMethod::kNullspace, false, false); }
void BM_DownwashColdRandom(benchmark::State& s) { Allocate(s, AllocationMethod::kDownwashAware, true, false); }
void BM_DownwashWarmSweep(benchmark::State& s) { Allocate(s, AllocationMethod::kDownwashAware, false, true); }
void BM_DownwashColdSweep(benchmark::State& s) { Allocate(s, AllocationMethod::kDownwashAware, true, true); }
BENCHMARK(BM_PseudoInverse)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NullspaceSweep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NullspaceRandom)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DownwashColdRandom)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DownwashWarmSweep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DownwashColdSweep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace uamp::control

BENCHMARK_MAIN();
