#pragma once

/// @file
/// The sampling stage of a planning step: goal configurations by whole-chain IK, then a
/// collision-free seed path from OMPL 1.5.2 on the VKC — on the constraint manifold h_chain = 0
/// (ProjectedStateSpace with the analytic chain Jacobian) when the chain is closed. The path is
/// re-validated densely before it is returned.
///
/// State space: a contiguous real vector over the VKC variables, bounded by the joint limits (the
/// base by a box around the start and the goals, SamplingOptions)
/// (continuous joints by ±2π around the start, which covers every angle from there, so no
/// wrapping is needed). Reproducibility: the goal sampler uses its own RNG seeded from
/// SamplingOptions::seed; OMPL's RNG is process-global and is seeded once per process
/// (ompl::RNG::setSeed, see SeedOmplOnce), so paths are reproducible for a fresh process with the
/// same seed and the same sequence of requests, not across requests in a long-lived server.
/// The search's budget is counted in work (state validity checks and projections), not in seconds, so that a
/// single-threaded planner (every planner here but PRM, whose roadmap grows in a second thread)
/// returns the same path on a fast, a slow or a loaded machine; the wall clock only caps it, and
/// reaching that cap is a failure of its own (kTimeout), never a different path.

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "uamp/collision/checker.h"
#include "uamp/model/ik.h"

namespace uamp::planner {

/// What the step's final configuration must achieve (besides the closed chain, if any).
struct StepGoal {
  /// Link frames to put at world poses (end-effector, held object's root), with per-axis weights.
  std::vector<PoseTarget> pose_targets;
  /// VKC variables to set (an object joint value): (variable index, value).
  std::vector<std::pair<int, double>> variable_targets;
  double position_tolerance = 0.01;     ///< [m]
  double orientation_tolerance = 0.02;  ///< [rad]
  double variable_tolerance = 0.02;     ///< [rad or m]
};

/// Work units (SamplingOptions::max_work) that stand for one second of sampling: the budget of
/// PlannerOptions::sampling_time_s (the task document's option, in seconds of a reference
/// machine) is sampling_time_s × this. RRTConnect on the bundled tasks did 330,000–410,000 work
/// units per second on the 2-core reference machine (bench/RESULTS.md), free flight and the
/// closed chain alike.
inline constexpr double kWorkPerSamplingSecond = 300000.0;

/// The wall-clock cap of a sampling budget of `work_s` seconds of work: kWallCapFactor × work_s,
/// at least kMinWallCap [s]. Only a machine (or a sanitizer build) far slower than the reference
/// reaches it.
inline constexpr double kWallCapFactor = 20.0;
inline constexpr double kMinWallCap = 30.0;

/// The work budget (SamplingOptions::max_work) of `sampling_time_s` seconds of sampling.
inline std::int64_t SamplingWork(double sampling_time_s) {
  return std::max<std::int64_t>(1, std::llround(sampling_time_s * kWorkPerSamplingSecond));
}

/// The wall-clock cap (SamplingOptions::time_limit_s) of `sampling_time_s` seconds of sampling [s].
inline double SamplingWallCap(double sampling_time_s) {
  return std::max(kMinWallCap, kWallCapFactor * sampling_time_s);
}

struct SamplingOptions {
  std::string planner = "RRTConnect";  ///< An OMPL geometric planner name (kSamplerNames).
  /// The search's budget in work units (≥ 1): OMPL stops when its state validity checks (the
  /// states of every motion check included) plus, on a closed chain, the Newton iterations of its
  /// projection onto the chain reach this count, and a path that fails the dense re-validation is
  /// searched again within the rest of it. A count, not a duration, so that the same options and
  /// seed give the same result on any machine and under any load.
  std::int64_t max_work = 300000;
  double time_limit_s = 60.0;
  std::uint32_t seed = 1;
  /// Goal configurations to find (collision-free IK solutions), and IK attempts allowed.
  int goal_samples = 6;
  int goal_attempts = 300;
  /// Run OMPL's simplifier (shortcutting + smoothing) on the found path.
  bool simplify = false;
  /// Dense re-validation step along every segment [VKC units, max-norm].
  double check_resolution = 0.005;
  /// Largest state-space segment OMPL's motion validator leaves unchecked [VKC units].
  double motion_resolution = 0.01;
  /// The base is sampled within the box around the start and the goal configurations, widened by
  /// these margins [m] and [rad] (and within its limits).
  double base_translation_margin = 1.5;
  double base_rotation_margin = M_PI / 2;
  /// Set to true from another thread to stop (the result is then kCancelled).
  const std::atomic<bool>* cancel = nullptr;
};

/// kNoPath: no path within the work budget (SamplingOptions::max_work); kTimeout: the
/// wall-clock cap (time_limit_s) ran out first.
enum class SamplingStatus { kSuccess, kInvalidStart, kNoGoal, kNoPath, kCancelled, kTimeout };
const char* SamplingStatusName(SamplingStatus status);

struct SamplingResult {
  SamplingStatus status = SamplingStatus::kNoPath;
  std::string message;            ///< Why it failed, naming the blocking constraint or pair.
  std::vector<Eigen::VectorXd> path;  ///< Start first, goal last (VKC configurations).
  std::vector<Eigen::VectorXd> goals; ///< The goal configurations found.
  double goal_time_s = 0.0;       ///< Time in IK goal sampling [s].
  double planner_time_s = 0.0;    ///< Time in OMPL (solve + simplify) [s].
  std::int64_t valid_motions = 0;
  std::int64_t invalid_motions = 0;
  std::int64_t work = 0;  ///< Work units used (SamplingOptions::max_work).
  bool simplified = false;
};

/// Collision-free goal configurations near `start` (closest first, by weighted distance), by IK
/// from seeded perturbations of the start. Uses `rng_seed`; never throws.
std::vector<Eigen::VectorXd> SampleGoalConfigurations(const ConfigurationChecker& checker,
                                                      const Eigen::VectorXd& start,
                                                      const StepGoal& goal, int count,
                                                      int attempts, std::uint32_t rng_seed,
                                                      std::string* why_none = nullptr);

/// Does configuration x meet the goal (within its tolerances)?
bool GoalReached(const Vkc& vkc, const StepGoal& goal, const Eigen::VectorXd& x,
                 double* error = nullptr);

/// The sampling stage: IK goals, OMPL path, dense re-validation. Never throws: failures are a
/// status with a message.
SamplingResult PlanSeedPath(const ConfigurationChecker& checker, const Eigen::VectorXd& start,
                            const StepGoal& goal, const SamplingOptions& options);

/// The first invalid configuration on the straight segments of `path`, checked every
/// `resolution` (max-norm), or -1 when all is valid; `where` receives that configuration.
int FirstInvalidSegment(const ConfigurationChecker& checker,
                        const std::vector<Eigen::VectorXd>& path, double resolution,
                        Eigen::VectorXd* where = nullptr);

/// Seeds OMPL's process-global RNG once, before its first use (later calls do nothing).
void SeedOmplOnce(std::uint32_t seed);

/// Re-seeds OMPL's process-global seed generator now, whether or not it was used: every OMPL
/// generator created afterwards (each planning request creates its own) follows from `seed`. For
/// benchmark runs that must not depend on what the process planned before; not thread-safe with
/// respect to planning running concurrently in other threads.
void ReseedOmpl(std::uint32_t seed);

}  // namespace uamp::planner
