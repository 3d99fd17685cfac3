#pragma once

/// @file
/// Planner-quality benchmarks (`uamp bench`): problems, planner configurations, one run of a
/// configuration on a problem, and the statistics of many runs. Values only: the documents (OMPL
/// logs, summaries, plots) are written by proto/benchmark_report.h, processes and files by the CLI.
///
/// A problem is one step of a task from a fixed world state: a task is planned once with its own
/// options (PlanTask, capturing the state each step starts from), then every reached step is a
/// problem of its own. Variants perturb a task (ranges in PerturbationRanges); clutter problems
/// are free flights of the bundled UAM through walls with windows and groves of pillars.
///
/// Determinism: problems depend only on the tasks and the seed. A run reseeds OMPL (ReseedOmpl)
/// and the task planner from its run seed, so a configuration whose planner stops at its first
/// solution (RRTConnect, KPIECE1 — not the anytime RRT*, BIT*, nor PRM, which grows its roadmap
/// in a second thread until time runs out) gives the same result for the same seed with the
/// simplifier; with NLopt only when the optimisation stage converges before its wall-clock limit
/// (OptimizationOptions::time_limit_s). Reported times are wall-clock.
///
/// The library `uamp::bench_suite` (bench/suite/) sits above the planner and links it; its types
/// stay in the planner's namespace, beside the Task and PlanResult they are made of.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/model/world.h"

