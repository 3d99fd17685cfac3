#pragma once

/// @file
/// The documents of a benchmark suite (`uamp bench`, uamp/bench/benchmark.h):
///  - one OMPL benchmark log per problem, in the format `ompl::tools::Benchmark` 1.5 writes
///    (shared/notes/benchmarks.md), which `ompl_benchmark_statistics LOG... -d out.db` turns into
///    a Planner Arena database: one "planner" per configuration, OMPL's standard run properties
///    plus ours (names below);
///  - summary.json (format "uamp.bench/1") and summary.md: per configuration success rate,
///    median and p90 time, length, smoothness, clearance; VKC vs decoupled and NLopt vs
///    simplifier as paired median ratios; per problem the same per configuration; per problem
///    NLopt's answer against its own seed (length, smoothness, optimisation time); the whole-task
///    closed-loop runs (planning and physical success, tracking RMSE, real-time factor);
///  - SVG bar charts.
///
/// Run properties of the log, per run (empty field = missing, e.g. a length of a failed run):
///   time REAL [s] (wall), cpu time REAL [s] (of the run's process), memory REAL [MB] (peak RSS), status ENUM, solved BOOLEAN, approximate solution BOOLEAN,
///   correct solution BOOLEAN, valid segment fraction REAL, solution length REAL and solution
///   smoothness REAL (the sampled path after OMPL's simplifier, before optimisation; with NLopt,
///   that path resampled to the optimiser's waypoints, the discretisation of its answer), solution
///   clearance REAL (mean over waypoints of the returned path [m]), solution segments INTEGER,
///   optimized solution length REAL, optimized solution smoothness REAL (the returned path),
///   min clearance REAL [m], mean clearance REAL [m] (robot and held object to the scene, capped at
///   2 m), min any pair clearance REAL [m] (self pairs included), max chain error REAL, goal error REAL,
///   sampling time REAL [s], optimization time REAL [s], base path length REAL [m], arm path
///   length REAL [rad], trajectory duration REAL [s], retries INTEGER, optimized BOOLEAN (the
///   NLopt answer was kept), plan status STRING (uamp/model/plan.h PlanStatusName, or "crash").

#include <string>
#include <utility>
#include <vector>

#include "uamp/bench/benchmark.h"

namespace uamp::proto {

inline constexpr const char* kBenchmarkSummaryFormat = "uamp.bench/1";

/// The OMPL benchmark log of problem `problem` (every configuration, every run).
std::string OmplBenchmarkLog(const planner::BenchmarkResults& results, int problem);

/// A file name for a problem's log: its name with '/' and other non-[A-Za-z0-9_.-] as '_', then
/// ".log".
std::string BenchmarkLogFileName(const planner::BenchmarkProblem& problem);

std::string BenchmarkSummaryJson(const planner::BenchmarkResults& results);
std::string BenchmarkSummaryMarkdown(const planner::BenchmarkResults& results);

/// SVG bar charts per configuration: (file name, SVG text) for success rate, time (median bar,
/// p90 whisker), length (median before and after refinement), smoothness and mean clearance.
std::vector<std::pair<std::string, std::string>> BenchmarkPlots(
    const planner::BenchmarkResults& results);

}  // namespace uamp::proto
