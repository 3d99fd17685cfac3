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

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "uamp/planner/checker.h"
#include "uamp/planner/ik.h"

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

struct SamplingOptions {
  std::string planner = "RRTConnect";  ///< An OMPL geometric planner name (kSamplerNames).
  double time_s = 1.0;                 ///< OMPL's time budget [s].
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

enum class SamplingStatus { kSuccess, kInvalidStart, kNoGoal, kNoPath, kCancelled };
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
