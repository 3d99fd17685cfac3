#pragma once

/// @file
/// Timed trajectories of the planner's configuration variables and their time parameterisation.
///
/// A Trajectory is a piecewise cubic Hermite curve over knots (t_k, q_k, v_k), k = 0..K−1:
/// times t_k [s] with t_0 = 0 and t_k strictly increasing, positions q_k and velocities v_k
/// (vectors of the n configuration variables, SI units: m, rad, m/s, rad/s). On segment k,
/// t ∈ [t_k, t_{k+1}], with h = t_{k+1} − t_k and s = (t − t_k)/h ∈ [0, 1]:
///
///   q(t) = (2s³ − 3s² + 1)·q_k + (s³ − 2s² + s)·h·v_k + (−2s³ + 3s²)·q_{k+1} + (s³ − s²)·h·v_{k+1}
///
/// so q(t_k) = q_k and q̇(t_k) = v_k exactly, and q is C¹ everywhere. Derivatives, with
/// Δ = q_{k+1} − q_k:
///
///   q̇(t) = 6s(1 − s)·Δ/h + (3s² − 4s + 1)·v_k + (3s² − 2s)·v_{k+1}
///   q̈(t) = [(6 − 12s)·Δ/h + (6s − 4)·v_k + (6s − 2)·v_{k+1}] / h
///
/// Velocity is quadratic and acceleration linear in t on each segment. Before t = 0 the
/// trajectory is the first knot at rest, after the end the last knot at rest (q̇ = q̈ = 0).
/// This knot list (times, positions, velocities) is exactly what the plan document carries, so
/// any client can rebuild the curve from the formula above.
///
/// TimeParameterize turns a waypoint path into such a curve: knots at the waypoints, velocities
/// from a C² cubic spline with zero velocity at both ends, segment durations chosen so that every
/// velocity and acceleration limit holds everywhere (checked analytically, not on samples).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "uamp/model/model.h"

namespace uamp::planner {

/// An immutable timed trajectory (see the file comment for the curve). Safe to share between
/// threads; Evaluate is const and allocation-free.
class Trajectory {
 public:
  /// Builds the curve from its knots: `times` (K values [s], times[0] == 0, strictly increasing,
  /// finite), `positions` and `velocities` (K vectors of the same size n ≥ 1, finite) and
  /// `variable_names` (empty, or n names). A single knot (K == 1) is a zero-duration trajectory
  /// and must have zero velocity. Throws std::invalid_argument naming the offending knot or
  /// variable otherwise.
  Trajectory(std::vector<double> times, std::vector<Eigen::VectorXd> positions,
             std::vector<Eigen::VectorXd> velocities, std::vector<std::string> variable_names = {});

  /// t_{K−1} [s]; 0 for a single knot.
  double duration() const { return times_.back(); }
  int num_variables() const { return static_cast<int>(positions_.front().size()); }
  int num_knots() const { return static_cast<int>(times_.size()); }
  const std::vector<double>& knot_times() const { return times_; }
  const std::vector<Eigen::VectorXd>& knot_positions() const { return positions_; }
  const std::vector<Eigen::VectorXd>& knot_velocities() const { return velocities_; }
  /// Empty when the trajectory was built without names.
  const std::vector<std::string>& variable_names() const { return names_; }

  /// Position q, velocity qd and acceleration qdd at time t [s] (each of size num_variables()).
  /// t is clamped to [0, duration()]: before the start the first knot at rest, after the end the
  /// last knot at rest. At a knot time t_k the segment starting at t_k is used (so q̈ is its
  /// right limit; the velocity is continuous). At t = duration() q̈ is the last segment's end
  /// value. Allocation-free, O(log K). Aborts (UAMP_DEMAND) on NaN t or wrongly sized outputs.
  void Evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;

  /// Exact max over [0, duration()] of |q̇_i| per variable (from each segment's ends and the
  /// vertex of its quadratic velocity).
  Eigen::VectorXd PeakVelocity() const;
  /// Exact max over [0, duration()] of |q̈_i| per variable (segment ends: q̈ is linear).
  Eigen::VectorXd PeakAcceleration() const;
  /// Exact min and max over [0, duration()] of each q_i. A cubic may overshoot between knots, so
  /// check these (not only the knots) against joint position limits.
  void PositionBounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;

