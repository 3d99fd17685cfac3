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
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uamp/collision/checker.h"
#include "uamp/collision/collision.h"
#include "uamp/model/ik.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/model.h"
#include "uamp/planner/sampling.h"
#include "uamp/model/vkc.h"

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
  /// T, the number of waypoints including the fixed start (≥ 2).
  int waypoints = 30;
  /// w_v, weight of the squared first differences (travel).
  double velocity_weight = 5.0;
  /// w_a, weight of the squared second differences (smoothness).
  double acceleration_weight = 5.0;
  /// Scale the sums as integrals over a trajectory of unit duration: w_v·(T−1)·Σ‖D Δx‖² +
  /// w_a·(T−1)³·Σ‖D Δ²x‖², so that the weights mean the same for any T (raw sums at T = 30 make the
  /// acceleration term ~1000× weaker than the velocity term). false: the raw sums, as TrajOpt.
  bool time_normalized_objective = false;
  /// Per-variable weights D of both sums and of the arc length used for resampling (size n, all
  /// > 0); empty = all 1.
  Eigen::VectorXd variable_weights;
  /// Clearance every configuration of the result keeps from the scene and between the chain's own
  /// links [m] (checked densely, between waypoints too); empty = the collision world's safety
  /// margin (the TrajectoryProblem then uses 0).
  std::optional<double> safety_distance;
  /// Extra clearance the optimiser aims for at the waypoints [m], so that the straight motion
  /// between two waypoints also keeps the safety distance. Where the seed passes closer (but not
  /// below the safety distance), the aim is the seed's clearance there (RelaxToSeed).
  double clearance_margin = 0.01;
  /// Points inside every segment whose clearance is constrained too (evenly spaced; 0 = waypoints
  /// only). Between two clear waypoints a straight segment can still clip a pillar or a corner
  /// (by about ℓ²/8R for a step ℓ past a radius R); the midpoint cuts that fourfold. Segments the
  /// re-check still finds colliding get rows at the colliding points and are solved again.
  int segment_checks = 1;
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
  /// Objective and gradient evaluations NLopt may use (≥ 1): the budget that ends a solve, so
  /// that the result depends on the inputs alone, not on the machine or its load.
  int max_evaluations = 500;
  /// Wall-clock safety cap of the NLopt solves [s] (> 0; the re-checks come on top). Reaching it
  /// before the evaluation budget is kTimedOut, never a different trajectory.
  double time_limit_s = 1.0;
  /// Relative tolerance on the objective that ends the solve (measured on the door, window and
  /// grove steps: 1e-3 ends within ~0.2 % of the 1e-6 optimum with a third of the evaluations).
  double objective_tolerance = 1e-3;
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

/// The path resampled to `num_waypoints` points that include every vertex of the path (repeated
/// points dropped), so the polyline — and with it a valid seed's validity — is unchanged: each
/// segment is cut into equal steps, at least one, the rest shared by length (largest remainder).
/// Paths with more segments than num_waypoints − 1 are resampled by ResampleByArcLength instead.
/// Errors as ResampleByArcLength.
std::vector<Eigen::VectorXd> ResampleKeepingVertices(const std::vector<Eigen::VectorXd>& path,
                                                     int num_waypoints,
                                                     const Eigen::VectorXd& weights = {});

/// Σ ‖D Δx_t‖₂ (empty weights = all 1).
double PathLength(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& weights = {});
/// Σ ‖D Δ²x_t‖₂², the sum of squared second differences (empty weights = all 1).
double PathSmoothness(const std::vector<Eigen::VectorXd>& path,
                      const Eigen::VectorXd& weights = {});

/// One pair's signed distance from a ClearanceFunction. `key` identifies the pair (e.g. its two
/// links) across configurations, so that the problem can follow each tight pair on its own.
struct ClearancePair {
  std::int64_t key = 0;
  double distance = 0.0;  ///< [m], negative when penetrating.
};

