// The simulator's speed: one physics step of the hovering robot in the cabinet scene, and the full closed
// loop of the cabinet task (1 kHz physics, 100 Hz vehicle controller with downwash-aware allocation, 500 Hz
// gimbal and arm loops, noise and delay on). "sim_s_per_s" is the real-time factor: simulated seconds per
// wall second.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>

#include "uamp/planner/task_planner.h"
#include "uamp/proto/task.h"
#include "uamp/sim/physics.h"
#include "uamp/sim/simulate.h"

namespace {

std::string SourceDir() {
  const char* dir = std::getenv("UAMP_SOURCE_DIR");
  return dir ? dir : UAMP_BENCH_SOURCE_DIR;
}

struct Planned {
  uamp::planner::Task task;
  uamp::planner::PlanResult plan;
};

const Planned& Cabinet() {
  static const std::unique_ptr<Planned> planned = [] {
    auto p = std::make_unique<Planned>();
    uamp::proto::TaskParseResult parsed =
        uamp::proto::ParseTaskFile(SourceDir() + "/examples/cabinet.json");
    if (!parsed.ok()) std::abort();
    p->task = *parsed.task;
    p->plan = uamp::planner::PlanTask(p->task);
    return p;
  }();
  return *planned;
}

void BM_PhysicsStepCabinetScene(benchmark::State& state) {
  const Planned& p = Cabinet();
  uamp::sim::PhysicsWorld world(p.task);
  const double per_motor = world.platform().mass() * 9.81 / 16.0;
  for (int i = 0; i < 4; ++i) world.SetMotorThrusts(i, {per_motor, per_motor, per_motor, per_motor});
  for (auto _ : state) {
    if (!world.Step()) state.SkipWithError(world.divergence().c_str());
  }
  state.counters["sim_s_per_s"] =
      benchmark::Counter(state.iterations() * world.options().step_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsStepCabinetScene)->Unit(benchmark::kMicrosecond);

void BM_ClosedLoopCabinet(benchmark::State& state) {
  const Planned& p = Cabinet();
  double simulated = 0.0;
  for (auto _ : state) {
    const uamp::sim::SimulationResult r = uamp::sim::Simulate(p.task, p.plan);
    if (r.status != uamp::sim::SimulationStatus::kSuccess) state.SkipWithError(r.message.c_str());
    simulated += r.simulated_time_s;
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["simulated_s"] = simulated / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ClosedLoopCabinet)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
