// Time parameterisation of a typical planning step (30 waypoints × 11 VKC variables) and one
// trajectory evaluation (what the controller does at 100 Hz and 500 Hz).

#include <benchmark/benchmark.h>

#include <random>

#include "uamp/model/trajectory.h"

namespace uamp::planner {
namespace {

struct Problem {
  std::vector<Eigen::VectorXd> waypoints;
  TimingLimits limits;
};

// A smooth random walk like an optimised seed: base translation steps of a few cm, angles and
// arm joints a few hundredths of a radian per waypoint.
Problem MakeProblem(int num_waypoints, int n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Problem p;
  p.limits.max_velocity = Eigen::VectorXd::Constant(n, 1.0);
  p.limits.max_acceleration = Eigen::VectorXd::Constant(n, 2.0);
  p.limits.max_velocity.head(3).setConstant(0.5);
  p.limits.max_acceleration.head(3).setConstant(1.0);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd drift(n);
  for (int i = 0; i < n; ++i) drift[i] = 0.05 * u(rng);
  for (int w = 0; w < num_waypoints; ++w) {
    p.waypoints.push_back(q);
    for (int i = 0; i < n; ++i) q[i] += drift[i] + 0.02 * u(rng);
  }
  return p;
}

void BM_TimeParameterize(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    const Trajectory trajectory = TimeParameterize(p.waypoints, p.limits);
    benchmark::DoNotOptimize(trajectory.knot_times().data());
  }
  state.counters["duration_s"] = TimeParameterize(p.waypoints, p.limits).duration();
}
BENCHMARK(BM_TimeParameterize)->Args({30, 11})->Args({100, 11})->Unit(benchmark::kMicrosecond);

void BM_TrajectoryEvaluate(benchmark::State& state) {
  const Problem p = MakeProblem(30, 11);
  const Trajectory trajectory = TimeParameterize(p.waypoints, p.limits);
  Eigen::VectorXd q(11), qd(11), qdd(11);
  double t = 0.0;
  const double dt = 2e-3;  // 500 Hz
  for (auto _ : state) {
    trajectory.Evaluate(t, q, qd, qdd);
    benchmark::DoNotOptimize(q.data());
    benchmark::DoNotOptimize(qd.data());
    benchmark::DoNotOptimize(qdd.data());
    t += dt;
    if (t > trajectory.duration()) t = 0.0;
  }
}
BENCHMARK(BM_TrajectoryEvaluate);

}  // namespace
}  // namespace uamp::planner

BENCHMARK_MAIN();
