#pragma once

/// @file
/// Control allocation: from the commanded body wrench u = [force; torque about O] (B's axes) to
/// every generator's thrust T_i, tilt α_i and twist β_i. Three methods (control/README.md has the
/// design, the formulas and what each does when its constraints cannot all hold):
///   - kPseudoInverse: F = A⁺u (minimum Σ T_i²), then clamped into the limits. The baseline.
///   - kNullspace (after Su et al., RA-L 2021): Gauss–Newton steps on (T, α, β) inside the rate
///     and position limits, then the exactness projection F ← F + A⁺(u − A F).
///   - kDownwashAware (after Su et al., IROS 2022): minimum total thrust with the wrench exact,
///     thrust in [T_min, T_max], gimbal limits, and no generator's airflow cylinder hitting another
///     generator; sequential QP in the 6-D nullspace of A with a hand-written active-set solver.
/// The allocator is immutable (share it between threads); the workspace holds the previous solution
/// (warm start, α unwrapping, rate limits) and all scratch memory: Allocate() never allocates.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "uamp/control/platform.h"

namespace uamp::control {

enum class AllocationMethod { kPseudoInverse, kNullspace, kDownwashAware };

/// "pseudo_inverse", "nullspace", "downwash_aware".
const char* AllocationMethodName(AllocationMethod method);

enum class AllocationStatus {
  /// The wrench is reproduced (relative error ≤ 1e-9) and every constraint the method knows holds.
  kExact,
  /// Wrench exact and limits kept, but some generator's flow hits another generator: the downwash
  /// constraints cannot all hold together with the exact wrench (or the method ignores downwash).
  kDownwashViolated,
  /// kNullspace only: the wrench is exact, but reaching it moved some actuator faster than its
  /// rate limit (see rate_excess).
  kRateExceeded,
  /// The wrench is not reachable within the thrust and gimbal limits: a reduced wrench was
  /// produced (kDownwashAware: torque scaled first, then force; others: per-generator clamping).
  kSaturated,
};

/// "exact", "downwash_violated", "rate_exceeded", "saturated".
const char* AllocationStatusName(AllocationStatus status);

/// One generator's actuator command.
struct GeneratorCommand {
  double thrust = 0.0;  ///< T_i [N], along the rotor's z axis.
  double alpha = 0.0;   ///< Tilt α_i [rad] (joint gen<i>_tilt).
  double beta = 0.0;    ///< Twist β_i [rad] (joint gen<i>_twist).
};

using GeneratorCommands = std::array<GeneratorCommand, kNumGenerators>;

struct AllocationOptions {
  AllocationMethod method = AllocationMethod::kDownwashAware;

  // --- kDownwashAware.
  /// Extra half-angle [rad] the solver keeps between each flow and each forbidden cone, on top of
  /// asin(r / ‖d_i − d_j‖): robustness to actuator tracking error.
  double downwash_margin = 1.0 * M_PI / 180.0;
  /// w [1/N] in Σ T_i + (w/2) Σ T_i²: makes the minimiser unique (equal sharing when the total
  /// thrust alone does not decide) at a documented cost in total thrust.
  double thrust_regularisation = 0.01;
  /// ε [N] in T_i ≈ √(‖f_i‖² + ε²): smooths the kink of ‖f_i‖ at zero thrust.
  double thrust_smoothing = 0.05;
  /// Keep the warm-started local solution unless another start is cheaper by this much [N]
  /// (hysteresis against jumps between local minima in closed loop).
  double switch_margin = 0.02;
  /// Closed-loop smoothing of the internal forces [s]: each call after the first adds
  /// (κ/2)‖N(z − z_prev)‖² with κ = smoothing_time_s / dt [1/N] to the objective, so the
  /// distribution of the forces among the generators (the nullspace part, which does not change the
  /// wrench) moves from the previous solution only as fast as the thrust saving pays for. Without it,
  /// near an active downwash cone the minimum jumps between sides of the cone faster than gimbals
  /// can swing (the inverted flight of the light-bulb task diverged so). 0 disables it.
  double smoothing_time_s = 0.2;
  int max_sqp_iterations = 40;
  /// Extra starts that pass an active downwash cone on another side (0 disables the search).
  int max_alternative_starts = 3;

