#pragma once

/// @file
/// Trajectory optimisation of one planning step (NLopt), after the sampling stage's seed path.
///
/// The problem (shared notes vkc.md), over waypoints x_0 … x_{T−1} of the VKC, x_0 fixed to the
/// current state, decision variables z = [x_1; …; x_{T−1}] ((T−1)·n values):
///   min  w_v Σ_t ‖D (x_{t+1} − x_t)‖² + w_a Σ_t ‖D (x_{t+1} − 2 x_t + x_{t−1})‖²
///   s.t. h_chain(x_t) = 0                         t = 1 … T−1 (closed chains; weighted axes only)
///        goal at x_{T−1}: ‖e_p‖ ≤ s·tol_p, ‖e_r‖ ≤ s·tol_r per pose target,
///                         v − s·tol_v ≤ x_{T−1,i} ≤ v + s·tol_v per variable target (bounds)
///        x_min ≤ x_t ≤ x_max                       (bounds)
///        ‖x_{t+1} − x_t‖∞ ≤ ẋ_max, ‖x_{t+1} − 2x_t + x_{t−1}‖∞ ≤ ẍ_max
///        Σ_pairs (|d_act − d_pair(x_t)|⁺)² ≤ (d_act − d_opt)²   t = 1 … T−1
/// where D = diag(variable weights), s = goal_tolerance_fraction, d_opt = safety distance +
/// clearance margin and d_act = d_opt + collision band. The clearance constraint is the squared
/// form of the hinge sum Σ|d_safe − d|⁺ ≤ ξ: it is C¹ (NLopt's quasi-Newton methods need that),
/// it reduces exactly to d ≥ d_opt when one pair is in the band, and it is conservative when
/// several are. Every inequality row has the form c = (v² − r²)/(2r) for a quantity v (error norm,
/// step, penetration into the band) and its limit r: in the quantity's units, with a gradient of
/// unit length in v at the boundary, so that rows and objective are comparably scaled.
///
/// After every solve the result is re-checked independently — chain error, goal, bounds, step
/// limits, and collisions densely between waypoints — and an infeasible optimum is replaced by the
/// best feasible candidate (the best feasible iterate seen, else the resampled seed, else the
/// seed as given), which the result says.

#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uamp/planner/ik.h"
#include "uamp/planner/kinematics.h"
#include "uamp/planner/model.h"
#include "uamp/planner/vkc.h"

