// The trajectory optimisation stage (T = 30).
//
// BM_EvaluateAll: one evaluation of the objective and every constraint with their gradients at a
// new z (every waypoint changed) — what one optimiser iteration costs. Steps: 0 door opening
// (closed chain, n = 11, FCL signed distances), 1 flight through a grove of pillars (n = 10, FCL),
// 2 the door without collision rows (kinematics only).
//
// BM_OptimizeStep: the whole stage (resample, solve, re-check) per algorithm on the bundled
// planning scenes, seeded by the sampling stage's simplified OMPL path (RRTConnect, fixed seed,
// computed once). Counters: evaluations, optimized (1 = the optimised trajectory passed the
// re-check), length and smoothness of the result relative to the seed resampled to T waypoints.
// Reported time is CPU time of the process (one core).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "planning_scenes.h"
#include "uamp/planner/optimization.h"
#include "uamp/planner/sampling.h"

namespace uamp::planner {
namespace {

constexpr int kWaypoints = 30;

StepGoal BaseGoal(const Vkc& vkc, const Eigen::Vector3d& p) {
  StepGoal goal;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  goal.pose_targets.push_back(PoseTarget{vkc.base_link(), X});
  return goal;
}

// A planning step of a bundled scene with its OMPL seed.
struct Step {
  std::string name;
  test::FreeFlight flight;
  test::DoorOpening door;
  const ConfigurationChecker* checker = nullptr;
  StepGoal goal;
  std::vector<Eigen::VectorXd> seed;
};

// 0 door (open 1.2 rad), 1 grove, 2 window.
const Step& GetStep(int which) {
  static std::map<int, std::unique_ptr<Step>> steps;
  auto& slot = steps[which];
  if (slot) return *slot;
  slot = std::make_unique<Step>();
  Step& s = *slot;
  Eigen::VectorXd start;
  if (which == 0) {
    s.name = "door";
    s.door = test::MakeDoorOpening();
    s.checker = s.door.checker.get();
    start = s.door.start;
    s.goal.variable_targets = {
        {s.door.hinge_variable, s.door.vkc->variables()[s.door.hinge_variable].sign * 1.2}};
  } else {
    s.name = which == 1 ? "grove" : "window";
    s.flight = which == 1 ? test::MakeFreeFlight(test::GroveScene(), {-1.5, 0.0, 1.0})
                          : test::MakeFreeFlight(test::WindowScene(), {-1.5, -0.5, 1.0});
    s.checker = s.flight.checker.get();
    start = s.flight.start;
    s.goal = BaseGoal(*s.flight.vkc, which == 1 ? Eigen::Vector3d(1.5, 0.0, 1.0)
                                                : Eigen::Vector3d(1.5, -0.5, 1.0));
  }
  SeedOmplOnce(7);
  SamplingOptions sampling;
  sampling.seed = 7;
  sampling.max_work = SamplingWork(5.0);
  sampling.simplify = true;
  const SamplingResult r = PlanSeedPath(*s.checker, start, s.goal, sampling);
  s.seed = r.path;
  return s;
}

void BM_EvaluateAll(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Step& s = GetStep(which == 1 ? 1 : 0);
  if (s.seed.empty()) {
    state.SkipWithError("the sampling stage found no seed");
    return;
  }
  OptimizationOptions options;
  options.waypoints = kWaypoints;
  options.safety_distance = s.checker->world().safety_margin();
  CollisionClearance clearance(s.checker->world());
  const Vkc& vkc = s.checker->vkc();
  TrajectoryProblem p(vkc.model(), vkc.closed_chain(), s.goal, s.seed.front(), options,
                      which == 2 ? nullptr : &clearance, 1.0, 1.0);
  Eigen::VectorXd z = p.Pack(ResampleKeepingVertices(s.seed, kWaypoints));
  p.RelaxToSeed(z);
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
  state.SetLabel(which == 2 ? "door, no collision" : s.name);
  state.counters["variables"] = p.num_variables();
  state.counters["equalities"] = static_cast<double>(c_eq.size());
  state.counters["inequalities"] = static_cast<double>(c_in.size());
}
BENCHMARK(BM_EvaluateAll)->ArgName("step")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// Variants: 0 SLSQP, 1 AUGLAG + L-BFGS (the default), 2 AUGLAG_EQ + SLSQP, 3 AUGLAG_EQ + CCSAQ,
// 4 CCSAQ.
OptimizationOptions Variant(int variant) {
  OptimizationOptions o;
  o.waypoints = kWaypoints;
  switch (variant) {
    case 0:
      o.algorithm = OptimizerAlgorithm::kSlsqp;
      break;
    case 1:
      o.algorithm = OptimizerAlgorithm::kAuglag;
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

void BM_OptimizeStep(benchmark::State& state) {
  const Step& s = GetStep(static_cast<int>(state.range(0)));
  if (s.seed.empty()) {
    state.SkipWithError("the sampling stage found no seed");
    return;
  }
  const int variant = static_cast<int>(state.range(1));
  const OptimizationOptions options = Variant(variant);
  state.SetLabel(s.name + " " + VariantName(variant));
  OptimizationResult r;
  for (auto _ : state) {
    r = OptimizeTrajectory(*s.checker, s.seed, s.goal, options);
    benchmark::DoNotOptimize(r.path.data());
  }
  state.counters["evaluations"] = r.evaluations;
  state.counters["optimized"] = r.status == OptimizationStatus::kOptimized;
  state.counters["length_ratio"] = r.measures.length / r.seed_length;
  state.counters["smoothness_ratio"] = r.measures.smoothness / r.seed_smoothness;
  state.counters["check_ms"] = 1e3 * r.check_time_s;
}
BENCHMARK(BM_OptimizeStep)
    ->ArgNames({"step", "variant"})
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3, 4}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->Iterations(3);

}  // namespace
}  // namespace uamp::planner

BENCHMARK_MAIN();