  // --- kNullspace.
  /// Weights of the wrench residual [1/N², 1/(N·m)²] in the linearised least-squares step.
  Vector6d wrench_weights = (Vector6d() << 1.0, 1.0, 1.0, 25.0, 25.0, 25.0).finished() * 1e4;
  /// Weight of moving towards the pseudo-inverse configuration, relative to the actuator-change
  /// regularisation (uses the nullspace freedom).
  double preference_weight = 0.05;
  int gauss_newton_iterations = 3;
};

struct AllocationResult {
  GeneratorCommands commands;
  Vector6d wrench_requested = Vector6d::Zero();  ///< u [N, N·m] in B.
  Vector6d wrench_achieved = Vector6d::Zero();   ///< A F(commands) [N, N·m] in B.
  AllocationStatus status = AllocationStatus::kExact;
  double total_thrust = 0.0;  ///< Σ T_i [N].
  /// min over generators i with T_i > 0 and j ≠ i of (angle between f_i and d_i − d_j) minus the
  /// cone half-angle asin(r/‖d_i − d_j‖) [rad]. ≥ 0: every flow misses every other generator.
  double downwash_clearance = 0.0;
  /// max over actuators of |change| / (rate · dt) − 1: ≤ 0 when every rate limit held.
  double rate_excess = 0.0;
  /// kSaturated with kDownwashAware: the produced wrench is [s_f u_f; s_τ u_τ].
  double force_scale = 1.0;
  double torque_scale = 1.0;
  int iterations = 0;  ///< SQP or Gauss–Newton iterations (all starts).
};

/// Scratch memory and the previous solution. Create with ControlAllocator::MakeWorkspace(); one per
/// control loop (not thread-safe).
class AllocationWorkspace {
 public:
  AllocationWorkspace();
  ~AllocationWorkspace();
  AllocationWorkspace(AllocationWorkspace&&) noexcept;
  AllocationWorkspace& operator=(AllocationWorkspace&&) noexcept;
  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class ControlAllocator {
 public:
  /// Throws std::invalid_argument on bad options (non-positive weights, negative margins, or a
  /// downwash radius that makes a cone cover a half-space).
  explicit ControlAllocator(const PlatformModel& platform, const AllocationOptions& options = {});

  AllocationWorkspace MakeWorkspace() const;

  /// Allocates u_B (B's axes; torque about O). dt [s] > 0 is the time since the previous call (rate
  /// limits). The first call after MakeWorkspace()/Reset() starts from the pseudo-inverse solution.
  /// Never allocates; never throws for finite input (a non-finite wrench is an invariant violation).
  void Allocate(const Vector6d& u_B, double dt, AllocationWorkspace* workspace,
                AllocationResult* result) const;

  /// Forgets the previous solution.
  void Reset(AllocationWorkspace* workspace) const;
  /// Replaces the previous solution by a measured actuator state (e.g. the gimbal encoders): the
  /// next call's rate limits and warm start begin there. Angles outside the limits are clamped.
  void SetActuatorState(const GeneratorCommands& measured, AllocationWorkspace* workspace) const;

  const PlatformModel& platform() const { return platform_; }
  const AllocationOptions& options() const { return options_; }
  const Eigen::Matrix<double, 6, 12>& allocation_matrix() const { return A_; }
  /// A⁺ (12 × 6) and an orthonormal basis of A's nullspace (12 × 6).
  const Eigen::Matrix<double, 12, 6>& pseudo_inverse() const { return A_pinv_; }
  const Eigen::Matrix<double, 12, 6>& nullspace() const { return N_; }
  /// Half-angle [rad] of the cone of directions of f_i whose flow hits generator j (i ≠ j), without
  /// the margin; its axis is d_i − d_j.
  double DownwashHalfAngle(int i, int j) const;

  struct Cone {
    Eigen::Vector3d axis_A = Eigen::Vector3d::UnitX();  ///< Unit axis in the arm frame A_i.
    double half_angle = 0.0;  ///< [rad] as the solver uses it (margin included for downwash).
    double true_half_angle = 0.0;  ///< [rad] without margin.
    double cos_half_angle = 1.0;   ///< cos and sin of half_angle.
    double sin_half_angle = 0.0;
    int category = 0;         ///< 1: gimbal twist limit, 2: downwash.
    int other = -1;           ///< The generator hit (downwash cones).
  };
  /// The forbidden direction cones of generator i (downwash and twist limits), in A_i.
  const std::vector<Cone>& cones(int i) const { return cones_.at(i); }

 private:
  PlatformModel platform_;
  AllocationOptions options_;
  Eigen::Matrix<double, 6, 12> A_;
  Eigen::Matrix<double, 12, 6> A_pinv_;
  Eigen::Matrix<double, 12, 6> N_;
  std::array<std::vector<Cone>, kNumGenerators> cones_;
  std::array<std::array<double, kNumGenerators>, kNumGenerators> downwash_half_angle_{};
};

}  // namespace uamp::control
