#pragma once

/// @file
/// The documents of a benchmark run made elsewhere (proto/README.md, "Benchmark runs"):
///  - the params and the result of the server method `bench.run` (one run of a suite the server
///    builds from the suite's options, uamp/bench/suite.h);
///  - a shard file `shard.json` (format "uamp.bench-shard/1"): the runs one `uamp bench --shard
///  K/N`
///    made, which `uamp bench merge` combines into the documents of the whole suite.
/// A run's numbers are written so that reading them back gives the same doubles bit for bit
/// (shortest round-trip decimal; NaN as null, ±infinity as the strings "inf" and "-inf").
/// Readers throw std::invalid_argument with "pointer: message" (a JSON Pointer into the document).

#include <string>
#include <string_view>
#include <vector>

#include "uamp/bench/benchmark.h"
#include "uamp/bench/suite.h"
#include "uamp/proto/json.h"

namespace uamp::proto {

inline constexpr const char* kBenchmarkShardFormat = "uamp.bench-shard/1";

/// The params of `bench.run`: job `index` of the suite `suite` (BenchmarkJobs' order), whose
/// problem (or whole task) the client calls `name`; the server refuses the run when its own suite
/// names it differently (another version or other bundled tasks).
struct BenchRunParams {
  planner::BenchmarkSuiteOptions suite;
  int index = 0;
  std::string name;
};

/// The request line (with '\n') of `bench.run` with id `id` and timeout `timeout_s` [s], carrying
/// `token` (the server's shared secret) unless it is empty.
std::string BenchRunRequestLine(int id, const BenchRunParams& params, double timeout_s,
                                const std::string& token = "");

/// Reads the params of `bench.run` (params.timeout_s is the envelope's and is skipped).
BenchRunParams BenchRunParamsFromJson(const JsonValue& params);

/// The result of `bench.run`: {"name": ..., "run": {...}} (a step run or a whole-task run).
std::string BenchRunResultJson(const std::string& name, const planner::BenchmarkRun& run);
std::string BenchRunResultJson(const std::string& name, const planner::TaskRun& run);

/// An answer to a `bench.run` request, read from its line.
struct BenchRunAnswer {
  std::string id;      ///< As JSON text.
  int error_code = 0;  ///< 0: a result.
  std::string error_message;
  std::string name;           ///< result.name
  planner::BenchmarkRun run;  ///< A step run's result.
  planner::TaskRun task_run;  ///< A whole-task run's result.
};
/// Reads an answer line; `whole_task` says which kind of run the result holds.
BenchRunAnswer ReadBenchRunAnswer(std::string_view line, bool whole_task);

/// What one shard of a suite ran.
struct BenchmarkShard {
  planner::BenchmarkSuiteOptions suite;
  int shard = 1;                      ///< K of K/N, 1-based.
  int shards = 1;                     ///< N.
  int jobs = 0;                       ///< Jobs of the whole suite (of every shard).
  std::vector<std::string> problems;  ///< Names of the suite's problems, in order.
  std::string host, cpu, date;        ///< Where and when the shard ran.
  double total_time_s = 0.0;
  std::vector<double> problem_time_s;  ///< Wall time spent on each problem by this shard [s].
  struct Entry {
    int index = 0;              ///< The job's index in BenchmarkJobs.
    planner::BenchmarkRun run;  ///< A step job's run.
    planner::TaskRun task_run;  ///< A whole-task job's run.
  };
  std::vector<Entry> entries;  ///< The shard's jobs, in index order.
};

/// The shard file. `jobs` gives each entry's kind.
std::string BenchmarkShardJson(const BenchmarkShard& shard,
                               const std::vector<planner::BenchmarkJob>& jobs);
/// Reads a shard file (kinds of entries from their contents).
BenchmarkShard ReadBenchmarkShard(std::string_view text);

/// The suite options as a JSON object on one line, keys in a fixed order: equal options give
/// equal text (merge compares shards with it).
std::string BenchmarkSuiteOptionsJson(const planner::BenchmarkSuiteOptions& options);

}  // namespace uamp::proto