namespace uamp::planner {

/// The optimiser of the trajectory stage. kNone skips the stage (the seed is returned as given).
enum class OptimizerAlgorithm { kNone, kSlsqp, kAuglag, kCcsaq };

/// "none", "SLSQP", "AUGLAG", "CCSAQ".
const char* OptimizerAlgorithmName(OptimizerAlgorithm algorithm);
/// Every valid name, in the order of the enum.
std::vector<std::string> OptimizerAlgorithmNames();
/// Parses a name (case-sensitive, as listed by OptimizerAlgorithmNames). Throws
/// std::invalid_argument naming the bad value and listing the valid ones.
OptimizerAlgorithm ParseOptimizerAlgorithm(const std::string& name);

/// AUGLAG's subsidiary solver. kLbfgs: every constraint goes into the augmented Lagrangian and
/// L-BFGS minimises it within the bounds. kSlsqp, kCcsaq: only the equalities (the closed chain)
/// go into the Lagrangian; the subsidiary solver handles the inequalities itself (AUGLAG_EQ).
enum class AuglagLocalAlgorithm { kLbfgs, kSlsqp, kCcsaq };

/// Options of the optimisation stage. Units: m, rad; "per step" = between consecutive waypoints.
struct OptimizationOptions {
  /// The optimiser; the default is the fastest reliable one on the bundled steps (see the
  /// measurements in bench/planner/optimization_benchmark.cpp).
  OptimizerAlgorithm algorithm = OptimizerAlgorithm::kAuglag;
  /// The subsidiary solver when algorithm is kAuglag.
  AuglagLocalAlgorithm auglag_local = AuglagLocalAlgorithm::kLbfgs;
  /// T, the number of waypoints including the fixed start (≥ 3).
  int waypoints = 30;
  /// w_v, weight of the squared first differences (travel).
  double velocity_weight = 5.0;
  /// w_a, weight of the squared second differences (smoothness).
  double acceleration_weight = 5.0;
  /// Per-variable weights D of both sums and of the arc length used for resampling (size n, all
  /// > 0); empty = all 1.
  Eigen::VectorXd variable_weights;
  /// Clearance every configuration of the result keeps from the scene and between the chain's own
  /// links [m] (checked densely, between waypoints too).
  double safety_distance = 0.01;
  /// Extra clearance the optimiser aims for at the waypoints [m], so that the straight motion
  /// between two waypoints also keeps the safety distance.
  double clearance_margin = 0.005;
  /// Width of the band beyond the aimed-for clearance in which collision pairs enter the
  /// constraint [m]; pairs farther away are not queried.
  double collision_band = 0.05;
  /// s: the optimiser aims for s × the goal's tolerances (0 < s ≤ 1); the re-check uses the full
  /// tolerances.
  double goal_tolerance_fraction = 0.5;
  /// Largest closed-chain error the result may have at any waypoint [m or rad], per weighted
  /// component.
  double max_chain_error = 1e-4;
  /// Chain-constraint tolerance passed to NLopt [m or rad] (must be < max_chain_error).
  double chain_tolerance = 1e-5;
  /// ẋ_max, the largest ‖Δx‖∞ per step [m or rad]; 0 = automatic: twice the resampled seed's
  /// largest step (at least 0.01).
  double max_step = 0.0;
  /// ẍ_max, the largest ‖Δ²x‖∞ per step [m or rad]; 0 = automatic: the automatic ẋ_max.
  double max_step_change = 0.0;
  /// Objective and gradient evaluations NLopt may use (≥ 1).
  int max_evaluations = 500;
  /// Wall-clock limit of the NLopt solve [s] (> 0); the re-check comes on top.
  double time_limit_s = 1.0;
  /// Relative tolerance on the objective that ends the solve (1e-4 ends within ~0.05 % of the
  /// optimum on the bundled steps with half the evaluations of 1e-6).
  double objective_tolerance = 1e-4;
  /// Resolution of the dense re-check along each segment [m or rad, ∞-norm].
  double check_resolution = 0.01;
};

/// Problems with the options (empty when they are valid), each a sentence naming the field.
/// `num_positions` is the chain's n, for the size of variable_weights.
std::vector<std::string> ValidateOptimizationOptions(const OptimizationOptions& options,
                                                     int num_positions);

/// The path resampled to `num_waypoints` (≥ 2) points equally spaced in arc length along the
/// polyline, arc length measured as ‖D Δx‖₂ with D = diag(weights) (empty = all 1). The first and
/// last points are kept exactly. A path of one point, or of zero length, gives copies of its
/// first point. Throws std::invalid_argument for an empty path, points of different sizes, fewer
/// than 2 waypoints or weights of the wrong size.
std::vector<Eigen::VectorXd> ResampleByArcLength(const std::vector<Eigen::VectorXd>& path,
                                                 int num_waypoints,
                                                 const Eigen::VectorXd& weights = {});

/// Σ ‖D Δx_t‖₂ (empty weights = all 1).
double PathLength(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& weights = {});
/// Σ ‖D Δ²x_t‖₂², the sum of squared second differences (empty weights = all 1).
double PathSmoothness(const std::vector<Eigen::VectorXd>& path,
                      const Eigen::VectorXd& weights = {});

/// Goal of the step, at the last waypoint (the fields of the sampling stage's StepGoal).
struct TrajectoryGoal {
  std::vector<PoseTarget> pose_targets;
  /// (VKC variable index, value) pairs.
  std::vector<std::pair<int, double>> variable_targets;
  double position_tolerance = 0.01;     ///< ‖weighted position error‖ [m]
  double orientation_tolerance = 0.02;  ///< ‖weighted rotation-vector error‖ [rad]
  double variable_tolerance = 0.02;     ///< |x_i − v| [m or rad]
};

/// Signed distances of the chain's collision pairs (chain–scene and chain–chain) near one
/// configuration, with their gradients. Implementations keep their own workspace: one instance
/// per problem, not thread-safe.
class ClearanceFunction {
 public:
  virtual ~ClearanceFunction() = default;
  /// For configuration x with forward kinematics `kinematics` (of the chain's model): appends the
  /// signed distance [m] of every pair closer than `max_distance` to `distances`, and d distance/dx
  /// (n values per pair, pair after pair) to `gradients`. Must not throw.
  virtual void Calc(const Eigen::Ref<const Eigen::VectorXd>& x, const KinematicsData& kinematics,
                    double max_distance, std::vector<double>* distances,
                    std::vector<double>* gradients) = 0;
};

/// Row-major dense matrix, NLopt's layout for constraint Jacobians (grad[i·N + j]).
using RowMajorMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// One velocity or acceleration limit row of the problem.
struct StepLimitRow {
  enum class Kind { kVelocity, kAcceleration };
  Kind kind = Kind::kVelocity;
  int step = 0;      ///< Velocity: between x_step and x_{step+1}; acceleration: centred on x_step.
  int variable = 0;  ///< Index in x.
};

/// The nonlinear program of one step: objective, constraints and their analytic gradients, in the
/// scaled form NLopt sees. Evaluations at the same z share one cache (forward kinematics, chain
/// residuals and distances are recomputed only for waypoints that changed). Not thread-safe; the
/// model, chain, goal and clearance function must outlive it.
class TrajectoryProblem {
 public:
  /// `start` is x_0 (size n). `max_step` and `max_step_change` are ẋ_max and ẍ_max (> 0; +∞ =
  /// none). `clearance` may be null (no collision constraint). Options must be valid.
  TrajectoryProblem(const Model& model, std::optional<ClosedChain> chain, TrajectoryGoal goal,
                    const Eigen::Ref<const Eigen::VectorXd>& start,
                    const OptimizationOptions& options, ClearanceFunction* clearance,
                    double max_step, double max_step_change);
  ~TrajectoryProblem();
  TrajectoryProblem(const TrajectoryProblem&) = delete;
  TrajectoryProblem& operator=(const TrajectoryProblem&) = delete;