/// Signed distances of the chain's collision pairs (chain–scene and chain–chain) near one
/// configuration, with their gradients. Implementations keep their own workspace: one instance
/// per problem, not thread-safe.
class ClearanceFunction {
 public:
  virtual ~ClearanceFunction() = default;
  /// For configuration x with forward kinematics `kinematics` (of the chain's model): appends
  /// every pair closer than `max_distance` to `pairs` (at most one per key), and its d distance/dx
  /// (n values per pair, pair after pair) to `gradients`. Must not throw.
  virtual void Calc(const Eigen::Ref<const Eigen::VectorXd>& x, const KinematicsData& kinematics,
                    double max_distance, std::vector<ClearancePair>* pairs,
                    std::vector<double>* gradients) = 0;
  /// A readable name of a pair key, for messages.
  virtual std::string DescribePair(std::int64_t key) const { return std::to_string(key); }
};

/// Outcome of the optimisation stage.
enum class OptimizationStatus {
  kOptimized,  ///< The optimised trajectory passed the re-check.
  /// The optimised one failed the re-check or had a higher objective than the (resampled) seed,
  /// which passed and is kept.
  kSeedKept,
  kSkipped,    ///< algorithm kNone: the seed as given.
  kFailed,     ///< Nothing passed the re-check, not even the seed (returned as given).
  kCancelled,  ///< The cancel flag was set: the seed as given, not re-checked.
  /// The wall-clock cap (time_limit_s) ran out before the evaluation budget: the seed as given,
  /// not re-checked (what NLopt reached by then depends on the machine's speed).
  kTimedOut,
};
/// "optimized", "seed kept", "skipped", "failed", "cancelled", "timed out".
const char* OptimizationStatusName(OptimizationStatus status);

/// What the re-check measured on a path.
struct TrajectoryMeasures {
  bool valid = false;       ///< Every check passed.
  std::string problem;      ///< The first check that failed, as a sentence ("" when valid).
  double length = 0.0;      ///< Σ‖D Δx‖₂.
  double smoothness = 0.0;  ///< Σ‖D Δ²x‖₂².
  double max_chain_error = 0.0;  ///< Largest weighted chain residual component at a waypoint.
  /// Largest chain residual component at the midpoints between waypoints (straight segments cut
  /// the manifold's curvature; reported, not required).
  double max_midpoint_chain_error = 0.0;
  double goal_error = 0.0;     ///< Largest goal error at the last waypoint (GoalReached).
  /// Smallest signed distance [m] at the waypoints and the segments' midpoints.
  double min_clearance = 0.0;
  double max_step = 0.0;         ///< Largest ‖Δx‖∞ [m or rad].
  double max_step_change = 0.0;  ///< Largest ‖Δ²x‖∞ [m or rad].
  /// Segments that collide between their waypoints: (t, s), the first colliding point found
  /// on the segment from waypoint t to t+1 is at (1 − s)·x_t + s·x_{t+1}.
  std::vector<std::pair<int, double>> colliding_segments;
};

/// The re-check of a path for a step: first waypoint equal to `start`, finite and inside the
/// joint limits, chain error ≤ options.max_chain_error at every waypoint, goal reached at the
/// last (its full tolerances), no collision with the checker's margin along every segment
/// (FirstInvalidSegment at options.check_resolution) and clearance ≥ the safety distance at the
/// waypoints and along the segments (when the safety distance exceeds the checker's margin), and,
/// when `max_step`/`max_step_change` are finite, the step limits. Fills every measure even after a
/// failed check. Never throws.
TrajectoryMeasures CheckTrajectory(const ConfigurationChecker& checker,
                                   const std::vector<Eigen::VectorXd>& path,
                                   const Eigen::VectorXd& start, const StepGoal& goal,
                                   const OptimizationOptions& options, double safety_distance,
                                   double max_step, double max_step_change);

