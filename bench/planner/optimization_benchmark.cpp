// The trajectory optimisation stage: one evaluation of the objective and every constraint with
// their gradients (what an optimiser iteration costs), and whole solves per algorithm on the
// door-opening step (closed chain, T = 30, n = 11) and the free flight past a pillar (T = 30,
// n = 10). Counters: evaluations, objective after / before, and whether the answer is feasible
// (relative violation ≤ 1 as NLopt's tolerances define it).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>
#include <string>

#include "optimization_fixtures.h"
#include "uamp/planner/optimization.h"

namespace uamp::planner {
namespace {

std::string SourceDir() {
  const char* dir = std::getenv("UAMP_SOURCE_DIR");
  return dir ? dir : UAMP_BENCH_SOURCE_DIR;
}

constexpr int kWaypoints = 30;

struct Step {
  std::unique_ptr<test::DoorStep> door;
  std::unique_ptr<test::PillarStep> pillar;
  std::unique_ptr<TrajectoryProblem> problem;
  std::vector<Eigen::VectorXd> seed;
};

// step 0: door (opening 1.2 rad); step 1: pillar.
Step MakeStep(int which, const OptimizationOptions& options) {
  Step s;
  if (which == 0) {
    s.door = std::make_unique<test::DoorStep>(test::MakeDoorStep(SourceDir(), 1.2, kWaypoints));
    s.problem = std::make_unique<TrajectoryProblem>(s.door->vkc->model(),
                                                    s.door->vkc->closed_chain(), s.door->goal,
                                                    s.door->start, options, nullptr, 0.2, 0.2);
    s.seed = s.door->seed;
  } else {
    s.pillar = std::make_unique<test::PillarStep>(test::MakePillarStep(SourceDir(), kWaypoints));
    s.problem = std::make_unique<TrajectoryProblem>(
        s.pillar->vkc->model(), std::nullopt, s.pillar->goal, s.pillar->start, options,
        s.pillar->clearance.get(), 0.5, 0.5);
    s.seed = s.pillar->seed;
  }
  return s;
}

// Objective, equality and inequality constraints with gradients at a new z each time (every
// waypoint changed, so nothing is served from the cache).
void BM_EvaluateAll(benchmark::State& state) {
  OptimizationOptions options;
  options.waypoints = kWaypoints;
  Step s = MakeStep(static_cast<int>(state.range(0)), options);
  TrajectoryProblem& p = *s.problem;
  Eigen::VectorXd z = p.Pack(s.seed);
  Eigen::VectorXd g(p.num_variables());
  Eigen::VectorXd c_eq(p.num_equality_constraints()), c_in(p.num_inequality_constraints());
  RowMajorMatrixXd J_eq(c_eq.size(), p.num_variables()), J_in(c_in.size(), p.num_variables());
  double delta = 1e-9;
  for (auto _ : state) {
    z.array() += delta;
    delta = -delta;
    benchmark::DoNotOptimize(p.Objective(z, g));
    if (c_eq.size()) p.EqualityConstraints(z, c_eq, J_eq);
    if (c_in.size()) p.InequalityConstraints(z, c_in, J_in);
  }
  state.counters["variables"] = p.num_variables();
  state.counters["equalities"] = static_cast<double>(c_eq.size());
  state.counters["inequalities"] = static_cast<double>(c_in.size());
}
BENCHMARK(BM_EvaluateAll)->ArgName("step")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Algorithm variants: 0 SLSQP, 1 AUGLAG + L-BFGS, 2 AUGLAG_EQ + SLSQP, 3 AUGLAG_EQ + CCSAQ,
// 4 CCSAQ.
OptimizationOptions Variant(int variant) {
  OptimizationOptions o;
  o.waypoints = kWaypoints;
  o.max_evaluations = 3000;
  o.time_limit_s = 20.0;
  switch (variant) {
    case 0:
      o.algorithm = OptimizerAlgorithm::kSlsqp;
      break;
    case 1:
      o.algorithm = OptimizerAlgorithm::kAuglag;
      o.auglag_local = AuglagLocalAlgorithm::kLbfgs;
      break;
    case 2:
      o.algorithm = OptimizerAlgorithm::kAuglag;
      o.auglag_local = AuglagLocalAlgorithm::kSlsqp;
      break;
    case 3:
      o.algorithm = OptimizerAlgorithm::kAuglag;
      o.auglag_local = AuglagLocalAlgorithm::kCcsaq;
      break;
    default:
      o.algorithm = OptimizerAlgorithm::kCcsaq;
      break;
  }
  return o;
}

const char* VariantName(int variant) {
  static const char* names[] = {"SLSQP", "AUGLAG+LBFGS", "AUGLAG_EQ+SLSQP", "AUGLAG_EQ+CCSAQ",
                                "CCSAQ"};
  return names[variant];
}

void BM_Solve(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const int variant = static_cast<int>(state.range(1));
  const OptimizationOptions options = Variant(variant);
  state.SetLabel(std::string(which == 0 ? "door " : "pillar ") + VariantName(variant));
  double evaluations = 0, ratio = 0, feasible = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Step s = MakeStep(which, options);
    const Eigen::VectorXd z0 = s.problem->Pack(s.seed);
    Eigen::VectorXd none(0);
    const double f0 = s.problem->Objective(z0, none);
    state.ResumeTiming();
    const SolveReport report = SolveTrajectoryProblem(s.problem.get(), z0, options);
    state.PauseTiming();
    evaluations += report.evaluations;
    ratio += s.problem->Objective(report.z, none) / f0;
    feasible += s.problem->RelativeViolation(report.z) <= 1.0;
    runs += 1;
    state.ResumeTiming();
  }
  state.counters["evaluations"] = evaluations / runs;
  state.counters["objective_ratio"] = ratio / runs;
  state.counters["feasible"] = feasible / runs;
}
BENCHMARK(BM_Solve)
    ->ArgNames({"step", "variant"})
    ->ArgsProduct({{0, 1}, {0, 1, 2, 3, 4}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace uamp::planner

BENCHMARK_MAIN();