  int num_waypoints() const { return num_waypoints_; }
  int num_positions() const { return n_; }
  /// (T−1)·n.
  int num_variables() const { return (num_waypoints_ - 1) * n_; }
  const Eigen::VectorXd& start() const { return start_; }

  /// z from a path of T waypoints (the first is dropped: it is the fixed start).
  Eigen::VectorXd Pack(const std::vector<Eigen::VectorXd>& path) const;
  /// The path of T waypoints of z (x_0 = start).
  std::vector<Eigen::VectorXd> Unpack(const Eigen::Ref<const Eigen::VectorXd>& z) const;

  /// Bounds of z (the chain's joint limits, repeated).
  const Eigen::VectorXd& lower_bounds() const { return lower_; }
  const Eigen::VectorXd& upper_bounds() const { return upper_; }

  /// The objective; `gradient` (size num_variables, or size 0 to skip) receives its gradient.
  double Objective(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> gradient);

  /// Equality constraints c(z) = 0 (the closed chain's weighted residual, per waypoint t ≥ 1).
  int num_equality_constraints() const;
  /// Fills c (size num_equality_constraints) and, unless it is 0 × 0, the Jacobian
  /// (num_equality_constraints × num_variables).
  void EqualityConstraints(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> c,
                           Eigen::Ref<RowMajorMatrixXd> jacobian);
  /// Inequality constraints c(z) ≤ 0: goal rows, then one clearance row per waypoint t ≥ 1 (when
  /// there is a clearance function), then the enabled step-limit rows.
  int num_inequality_constraints() const;
  void InequalityConstraints(const Eigen::Ref<const Eigen::VectorXd>& z,
                             Eigen::Ref<Eigen::VectorXd> c, Eigen::Ref<RowMajorMatrixXd> jacobian);
  /// A readable name of an equality or inequality row, for messages ("chain t=4 rz", "goal 0
  /// position", "clearance t=7", "velocity t=3 x[5]").
  std::string EqualityName(int row) const;
  std::string InequalityName(int row) const;
  /// NLopt tolerances of each row (in the rows' scaled units).
  Eigen::VectorXd EqualityTolerances() const;
  Eigen::VectorXd InequalityTolerances() const;

  /// The step-limit rows in the problem. None are enabled at first: the solver adds the rows a
  /// solution violates and solves again (constraint generation), since the limits are rarely
  /// active and each row costs SLSQP dearly.
  const std::vector<StepLimitRow>& step_limit_rows() const { return step_rows_; }
  /// Enables every row whose limit z violates or nearly reaches (≥ `fraction` of the limit) and
  /// returns how many were added.
  int EnableStepLimits(const Eigen::Ref<const Eigen::VectorXd>& z, double fraction);
  /// Enables every velocity and acceleration row (for tests).
  void EnableAllStepLimits();