 private:
  std::vector<double> times_;
  std::vector<Eigen::VectorXd> positions_;
  std::vector<Eigen::VectorXd> velocities_;
  std::vector<std::string> names_;
};

/// Per-variable limits for time parameterisation: each entry > 0; +∞ means unlimited.
struct TimingLimits {
  Eigen::VectorXd max_velocity;      ///< [m/s or rad/s]
  Eigen::VectorXd max_acceleration;  ///< [m/s² or rad/s²]
  /// Names given to the trajectory's variables: empty, or one per variable.
  std::vector<std::string> variable_names;
};

struct TimeParameterizationOptions {
  /// Factors in (0, 1] applied to every velocity and acceleration limit (a safety margin).
  double velocity_scale = 1.0;
  double acceleration_scale = 1.0;
  /// Lower bound on every segment's duration [s], > 0.
  double min_segment_duration = 1e-3;
  /// Rounds of per-segment stretching before the durations are scaled uniformly (which always
  /// ends feasible). ≥ 0.
  int max_iterations = 100;
};

/// A timed trajectory through `waypoints` (M ≥ 1 vectors of size n = limits' size) that respects
/// `limits` (scaled by the options) at every instant, checked analytically per segment.
///  - Knots at the waypoints, so the trajectory passes through each one exactly at its knot
///    time. Consecutive waypoints that are exactly equal are merged into one knot (the curve
///    would otherwise have to stop and loop back); knot j is the j-th distinct waypoint.
///  - Knot velocities from the C² cubic spline with zero velocity at both ends (position,
///    velocity and acceleration continuous at interior knots; at the two ends the acceleration
///    steps to 0, the velocity is 0).
///  - Segment durations start from per-segment lower bounds, are stretched (or shrunk) where a
///    segment's analytic peak velocity or acceleration is off its limit, and are finally scaled
///    uniformly by the worst remaining ratio — uniform scaling by λ divides every velocity by λ
///    and every acceleration by λ², so the result always meets every limit (with a 1e-9
///    relative margin). Every segment lasts at least options.min_segment_duration.
///  - A single distinct waypoint gives a zero-duration trajectory at rest.
/// Throws std::invalid_argument (naming the waypoint and variable) on an empty path, size
/// mismatches, non-finite waypoints, limits that are not > 0 (NaN included) or options out of
/// range.
Trajectory TimeParameterize(const std::vector<Eigen::VectorXd>& waypoints,
                            const TimingLimits& limits,
                            const TimeParameterizationOptions& options = {});

/// Limits of the vehicle, applied to the VKC's six virtual base joints. Each is a per-axis bound:
/// base_x, base_y and base_z each get max_speed_m_s and max_acceleration_m_s2, and base_roll,
/// base_pitch and base_yaw (Euler angle rates) each get the angular bounds. The speed of the
/// vehicle may therefore reach √3·max_speed_m_s on a diagonal; pass max_speed_m_s/√3 to bound the
/// norm. All > 0 (+∞ allowed).
struct VehicleLimits {
  double max_speed_m_s = 0.5;             ///< [m/s] per axis.
  double max_acceleration_m_s2 = 1.0;     ///< [m/s²] per axis.
  double max_angular_speed = 1.0;         ///< [rad/s] per Euler angle.
  double max_angular_acceleration = 2.0;  ///< [rad/s²] per Euler angle.
};

/// Used when a joint's URDF gives no velocity limit (velocity = 0).
inline constexpr double kDefaultRevoluteVelocity = 1.0;   ///< [rad/s] revolute, continuous.
inline constexpr double kDefaultPrismaticVelocity = 0.1;  ///< [m/s]
/// URDF has no acceleration limits: every joint gets these.
inline constexpr double kDefaultRevoluteAcceleration = 2.0;   ///< [rad/s²] revolute, continuous.
inline constexpr double kDefaultPrismaticAcceleration = 0.5;  ///< [m/s²]

/// Timing limits for the configuration variables of a finalized `model` (typically Vkc::model()),
/// in q order, with the variable names set. Variables named like the virtual base joints
/// (kVirtualBaseJointNames: base_x … base_yaw) get `vehicle`'s limits; every other joint its URDF
/// velocity limit (or the default above when none is given) and the default acceleration of its
/// type. Throws std::invalid_argument when the model is not finalized or a vehicle limit is not
/// > 0.
TimingLimits MakeTimingLimits(const Model& model, const VehicleLimits& vehicle = {});

}  // namespace uamp::planner
