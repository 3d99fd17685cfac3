#pragma once

/// @file
/// A benchmark suite as `uamp bench` defines it from its options: the configurations, the problems
/// (planned once from the bundled tasks), the whole-task configurations, and the list of runs
/// ("jobs") in the order a local run starts them. One owner for both the command line, which runs
/// the jobs itself, and the server's `bench.run` method, which runs one job of a suite it builds
/// from the same options: the same options and the same bundled tasks give the same problems,
/// configurations, seeds and job indices on both sides.
///
/// Thread safety: MakeBenchmarkSuite plans the tasks on the calling thread with OMPL seed streams
/// of that thread (uamp/planner/ompl_seeds.h), so several threads may build suites at once.

#include <cstdint>
#include <string>
#include <vector>

#include "uamp/bench/benchmark.h"

namespace uamp::planner {

/// The bundled tasks a suite is made of, in order (files "<name>.json" of the examples folder).
inline constexpr const char* kBenchmarkTaskNames[] = {"cabinet", "drawer", "bulb"};

/// What defines a suite's results (not how or where it runs: no jobs, endpoint or output folder).
struct BenchmarkSuiteOptions {
  std::string suite = "paper";  ///< "paper", "clutter" or "full".
  int runs = 20;                ///< Runs per configuration and problem.
  std::uint32_t seed = 1;
  double sampling_time_s = 0.5;  ///< OMPL's budget per sampled segment [s].
  std::string samplers = "RRTConnect,RRTstar,BITstar,PRM,KPIECE1";  ///< Comma-separated.
  std::string refinements = "simplifier,nlopt";
  std::string models = "vkc,decoupled";
  /// The factors were given explicitly (the paper suite otherwise runs its documented subset).
  bool explicit_factors = false;
  int max_problems = 0;  ///< Keep only the first N problems (0: all).
  int task_runs = -1;    ///< Whole-task runs per task and configuration (-1: as `runs`).
};

/// `uamp bench ...` with every option that defines the results (the OMPL logs' and the
/// summaries' `command`): the same for a local, a remote, a sharded or a merged run.
std::string BenchmarkSuiteCommand(const BenchmarkSuiteOptions& options);

/// One run of a suite: a step run (problem, configuration, run) or a whole-task closed-loop run
/// (task, task configuration, run).
struct BenchmarkJob {
  bool whole_task = false;
  int problem = 0;  ///< Index of the problem, or of the task for a whole-task run.
  int configuration = 0;
  int run = 0;
};

/// Fills `results` (suite, seed, runs per configuration, budget, command, configurations,
/// problems, notes, task names and configurations; the runs sized and empty) from `options` and
/// the loaded bundled `tasks` (kBenchmarkTaskNames, in order; their planner seed is set to the
/// suite's). Returns an empty string, or a sentence naming what is wrong with the options (an
/// unknown sampler, refinement or model, no configuration, no problem).
std::string MakeBenchmarkSuite(const BenchmarkSuiteOptions& options, std::vector<Task>* tasks,
                               BenchmarkResults* results);

/// Every job of a suite `results` made by MakeBenchmarkSuite, in the order a local run starts
/// them: per problem, per run, per configuration; then per task, per run, per task configuration.
/// A job's index in this list is its number in `--shard` and `bench.run`.
std::vector<BenchmarkJob> BenchmarkJobs(const BenchmarkResults& results);

/// The seed of a job (RunSeed for a step run; for whole-task run `run` of task `task` a seed
/// distinct from every step run's).
std::uint32_t BenchmarkJobSeed(const BenchmarkResults& results, const BenchmarkJob& job);

/// A run's name for messages: "cabinet/01_move_joint × vkc_RRTConnect_simplifier, run 3" or
/// "cabinet (whole task) × ..., run 3".
std::string BenchmarkJobName(const BenchmarkResults& results, const BenchmarkJob& job);

}  // namespace uamp::planner
