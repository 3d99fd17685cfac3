#include "uamp/server/bench_run.h"

#include <algorithm>
#include <ctime>
#include <exception>

#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/sim/simulate.h"

namespace uamp::server {

planner::BenchmarkRun RunBenchmarkStepJob(const planner::BenchmarkResults& results,
                                          const planner::BenchmarkJob& job) {
  const std::uint32_t seed = planner::BenchmarkJobSeed(results, job);
  const planner::ThreadOmplSeeds seeds(seed);
  return planner::RunBenchmark(results.problems.at(job.problem),
                               results.configurations.at(job.configuration), seed,
                               results.sampling_time_s);
}

planner::TaskRun RunBenchmarkTaskJob(const planner::BenchmarkResults& results,
                                     const std::vector<planner::Task>& tasks,
                                     const planner::BenchmarkJob& job) {
  planner::TaskRun run;
  planner::TaskRunNumbers& n = run.numbers;
  const std::clock_t cpu_start = std::clock();
  try {
    const std::uint32_t seed = planner::BenchmarkJobSeed(results, job);
    // The task's own sampling budget, as `uamp plan` would use it.
    planner::Task configured = planner::ConfigureTaskRun(
        tasks.at(job.problem), results.task_configurations.at(job.configuration), seed, 0.0);
    configured.simulation.seed = seed;
    planner::PlanResult plan;
    {
      const planner::ThreadOmplSeeds seeds(seed);
      plan = planner::PlanTask(configured);
    }
    n.planned = plan.status == planner::PlanStatus::kSuccess;
    n.planning_time_s = plan.planning_time_s;
    n.steps = static_cast<int>(plan.steps.size());
    run.status = planner::PlanStatusName(plan.status);
    if (!n.planned) {
      run.message = plan.message;
    } else {
      n.duration_s = plan.duration_s;
      n.path_length = 0.0;
      for (const planner::StepPlan& step : plan.steps) n.path_length += step.metrics.path_length;
      const sim::SimulationResult sim = sim::Simulate(configured, plan);
      run.status = sim::SimulationStatusName(sim.status);
      n.simulated = sim.status == sim::SimulationStatus::kSuccess ||
                    sim.status == sim::SimulationStatus::kStepFailed;
      n.physical_success = sim.status == sim::SimulationStatus::kSuccess;
      if (!n.physical_success) run.message = sim.message;
      if (n.simulated) {
        n.position_rmse_m = sim.tracking.position_rmse_m;
        n.attitude_rmse_rad = sim.tracking.attitude_rmse_rad;
        n.worst_step_position_rmse_m = 0.0;
        n.worst_step_attitude_rmse_rad = 0.0;
        for (const sim::StepSimulation& step : sim.steps) {
          n.steps_succeeded += step.success ? 1 : 0;
          n.worst_step_position_rmse_m =
              std::max(n.worst_step_position_rmse_m, step.tracking.position_rmse_m);
          n.worst_step_attitude_rmse_rad =
              std::max(n.worst_step_attitude_rmse_rad, step.tracking.attitude_rmse_rad);
        }
        n.real_time_factor = sim.real_time_factor;
      }
    }
  } catch (const std::exception& e) {
    n.crashed = true;
    run.status = "crash";
    run.message = std::string("exception: ") + e.what();
  }
  n.cpu_time_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return run;
}

}  // namespace uamp::server
