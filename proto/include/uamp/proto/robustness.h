#pragma once

/// @file
/// Monte-Carlo robustness of a fixed plan (`uamp robustness`, the server's `robustness` method):
///  - the parameter document `uamp.robustness-params/1` (schema: proto/schema/
///    robustness-params.schema.json, fields: proto/README.md "Robustness"): distributions of values
///    of the task document's `simulation` object, each named by a JSON Pointer into the task
///    document (`/simulation/wind/0`, `/simulation/delay_s`), so that every simulation option is a
///    parameter;
///  - each trial's task document: the task document with the trial's sampled values written at
///    their pointers and its simulation seed derived from the run's seed and the trial's index
///    (TrialSeeds), validated by ParseTask like any task;
///  - each trial's outcome (TrialOutcomeFromSimulation, from the simulation result: per-step
///    success, position / attitude / end-effector errors, a stable failure category), and its JSON
///    line (what a worker process sends back);
///  - the summary (success probability with a Wilson 95 % interval overall and per step, error
///    percentiles, failure categories, the worst trials) and its documents: `robustness.json`
///    (`uamp.robustness/1`, schema proto/schema/robustness.schema.json), `robustness.md` and SVG
///    plots.
/// Thread safety: every function is reentrant; the types are values.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/proto/json.h"
#include "uamp/proto/problem.h"
#include "uamp/sim/simulate.h"

