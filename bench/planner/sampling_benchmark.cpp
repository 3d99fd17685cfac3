// The sampling stage (IK goals + OMPL + simplifier + dense re-validation) on the reference scenes
// of the sampling tests: through a window, through a grove of pillars, and opening the cabinet
// door on the closed-chain manifold. Each iteration uses a new seed (the reported time is the
// mean over seeds; `uamp bench` reports medians and p90 over whole planning steps). Process CPU
// time, so that the figure does not depend on the machine's other load.

#include <benchmark/benchmark.h>

#include "planning_scenes.h"
#include "uamp/planner/sampling.h"

namespace uamp::planner {
namespace {

StepGoal BaseGoal(const Vkc& vkc, const Eigen::Vector3d& p) {
  StepGoal goal;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  goal.pose_targets.push_back(PoseTarget{vkc.base_link(), X});
  return goal;
}

void Run(benchmark::State& state, const ConfigurationChecker& checker, const Eigen::VectorXd& start,
         const StepGoal& goal, const char* sampler) {
  SamplingOptions options;
  options.planner = sampler;
  options.max_work = SamplingWork(5.0);
  options.simplify = true;
  std::uint32_t seed = 1;
  int solved = 0, runs = 0;
  double length = 0.0;
  for (auto _ : state) {
    options.seed = seed++;
    ReseedOmpl(options.seed);
    const SamplingResult r = PlanSeedPath(checker, start, goal, options);
    ++runs;
    if (r.status == SamplingStatus::kSuccess) {
      ++solved;
      for (std::size_t i = 1; i < r.path.size(); ++i) length += (r.path[i] - r.path[i - 1]).norm();
    }
  }
  state.counters["success"] = runs > 0 ? static_cast<double>(solved) / runs : 0.0;
  state.counters["length"] = solved > 0 ? length / solved : 0.0;
}

void BM_SampleWindow(benchmark::State& state, const char* sampler) {
  static const test::FreeFlight f = test::MakeFreeFlight(test::WindowScene(), {-1.5, -0.5, 1.0});
  Run(state, *f.checker, f.start, BaseGoal(*f.vkc, {1.5, -0.5, 1.0}), sampler);
}

void BM_SampleGrove(benchmark::State& state, const char* sampler) {
  static const test::FreeFlight f = test::MakeFreeFlight(test::GroveScene(), {-1.5, 0.0, 1.0});
  Run(state, *f.checker, f.start, BaseGoal(*f.vkc, {1.5, 0.0, 1.0}), sampler);
}

void BM_SampleDoorOpening(benchmark::State& state, const char* sampler) {
  static const test::DoorOpening d = test::MakeDoorOpening();
  StepGoal goal;
  goal.variable_targets = {{d.hinge_variable, d.vkc->variables()[d.hinge_variable].sign * 1.2}};
  Run(state, *d.checker, d.start, goal, sampler);
}

BENCHMARK_CAPTURE(BM_SampleWindow, RRTConnect, "RRTConnect")
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(20);
BENCHMARK_CAPTURE(BM_SampleGrove, RRTConnect, "RRTConnect")
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(20);
BENCHMARK_CAPTURE(BM_SampleDoorOpening, RRTConnect, "RRTConnect")
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(20);
BENCHMARK_CAPTURE(BM_SampleGrove, KPIECE1, "KPIECE1")
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(20);

}  // namespace
}  // namespace uamp::planner

BENCHMARK_MAIN();
