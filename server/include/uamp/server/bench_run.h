#pragma once

/// @file
/// One run of a benchmark suite (uamp/bench/suite.h), as `uamp bench` makes it in a child process
/// and the server's `bench.run` method on a worker thread: the same function, so a run gives the
/// same numbers in both places (timings apart). It lives in the server library because a
/// whole-task run needs both the planner and the closed-loop simulation.
///
/// Thread safety: a run draws OMPL's random numbers from a seed stream of the calling thread
/// (uamp/planner/ompl_seeds.h), so runs on several threads do not disturb each other; the caller
/// must not hold a ThreadOmplSeeds of its own. Never throws: an exception is a crashed run.

#include <vector>

#include "uamp/bench/benchmark.h"
#include "uamp/bench/suite.h"

namespace uamp::server {

/// Runs step job `job` (not whole_task) of `results`. memory_mb is left 0.
planner::BenchmarkRun RunBenchmarkStepJob(const planner::BenchmarkResults& results,
                                          const planner::BenchmarkJob& job);

/// Runs whole-task job `job` of `results`: the bundled task `tasks[job.problem]` planned whole with
/// the job's task configuration (and the task's own sampling budget) and flown in the closed-loop
/// simulation (noise and delay as the task says, seeded with the job's seed as well). memory_mb
/// is left 0; cpu_time_s is the process's CPU time during the run.
planner::TaskRun RunBenchmarkTaskJob(const planner::BenchmarkResults& results,
                                     const std::vector<planner::Task>& tasks,
                                     const planner::BenchmarkJob& job);

}  // namespace uamp::server