namespace uamp::planner {

/// One configuration of the planner: sampler × refinement × model.
struct BenchmarkConfiguration {
  std::string sampler = "RRTConnect";  ///< One of kSamplerNames.
  /// "simplifier": OMPL's path simplifier alone (optimizer "none"); "nlopt": simplifier then the
  /// NLopt stage (SLSQP).
  std::string refinement = "nlopt";
  std::string model = "vkc";  ///< "vkc" or "decoupled" (PlannerOptions::mode).
  /// "<model>_<sampler>_<refinement>", e.g. "vkc_RRTConnect_nlopt" (the OMPL log's planner name).
  std::string Name() const { return model + "_" + sampler + "_" + refinement; }
};

inline constexpr std::array<std::string_view, 5> kBenchmarkSamplers = {
    "RRTConnect", "RRTstar", "BITstar", "PRM", "KPIECE1"};
inline constexpr std::array<std::string_view, 2> kBenchmarkRefinements = {"simplifier", "nlopt"};
inline constexpr std::array<std::string_view, 2> kBenchmarkModels = {"vkc", "decoupled"};

/// The cross product samplers × refinements × models, models outermost, then samplers.
std::vector<BenchmarkConfiguration> BenchmarkConfigurations(
    const std::vector<std::string>& samplers, const std::vector<std::string>& refinements,
    const std::vector<std::string>& models);

/// One step of a task from a fixed world state.
struct BenchmarkProblem {
  std::string name;         ///< Unique in a suite, e.g. "cabinet/01_move_joint", "clutter/window".
  std::string family;       ///< "task", "variant" or "clutter".
  std::string description;  ///< What it is and, for generated problems, the drawn values.
  Task task;
  int step = 0;
  WorldState start;  ///< The world state the step starts from.
};

/// Ranges of the randomised variants of a task, drawn uniformly in ±range.
struct PerturbationRanges {
  /// The whole scene (every object and every world-frame goal of the steps) moves rigidly: the
  /// robot starts somewhere else relative to it.
  double scene_translation_m = 0.10;  ///< In x and y.
  double scene_yaw_rad = 0.15;
  /// The robot's start pose, on top of that.
  double start_translation_m = 0.20;  ///< In x and y; z by half of it.
  double start_yaw_rad = 0.30;
  /// Free movable objects (no joints: what a pick lifts) move on their support.
  double object_translation_m = 0.03;  ///< In x and y.
  double object_yaw_rad = 0.30;
  /// Extra box obstacles on the floor, 0.1–0.3 m wide, 0.3–1.2 m high, 0.6–1.6 m from the
  /// robot's start in a random direction, at least 0.45 m from every object and every goal.
  int extra_obstacles = 2;
};

/// A randomised variant of `task` (drawn from `seed`); `description` receives the drawn values.
/// Pure: the same task and seed give the same variant.
Task PerturbTask(const Task& task, std::uint32_t seed, const PerturbationRanges& ranges,
                 std::string* description);

/// The clutter scenes of the sampling tests as scene objects (the floor included): a wall at x = 0
/// with a 0.9 × 0.9 m window centred at (y, z) = (window_y, window_z); a grove of pillars
/// (radius 0.1 m, 2.5 m high) at the given (x, y) positions.
std::vector<SceneObject> WindowScene(double window_y = 1.0, double window_z = 1.05);
std::vector<SceneObject> GroveScene();  ///< Staggered rows at x = −0.7, 0, 0.7 (8 pillars).
std::vector<SceneObject> PillarGrove(const std::vector<Eigen::Vector2d>& p_W_pillars);

/// A free-flight task: `robot` at X_WB_start (arm at home), one goto step to the base pose
/// X_WB_goal, in `scene`.
Task FreeFlightTask(const RobotSpec& robot, std::vector<SceneObject> scene,
                    const Eigen::Vector3d& p_W_start, const Eigen::Vector3d& p_W_goal,
                    const std::string& name);

/// Plans `task` once with its own options (OMPL reseeded from its seed) and makes one problem per
/// step that was reached (its
/// start state is known): a failing step is a problem, the steps after it are not (`note` then
/// says why). Names are "<name>/<index>_<action>".
std::vector<BenchmarkProblem> StepProblems(const Task& task, const std::string& name,
                                           const std::string& family, std::string* note);

/// Status of a run, in the order of OMPL's status enum (the log's `status ENUM`).
enum class BenchmarkStatus {
  kUnknown = 0,       ///< The planner failed for another reason (collision, invalid task, …).
  kInvalidStart = 1,
  kInvalidGoal = 2,   ///< No valid configuration reaches the goal.
  kUnrecognizedGoal = 3,
  kTimeout = 4,       ///< No path within the time budget.
  kApproximate = 5,
  kExact = 6,
  kCrash = 7,         ///< An exception or a crash of the process running it.
};
/// OMPL's names: "Unknown status", …, "Exact solution", "Crash".
const char* BenchmarkStatusName(BenchmarkStatus status);

/// The numbers of one run (plain data, so that a child process can send them as bytes).
struct BenchmarkNumbers {
  BenchmarkStatus status = BenchmarkStatus::kUnknown;
  bool solved = false;
  double time_s = 0.0;               ///< Wall time of the step's planning [s].
  double cpu_time_s = 0.0;           ///< CPU time of the process during the run [s].
  double sampling_time_s = 0.0;      ///< IK goals + OMPL [s].
  double optimization_time_s = 0.0;  ///< NLopt [s].
  double memory_mb = 0.0;            ///< Peak resident memory of the process [MB] (0: unknown).
  double seed_length = 0.0;          ///< Before optimisation (OMPL + simplifier) [mixed m, rad].
  double seed_smoothness = 0.0;
  double length = 0.0;               ///< Of the returned path (after optimisation, if any).
  double smoothness = 0.0;
  double base_length_m = 0.0;
  double arm_length_rad = 0.0;
  double min_clearance_m = 0.0;   ///< To the scene (StepMetrics::min_obstacle_clearance_m) [m].
  double mean_clearance_m = 0.0;  ///< To the scene, mean over waypoints [m].
  double min_any_clearance_m = 0.0;  ///< Over every checked pair, self pairs included [m].
  double max_chain_error = 0.0;
  double goal_error = 0.0;
  double duration_s = 0.0;           ///< Of the timed trajectory [s].
  double valid_segment_fraction = 0.0;  ///< OMPL's motion checks that passed (NaN: none made).
  int waypoints = 0;
  int retries = 0;
  int sampled_segments = 0;
  bool optimized = false;  ///< The NLopt answer was kept (not the seed).
};

struct BenchmarkRun {
  BenchmarkNumbers numbers;
  std::string plan_status;  ///< PlanStatusName, or "crash".
  std::string message;      ///< Why it failed (the planner's message); empty on success.
};

/// Runs configuration `configuration` once on `problem`: the task's planner options with the
/// configuration's sampler, optimizer ("none", or the default kDefaultOptimizer for "nlopt") and mode, `seed` for the planner and
/// OMPL (ReseedOmpl), `sampling_time_s` per sampled segment. Never throws: an exception is a
/// kCrash run with its message. memory_mb is left 0 (the caller measures the process).
BenchmarkRun RunBenchmark(const BenchmarkProblem& problem,
                          const BenchmarkConfiguration& configuration, std::uint32_t seed,
                          double sampling_time_s);

/// The seed of run `run` of problem `problem` in a suite seeded with `suite_seed`; the same for
/// every configuration, so configurations are compared on the same draws.
std::uint32_t RunSeed(std::uint32_t suite_seed, int problem, int run);

/// Order statistics of a sample (NaN for an empty one): median, and the p-quantile by linear
/// interpolation between order statistics.
double Median(std::vector<double> values);
double Quantile(std::vector<double> values, double p);

/// Aggregates of one configuration over a set of runs (all problems, or one).
struct BenchmarkStatistics {
  int runs = 0;
  int solved = 0;
  int crashed = 0;
  double success_rate = 0.0;
  double median_time_s = 0.0;  ///< Over every run (a failing run counts with its time).
  double p90_time_s = 0.0;
  double median_cpu_time_s = 0.0;  ///< CPU time, over every run.
  double p90_cpu_time_s = 0.0;
  int optimized = 0;  ///< Solved runs whose NLopt answer was kept (not the seed).
  double median_sampling_time_s = 0.0;
  double median_optimization_time_s = 0.0;
  /// Over solved runs only (NaN when none).
  double median_seed_length = 0.0;
  double median_length = 0.0;
  double p90_length = 0.0;
  double median_smoothness = 0.0;
  double median_min_clearance_m = 0.0;
  double median_mean_clearance_m = 0.0;
  double max_chain_error = 0.0;
  double max_goal_error = 0.0;
  /// The most frequent failure message and how many runs had it.
  std::string top_failure;
  int top_failure_count = 0;
};
BenchmarkStatistics Summarize(const std::vector<const BenchmarkRun*>& runs);

/// The median over paired runs (same problem, same run index, both solved) of a / b for a
/// metric, and the number of pairs. NaN when there are none.
struct PairedRatio {
  double median = 0.0;
  int pairs = 0;
};
enum class BenchmarkMetric { kTime, kCpuTime, kLength, kSmoothness, kMeanClearance };
PairedRatio PairedMedianRatio(const std::vector<const BenchmarkRun*>& a,
                              const std::vector<const BenchmarkRun*>& b, BenchmarkMetric metric);

/// One whole-task run: a bundled task planned from start to end with one configuration and then,
/// when planned, flown in the closed-loop simulation. The planner fills the planning part
/// (ConfigureTaskRun), the caller that owns the simulator the rest. Plain numbers (the run is
/// made in a child process and copied back as bytes). NaN: not measured.
struct TaskRunNumbers {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool planned = false;
  bool crashed = false;
  double planning_time_s = kNaN;       ///< Wall.
  double cpu_time_s = kNaN;            ///< Of the run's process (planning and simulation).
  double path_length = kNaN;           ///< Sum over steps (VKC configuration space).
  double duration_s = kNaN;            ///< Of the planned trajectory.
  int steps = 0;
  bool simulated = false;              ///< The simulation ran (the plan was complete).
  bool physical_success = false;       ///< Every step physically succeeded.
  int steps_succeeded = 0;             ///< Physically.
  double position_rmse_m = kNaN;       ///< Over the whole flight (true state vs reference).
  double attitude_rmse_rad = kNaN;
  double worst_step_position_rmse_m = kNaN;
  double worst_step_attitude_rmse_rad = kNaN;
  double real_time_factor = kNaN;      ///< Simulated seconds per wall second.
  double memory_mb = 0.0;              ///< Peak RSS of the run's process (the caller measures).
};
struct TaskRun {
  TaskRunNumbers numbers;
  std::string status;   ///< The plan's status, then the simulation's ("success", "step_failed", ...).
  std::string message;  ///< Why it failed; empty on success.
};

/// The task with configuration `configuration` and seed `seed` applied, as RunBenchmark applies
/// them to a step (the caller plans it with PlanTask after ReseedOmpl(seed)); the sampling budget
/// per segment too when `sampling_time_s` > 0 (else the task's own is kept).
Task ConfigureTaskRun(const Task& task, const BenchmarkConfiguration& configuration,
                      std::uint32_t seed, double sampling_time_s);

/// Aggregates of whole-task runs (one task and configuration, or several).
struct TaskRunStatistics {
  int runs = 0;
  int planned = 0;
  int physically_succeeded = 0;
  int crashed = 0;
  double median_planning_time_s = 0.0;    ///< Over planned runs (NaN when none).
  double median_path_length = 0.0;
  /// Over simulated runs (NaN when none).
  double median_position_rmse_m = 0.0;
  double median_attitude_rmse_rad = 0.0;
  double max_step_position_rmse_m = 0.0;  ///< The worst step of any run.
  double max_step_attitude_rmse_rad = 0.0;
  double median_real_time_factor = 0.0;
  std::string top_failure;  ///< The most frequent failure message and how many runs had it.
  int top_failure_count = 0;
};
TaskRunStatistics SummarizeTaskRuns(const std::vector<const TaskRun*>& runs);

/// Everything a suite measured: runs[problem][configuration][run].
struct BenchmarkResults {
  std::string suite;
  std::uint32_t seed = 1;
  int runs_per_configuration = 0;
  double sampling_time_s = 0.0;  ///< OMPL's budget per sampled segment [s].
  std::string command;           ///< How it was started.
  std::string host;
  std::string cpu;
  std::string date;              ///< Start, "YYYY-MM-DD HH:MM:SS" UTC.
  double total_time_s = 0.0;
  std::vector<BenchmarkProblem> problems;
  std::vector<BenchmarkConfiguration> configurations;
  std::vector<std::vector<std::vector<BenchmarkRun>>> runs;
  std::vector<double> problem_time_s;  ///< Wall time spent on each problem [s].
  std::vector<std::string> notes;      ///< Tasks that could not be fully turned into problems.
  /// Whole-task closed-loop runs: task_runs[task][configuration][run] (empty when not run).
  std::vector<std::string> task_names;
  std::vector<BenchmarkConfiguration> task_configurations;
  std::vector<std::vector<std::vector<TaskRun>>> task_runs;
};

/// The runs of configuration `c` over every problem (problem-major, then run index).
std::vector<const BenchmarkRun*> ConfigurationRuns(const BenchmarkResults& results, int c);

}  // namespace uamp::planner