  /// The largest violation of any constraint at z, each row relative to its NLopt tolerance
  /// (≤ 1: feasible as NLopt sees it); +∞ outside the bounds.
  double RelativeViolation(const Eigen::Ref<const Eigen::VectorXd>& z);

  /// Number of objective evaluations so far and the best z that was feasible (RelativeViolation ≤ 1)
  /// when its objective was evaluated; empty if none was.
  int evaluations() const { return evaluations_; }
  const std::optional<Eigen::VectorXd>& best_feasible() const { return best_feasible_; }
  double best_feasible_objective() const { return best_feasible_objective_; }

 private:
  struct WaypointCache;
  struct GoalRow {
    enum class Kind { kPosition, kOrientation };
    Kind kind = Kind::kPosition;
    int target = 0;       // pose target index
    double radius = 0.0;  // s·tol
  };
  void Update(const Eigen::Ref<const Eigen::VectorXd>& z);
  void UpdateWaypoint(int t, const Eigen::Ref<const Eigen::VectorXd>& x);
  void UpdateGoal();
  int num_goal_rows() const { return static_cast<int>(goal_rows_.size()); }
  int num_clearance_rows() const { return clearance_ ? num_waypoints_ - 1 : 0; }
  double StepLimitValue(const StepLimitRow& row, const Eigen::Ref<const Eigen::VectorXd>& z) const;
  double WaypointValue(const Eigen::Ref<const Eigen::VectorXd>& z, int t, int i) const;

  const Model& model_;
  std::optional<ClosedChain> chain_;
  std::vector<int> chain_axes_;  // weighted axes of the chain residual (0..5)
  TrajectoryGoal goal_;
  std::vector<GoalRow> goal_rows_;
  Eigen::VectorXd start_;
  int num_waypoints_ = 0;
  int n_ = 0;
  double velocity_weight_ = 0.0, acceleration_weight_ = 0.0;
  Eigen::VectorXd weights_sq_;  // D²
  double chain_tolerance_ = 0.0;
  double d_activation_ = 0.0, band_ = 0.0;
  double max_step_ = 0.0, max_step_change_ = 0.0;
  ClearanceFunction* clearance_ = nullptr;
  Eigen::VectorXd lower_, upper_;
  std::vector<StepLimitRow> step_rows_;
  std::vector<char> step_row_enabled_;  // by StepRowKey()
  int StepRowKey(const StepLimitRow& row) const;
  std::vector<std::unique_ptr<WaypointCache>> cache_;  // by waypoint t (index 0 unused)
  // Goal of the last waypoint: residuals and Jacobians of every pose target.
  std::vector<Eigen::Matrix<double, 6, 1>> goal_error_;
  std::vector<Eigen::MatrixXd> goal_jacobian_;
  bool goal_valid_ = false;
  int evaluations_ = 0;
  std::optional<Eigen::VectorXd> best_feasible_;
  double best_feasible_objective_ = 0.0;
  Eigen::VectorXd scratch_c_;
};

/// What one NLopt solve of a TrajectoryProblem did.
struct SolveReport {
  int nlopt_result = 0;  ///< NLopt's return code of the last round (nlopt_result).
  std::string message;   ///< NLopt's result in words, and what the rounds did.
  Eigen::VectorXd z;     ///< The point NLopt returned (last round).
  int evaluations = 0;   ///< Objective evaluations, all rounds.
  int rounds = 0;        ///< Solves (1 + the rounds that added violated step limits).
  double time_s = 0.0;
  bool cancelled = false;
};

/// Minimises the problem from z0 with `options.algorithm` (not kNone) within the options'
/// evaluation and time limits; when the result violates step limits that were not yet in the
/// problem, they are added and the solve repeated from there (at most 3 rounds, one time budget).
/// `cancel` (may be null) is polled in every evaluation and stops NLopt (force_stop). Never
/// throws: NLopt failures are reported in the result.
SolveReport SolveTrajectoryProblem(TrajectoryProblem* problem,
                                   const Eigen::Ref<const Eigen::VectorXd>& z0,
                                   const OptimizationOptions& options,
                                   const std::atomic<bool>* cancel = nullptr);

}  // namespace uamp::planner