struct OptimizationResult {
  OptimizationStatus status = OptimizationStatus::kFailed;
  /// What happened, e.g. "optimized (AUGLAG, 212 evaluations)", or "seed kept: NLopt's answer
  /// fails the re-check: collision between waypoints 7 and 8: gen1_rotor — wall_left".
  std::string message;
  std::vector<Eigen::VectorXd> path;  ///< T waypoints (the seed as given when not optimised).
  std::string algorithm;              ///< OptimizerAlgorithmName.
  std::string nlopt_result;           ///< NLopt's own verdict (not trusted; see the re-check).
  int evaluations = 0;
  double time_s = 0.0;        ///< Whole stage: resampling, solve and re-check [s].
  double solve_time_s = 0.0;  ///< NLopt alone [s].
  double check_time_s = 0.0;  ///< The re-checks [s].
  /// The objective of the resampled seed and of the result (NaN when the result is not a
  /// T-waypoint path).
  double objective_before = 0.0;
  double objective_after = 0.0;
  /// The objective of NLopt's last answer, whether or not it passed the re-check (NaN: none).
  double objective_optimized = 0.0;
  TrajectoryMeasures measures;  ///< Of `path`.
  /// Length and smoothness of the seed resampled to T waypoints (the same measures as
  /// measures.length and measures.smoothness), for comparison.
  double seed_length = 0.0;
  double seed_smoothness = 0.0;
};

/// The optimisation stage of one step: resamples `seed` (start first, goal last; the sampling
/// stage's path) to options.waypoints (ResampleKeepingVertices; a closed chain's resampled
/// waypoints are then projected back onto the chain manifold), relaxes the problem to the seed
/// (TrajectoryProblem::RelaxToSeed), solves it with options.algorithm against the checker's
/// collision world (signed distances within the safety distance + margin + band), and re-checks
/// the answer (CheckTrajectory). The first candidate that passes is returned: NLopt's answer, the
/// best feasible iterate, the resampled seed, the seed as given — except that an optimised
/// candidate whose objective is above the resampled seed's is passed over for that seed when the
/// seed passes the re-check (status kSeedKept, the message gives both objectives), so that
/// objective_after ≤ objective_before whenever the resampled seed is feasible. With kNone the seed
/// is returned as given (measured, status kSkipped). `cancel` (may be null) stops the solve. Never throws.
/// Thread-safe for distinct calls (the checker is shared; each call has its own workspaces).
OptimizationResult OptimizeTrajectory(const ConfigurationChecker& checker,
                                      const std::vector<Eigen::VectorXd>& seed,
                                      const StepGoal& goal, const OptimizationOptions& options,
                                      const std::atomic<bool>* cancel = nullptr);

/// The clearance function of a collision world (collision.h): every checked pair (chain–scene and
/// self-collision) within the distance asked for, closest piece pair per link pair, with
/// CalcSignedDistanceGradient. The world's moving model must be the chain's model. Keeps its own
/// workspace: one per problem. A non-finite pose yields one pair at −1 m with a zero gradient.
class CollisionClearance : public ClearanceFunction {
 public:
  explicit CollisionClearance(const CollisionWorld& world);
  void Calc(const Eigen::Ref<const Eigen::VectorXd>& x, const KinematicsData& kinematics,
            double max_distance, std::vector<ClearancePair>* pairs,
            std::vector<double>* gradients) override;
  /// "arm_link_3 — cabinet/door".
  std::string DescribePair(std::int64_t key) const override;
  /// The key of a moving link and another link.
  static std::int64_t Key(int link_a, const CollisionLinkId& b);