namespace uamp::proto {

inline constexpr const char* kRobustnessParamsFormat = "uamp.robustness-params/1";
inline constexpr const char* kRobustnessFormat = "uamp.robustness/1";
/// The most trials one run of `uamp robustness` may have (every trial's task is built before any
/// runs, so they are kept in memory).
inline constexpr int kMaxRobustnessTrials = 100000;
/// How many of the worst trials the summary lists.
inline constexpr int kWorstTrials = 10;

/// A distribution of one value of the task document.
struct Distribution {
  enum class Kind { kFixed, kUniform, kNormal, kChoice };
  Kind kind = Kind::kFixed;
  /// kFixed: the value; kChoice: the candidates (any JSON: numbers, strings, booleans, arrays).
  std::vector<JsonValue> values;
  /// kUniform: [low, high]; kNormal: mean, std and the truncation bounds (±infinity when not
  /// given). One entry per element when the distribution is of a whole array of numbers (size ≥ 2
  /// element-wise; size 1: one number).
  std::vector<double> low, high, mean, std;
  bool array = false;  ///< kUniform / kNormal: the value is an array of numbers.
  /// The distribution as written (JSON text), echoed in robustness.json.
  std::string json;
};

/// One parameter: where in the task document and how it is drawn.
struct RobustnessParameter {
  std::string pointer;  ///< JSON Pointer into the task document, under "/simulation".
  /// Where the parameter was given, for problems: its JSON Pointer in the parameter document
  /// ("/parameters/~1simulation~1delay_s") or "--param POINTER" for the command line.
  std::string source;
  Distribution distribution;
};

/// The parameters of a run, in the order they are drawn (the document's, then the command line's).
struct RobustnessParams {
  std::vector<RobustnessParameter> parameters;
};

struct RobustnessParamsResult {
  std::optional<RobustnessParams> params;       ///< Set iff `problems` is empty.
  std::vector<Problem> problems;                ///< Pointers into the parameter document.
  std::optional<JsonSyntaxError> syntax_error;  ///< The text is not JSON.
  bool ok() const { return params.has_value(); }
};

/// Reads a parameter document. Problems (every one, JSON Pointers into the document): not an
/// object; `format` missing or not kRobustnessParamsFormat; an unknown key; `parameters` not an
/// object; a parameter key that is not a JSON Pointer under "/simulation" (the other parts of the
/// task are the plan's, which stays fixed) or names one twice; a distribution that is not one of
/// {"fixed": V}, {"uniform": [lo, hi]}, {"normal": {"mean", "std", "min"?, "max"?}},
/// {"choice": [V, ...]} (lo ≤ hi finite, std ≥ 0, min ≤ max, the choice non-empty, arrays of the
/// same length). Never throws for bad input.
RobustnessParamsResult ParseRobustnessParams(const JsonValue& document);
/// The same from JSON text.
RobustnessParamsResult ParseRobustnessParams(std::string_view json_text);

/// Adds a command-line parameter "POINTER=DIST" (DIST: a distribution object as in the document,
/// or any other JSON value: a fixed value) to `params`, after the others; replaces a parameter of
/// the same pointer. Returns the problem (pointer "--param POINTER") or nothing.
std::optional<Problem> AddParameterOption(std::string_view option, RobustnessParams* params);

/// The seeds of trial `trial` of a run seeded `seed`: key = SplitMix64(seed · 2³² + trial) (the
/// 64-bit finaliser of Steele et al., proto/README.md); the simulation seed is key's low 32 bits;
/// the parameters are drawn from a std::mt19937_64 seeded with key.
struct TrialSeeds {
  std::uint64_t key = 0;
  std::uint32_t simulation_seed = 0;
};
TrialSeeds MakeTrialSeeds(std::uint32_t seed, int trial);

/// A trial's task document before validation.
struct TrialDocument {
  int trial = 0;
  std::uint32_t seed = 0;  ///< The simulation seed written at /simulation/seed (unless a parameter
                           ///< gives /simulation/seed).
  /// The sampled values: (pointer, JSON text), in the parameters' order, /simulation/seed first.
  std::vector<std::pair<std::string, std::string>> sampled;
  std::string task_json;  ///< The task document with the values written (2-space indented).
  /// Problems writing the values (a pointer through a missing array element or a non-container),
  /// each at the parameter's source and naming the parameter's pointer.
  std::vector<Problem> problems;
};

/// The task document of trial `trial`: `task_document` with /simulation/seed = the trial's
/// simulation seed, then every parameter's sampled value written at its pointer (a member missing
/// from the document takes the value of `canonical_document`, TaskToJson of the task, first, so
/// `/simulation/wind/0` works on a task that leaves the wind out; a member neither has is
/// created, and ParseTask then reports it as unknown).
TrialDocument MakeTrialDocument(const JsonValue& task_document, const JsonValue& canonical_document,
                                const RobustnessParams& params, std::uint32_t seed, int trial);

/// ParseTask's problems of a trial's document, attributed to the parameters: a problem at or
/// below a parameter's pointer (or above it) gets the parameter's source as its pointer and
/// `trial K: parameter POINTER = VALUE: <the task's message>`. Others keep theirs.
std::vector<Problem> TrialProblems(const TrialDocument& document, const RobustnessParams& params,
                                   const std::vector<Problem>& task_problems);

/// Errors over a span of a trial [m, rad]: maxima and RMS over the 100 Hz samples.
struct TrialErrors {
  double position_max_m = 0.0;
  double position_rmse_m = 0.0;
  double attitude_max_rad = 0.0;
  double attitude_rmse_rad = 0.0;
  /// The end effector's position: forward kinematics of the robot model at the reference and at
  /// the measured base pose and arm joints of the time series (other joints at their home values).
  double ee_max_m = 0.0;
  double ee_rmse_m = 0.0;
};

struct TrialStepOutcome {
  bool success = false;
  std::string message;  ///< The simulator's: what was measured, or why the step failed.
  TrialErrors errors;
};

/// One trial's outcome: what robustness.json lists per trial and a worker sends back.
struct TrialOutcome {
  int trial = 0;
  std::uint32_t seed = 0;
  std::vector<std::pair<std::string, std::string>> sampled;  ///< As TrialDocument::sampled.
  /// The simulation's status (sim::SimulationStatusName), or "crashed" (the worker process running
  /// it died).
  std::string status;
  std::string message;
  int failed_step = -1;
  /// A stable category of the failure, empty on success: "<action>_failed" (the first failed
  /// step's action: pick_failed, move_joint_failed, place_failed, release_failed, goto_failed),
  /// "diverged", "plan_failed" (the fixed plan failed: incomplete_plan), "invalid" (invalid_plan,
  /// invalid_task), "cancelled", "crashed".
  std::string failure;
  double simulated_s = 0.0;
  TrialErrors errors;  ///< Over the whole run.
  std::vector<TrialStepOutcome> steps;
  bool success() const { return status == "success"; }
};

/// The outcome of trial `document` from its simulation (`task` is the trial's task: its robot
/// model gives the end effector's kinematics).
TrialOutcome TrialOutcomeFromSimulation(const planner::Task& task, const TrialDocument& document,
                                        const sim::SimulationResult& result);
/// A trial that has no simulation (its worker died): status and failure "crashed".
TrialOutcome CrashedTrial(const TrialDocument& document, const std::string& message);

/// The outcome as one line of JSON (no '\n'), read back exactly (doubles round-trip) by
/// TrialOutcomeFromJson, which throws std::invalid_argument on a malformed line.
std::string TrialOutcomeToJson(const TrialOutcome& outcome);
TrialOutcome TrialOutcomeFromJson(std::string_view line);

/// Wilson score interval of `successes` out of `trials` at 95 % (z = 1.959963984540054):
/// (p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n); [0, 1] when trials is 0.
std::pair<double, double> WilsonInterval95(int successes, int trials);

/// p-th percentile (0 ≤ p ≤ 100) of `values` by linear interpolation between the order
/// statistics at rank p/100 · (n − 1) (numpy's default); NaN when empty. Non-finite values are
/// left out.
double Percentile(std::vector<double> values, double p);

/// What the summary needs besides the outcomes.
struct RobustnessRun {
  std::string task_name;
  std::uint32_t seed = 0;
  int trials = 0;
  RobustnessParams params;
  /// The fixed plan: its status and each step's action (the steps the summary reports).
  std::string plan_status;
  std::vector<std::string> step_actions;
  /// The command that re-runs one trial, the trial's index appended (e.g. "uamp robustness
  /// task.json --plan out/plan.json --trials 1000 --seed 1 --trial "); empty: none is written.
  std::string rerun_command;
  /// Wall clock of the trials and the number of processes (written unless include_timing is off).
  double wall_s = 0.0;
  int jobs = 1;
  bool include_timing = true;
  int indent = 2;  ///< Of robustness.json; -1: one line.
};

/// robustness.json (`uamp.robustness/1`, `run.indent`-space indented, ending in '\n') of the
/// outcomes (in trial order).
std::string RobustnessToJson(const RobustnessRun& run, const std::vector<TrialOutcome>& outcomes);
/// robustness.md: the same, readable.
std::string RobustnessMarkdown(const RobustnessRun& run, const std::vector<TrialOutcome>& outcomes);
/// SVG plots: (file name, SVG text): success per step with the Wilson intervals, and histograms of
/// the trials' position, attitude and end-effector maximum errors.
std::vector<std::pair<std::string, std::string>> RobustnessPlots(
    const RobustnessRun& run, const std::vector<TrialOutcome>& outcomes);

}  // namespace uamp::proto