 private:
  const CollisionWorld& world_;
  CollisionWorkspace workspace_;
  std::vector<DistancePair> pairs_;
  Eigen::VectorXd gradient_;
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
  TrajectoryProblem(const Model& model, std::optional<ClosedChain> chain, StepGoal goal,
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

  /// Bounds of z (the chain's joint limits, repeated; variable targets narrow the last waypoint's).
  const Eigen::VectorXd& lower_bounds() const { return lower_; }
  const Eigen::VectorXd& upper_bounds() const { return upper_; }

  /// The objective; `gradient` (size num_variables, or size 0 to skip) receives its gradient.
  double Objective(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> gradient);

  /// A run of a constraint Jacobian's row that may hold non-zero entries: `length` columns from
  /// `column` in row `row`.
  struct JacobianBlock {
    int row = 0;
    int column = 0;
    int length = 0;
  };

  /// Equality constraints c(z) = 0 (the closed chain's weighted residual, per waypoint t ≥ 1).
  int num_equality_constraints() const;
  /// Fills c (size num_equality_constraints) and, unless it is 0 × 0, the Jacobian
  /// (num_equality_constraints × num_variables). With `written` (may be null), the Jacobian must
  /// be all zero on entry and only the entries inside the blocks appended to `written` are
  /// written (the rows are sparse: a caller that keeps the matrix can clear just those blocks for
  /// the next call instead of the whole matrix); without it, every entry is written.
  void EqualityConstraints(const Eigen::Ref<const Eigen::VectorXd>& z,
                           Eigen::Ref<Eigen::VectorXd> c, Eigen::Ref<RowMajorMatrixXd> jacobian,
                           std::vector<JacobianBlock>* written = nullptr);
  /// Inequality constraints c(z) ≤ 0: goal rows, then the clearance rows of every clearance point
  /// (waypoints t ≥ 1, then segment points; per point one row per tracked pair and one for all
  /// other pairs), then the enabled step-limit rows. The count changes only in RelaxToSeed,
  /// TrackClearancePairs, AddSegmentClearance and the Enable… calls.
  int num_inequality_constraints() const;
  /// `written` as for EqualityConstraints.
  void InequalityConstraints(const Eigen::Ref<const Eigen::VectorXd>& z,
                             Eigen::Ref<Eigen::VectorXd> c, Eigen::Ref<RowMajorMatrixXd> jacobian,
                             std::vector<JacobianBlock>* written = nullptr);
  /// A readable name of an equality or inequality row, for messages ("chain t=4 rz", "goal pose 0
  /// position", "clearance t=7: gen1_rotor — pillar", "velocity t=3 x[5]").
  std::string EqualityName(int row) const;
  std::string InequalityName(int row) const;
  /// NLopt tolerances of each row (in the rows' units).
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

  /// Relaxes the problem so that a valid seed z satisfies it, then calls TrackClearancePairs(z):
  /// each goal radius grows to z's goal error (never beyond the goal's full tolerance) and a
  /// variable target's bounds widen to include z's value (likewise). Without this a seed that
  /// ends 2 mm above a shelf, or that holds a handle 7.5 mm from the fingers' posts, would make
  /// the problem infeasible from the start. Call before solving.
  void RelaxToSeed(const Eigen::Ref<const Eigen::VectorXd>& z);

  /// Gives every pair within reach of a clearance point at z its own row, aiming for
  /// clamp(its distance at z, safety distance, safety distance + margin): tight pairs may stay as
  /// tight as z has them (never below the safety distance), and many of them at once do not add up
  /// as they would in the one row of all other pairs, which aims for safety distance + margin.
  /// With `raise` (between solves, z the last answer) the pairs already tracked get their margin
  /// back as far as z leaves room, aim = max(aim, min(distance at z, safety distance + margin)),
  /// instead of having it lowered, and new pairs aim for the whole margin.
  void TrackClearancePairs(const Eigen::Ref<const Eigen::VectorXd>& z, bool raise = false);

  /// The smallest clearance the optimiser aims for at waypoint t ≥ 1 [m].
  double clearance_target(int t) const;

  /// Adds a clearance point (1 − fraction)·x_step + fraction·x_{step+1} on a segment
  /// (0 ≤ step < T−1, 0 < fraction < 1), untracked until the next TrackClearancePairs. For
  /// segments the re-check found colliding between two clear waypoints (constraint generation,
  /// like the step limits). Needs a clearance function.
  void AddSegmentClearance(int step, double fraction);
  int num_segment_points() const;

  /// The largest violation of any constraint at z, each row relative to its NLopt tolerance
  /// (≤ 1: feasible as NLopt sees it); +∞ outside the bounds.
  double RelativeViolation(const Eigen::Ref<const Eigen::VectorXd>& z);

  /// Number of objective evaluations so far and the best z that was feasible (RelativeViolation ≤ 1)
  /// when its objective was evaluated; empty if none was.
  int evaluations() const { return evaluations_; }
  const std::optional<Eigen::VectorXd>& best_feasible() const { return best_feasible_; }
  double best_feasible_objective() const { return best_feasible_objective_; }
  /// Forgets the best feasible iterate (after rows were added: it may not meet them).
  void ClearBestFeasible() { best_feasible_.reset(); }

 private:
  struct WaypointCache;
  struct ClearancePoint;
  struct GoalRow {
    enum class Kind { kPosition, kOrientation };
    Kind kind = Kind::kPosition;
    int target = 0;       // pose target index
    double radius = 0.0;  // s·tol
  };
  void Update(const Eigen::Ref<const Eigen::VectorXd>& z);
  void UpdateWaypoint(int t, const Eigen::Ref<const Eigen::VectorXd>& x);
  void UpdateGoal();
  void QueryClearance(ClearancePoint* p, const KinematicsData& kinematics);
  void ComputeClearanceRows(ClearancePoint* p) const;
  void CountClearanceRows();
  int num_goal_rows() const { return static_cast<int>(goal_rows_.size()); }
  double StepLimitValue(const StepLimitRow& row, const Eigen::Ref<const Eigen::VectorXd>& z) const;
  double WaypointValue(const Eigen::Ref<const Eigen::VectorXd>& z, int t, int i) const;
  int StepRowKey(const StepLimitRow& row) const;

  const Model& model_;
  std::optional<ClosedChain> chain_;
  std::vector<int> chain_axes_;  // weighted axes of the chain residual (0..5)
  StepGoal goal_;
  std::vector<GoalRow> goal_rows_;
  Eigen::VectorXd start_;
  int num_waypoints_ = 0;
  int n_ = 0;
  double velocity_scale_ = 0.0, acceleration_scale_ = 0.0;
  Eigen::VectorXd weights_sq_;  // D²
  double chain_tolerance_ = 0.0;
  double safety_distance_ = 0.0, aim_ = 0.0, band_ = 0.0;  // aim = safety distance + margin
  std::array<double, 3> goal_tolerance_{};  // position, orientation, variable
  Eigen::VectorXd model_lower_, model_upper_;
  double max_step_ = 0.0, max_step_change_ = 0.0;
  ClearanceFunction* clearance_ = nullptr;
  Eigen::VectorXd lower_, upper_;
  std::vector<StepLimitRow> step_rows_;
  std::vector<char> step_row_enabled_;  // by StepRowKey()
  std::vector<std::unique_ptr<WaypointCache>> cache_;   // by waypoint t (index 0 unused)
  std::vector<std::unique_ptr<ClearancePoint>> points_;  // waypoints 1..T−1, then segment points
  int num_clearance_rows_ = 0;
  // Goal of the last waypoint: residuals and Jacobians of every pose target.
  std::vector<Eigen::Matrix<double, 6, 1>> goal_error_;
  std::vector<Eigen::MatrixXd> goal_jacobian_;
  bool goal_valid_ = false;
  int evaluations_ = 0;
  std::optional<Eigen::VectorXd> best_feasible_;
  double best_feasible_objective_ = 0.0;
  Eigen::VectorXd scratch_c_, scratch_x_;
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
  /// The wall-clock limit stopped NLopt (or a further round) before the evaluation budget did.
  bool timed_out = false;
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
