#pragma once

/// @file
/// The wind as a velocity field (the task's `simulation.wind_velocity`, planner::WindVelocity) and
/// what it does to the vehicle: the model and its parameters in one place.
///
/// The field, uniform over the vehicle (it is small against every length scale), at time t [s]:
///   v_W(t) = mean + v_gust(t) + R_WT [u, v, w](t)
///   - the 1-cosine gust (planner::WindGust): v_gust = (A/2)(1 − cos(2π (t − t₀)/d)) n̂ on
///     [t₀, t₀ + d], zero outside (peak A at t₀ + d/2);
///   - Dryden turbulence in the turbulence frame T (u along the mean wind's horizontal direction,
///     world x when it has none; w = world z; v = w × u), MIL-F-8785C's continuous forms with the
///     frozen field swept past the vehicle at the airspeed V (Taylor's hypothesis). One-sided power
///     spectral densities over the temporal frequency ω [rad/s] (∫₀^∞ Φ dω = σ²):
///       Φ_u(ω) = σ_u² (2 L_u / (π V)) / (1 + (L_u ω / V)²)
///       Φ_v(ω) = σ_v² (L_v / (π V)) (1 + 3 (L_v ω / V)²) / (1 + (L_v ω / V)²)²   (and w with L_w)
///     as shaping filters on white noise, H_u(s) = σ_u √(2 L_u/(π V)) / (1 + (L_u/V) s),
///     H_v(s) = σ_v √(L_v/(π V)) (1 + √3 (L_v/V) s) / (1 + (L_v/V) s)², each driven by its own
///     white noise and discretised exactly at the physics step (the state's transition e^{A h} and
///     the covariance of the integrated noise, so the samples have the continuous process's
///     autocovariance at the sampling instants), started from the stationary distribution. The
///     noise comes from a std::mt19937 seeded with the turbulence's own seed: deterministic.
///
/// What it does (PhysicsWorld, physics.h), with v_rel = v_W − (the body's velocity at its centre of
/// mass):
///   - drag on the frame body and on every generator's quadcopter, isotropic bluff bodies:
///     F = ½ ρ C_d S ‖v_rel‖ v_rel (S per body below; the arm's links and the fingers are left out:
///     ~1 cm thin links);
///   - each rotor's inflow: the axial component V = −v_rel · d (d the thrust axis; V > 0 when the
///   air
///     comes through the disc from the intake side, as in a climb) changes its thrust by momentum
///     theory's axial-inflow relation (the one the wake model of downwash.h uses)
///       T = T_cmd · clamp(1 − V / (2 v_h), 0, max_inflow_gain),  v_h = √(T_cmd / (2 ρ π R²)),
///     R and ρ from DownwashParameters; V < 0 (air from below, as in a descent) raises it by the
///     same law up to max_inflow_gain (momentum theory fails in the vortex-ring state; the cap
///     keeps it bounded). With the downwash model on, this factor multiplies the wake's (to first
///     order the same as adding the two inflows). The rotor's in-plane H-force is not modelled
///     apart from the quadcopter's drag.
/// Units SI; frame W the world (z up).
/// Thread safety: WindField and DrydenTurbulence are values; one per simulation, not shared.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <random>

#include "uamp/model/task.h"

namespace uamp::sim {

/// The wind's aerodynamic parameters beyond DownwashParameters' ρ and R.
struct WindDragParameters {
  double drag_coefficient = 1.0;  ///< C_d of the frame and the quadcopters (bluff bodies).
  /// S [m²] of the frame hub (0.1 m × 0.1 m, the hub's cross-section).
  double frame_area = 0.01;
  /// S [m²] of each quadcopter (a 3-inch frame: ~0.13 m × 0.13 m seen from above, ~0.03 m thick
  /// from the side; the mean of the two projections).
  double quadcopter_area = 0.0104;
  /// Cap of the inflow's thrust factor (see above).
  double max_inflow_gain = 1.5;
};

/// The Dryden shaping filters of the three components, stepped at a fixed step.
class DrydenTurbulence {
 public:
  /// `airspeed` V [m/s] > 0, `step_s` h > 0; sigma ≥ 0 and length scales > 0 (from the task).
  /// Throws std::invalid_argument otherwise.
  DrydenTurbulence(const planner::WindTurbulence& options, double airspeed, double step_s);

  /// [u, v, w] [m/s] now.
  Eigen::Vector3d Velocity() const;
  /// One step of h.
  void Advance();

  double airspeed() const { return airspeed_; }
  double step_s() const { return step_s_; }

  /// The model's one-sided PSD [(m/s)²/(rad/s)] of component `axis` (0 u, 1 v, 2 w) at ω [rad/s].
  static double Psd(int axis, double sigma, double length_scale, double airspeed, double omega);

 private:
  struct Filter {
    // x_{n+1} = Φ x_n + Lq ε_n, y_n = C x_n (2-state; the first-order u uses x[0] only).
    Eigen::Matrix2d transition = Eigen::Matrix2d::Zero();
    Eigen::Matrix2d noise = Eigen::Matrix2d::Zero();  // Cholesky factor of the step's covariance
    Eigen::RowVector2d output = Eigen::RowVector2d::Zero();
    Eigen::Vector2d state = Eigen::Vector2d::Zero();
  };
  static Filter MakeFilter(int axis, double sigma, double length_scale, double airspeed,
                           double step_s, std::mt19937* rng,
                           std::normal_distribution<double>* normal);

  double airspeed_ = 1.0;
  double step_s_ = 0.001;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::array<Filter, 3> filters_;
};

/// The whole field: mean + gust + turbulence, stepped with the physics.
class WindField {
 public:
  /// Throws std::invalid_argument for values the task parser rejects (non-finite, out of range).
  WindField(const planner::WindVelocity& options, double step_s);

  /// v_W [m/s] at the current time.
  Eigen::Vector3d Velocity() const;
  double time_s() const { return time_; }
  /// One step of h: the time and the turbulence advance.
  void Advance();

  /// The gust's velocity at t (zero outside [t₀, t₀ + d]).
  static Eigen::Vector3d GustVelocity(const planner::WindGust& gust, double t);
  /// R_WT: the turbulence frame's axes (u, v, w) in W for a mean wind `mean_W`.
  static Eigen::Matrix3d TurbulenceAxes(const Eigen::Vector3d& mean_W);
  /// The airspeed the turbulence is swept at: the option, or ‖mean‖ but at least 1 m/s.
  static double TurbulenceAirspeed(const planner::WindVelocity& options);

 private:
  planner::WindVelocity options_;
  Eigen::Matrix3d R_WT_ = Eigen::Matrix3d::Identity();
  std::optional<DrydenTurbulence> turbulence_;
  double step_s_ = 0.001;
  double time_ = 0.0;
};

/// clamp(1 − V / (2 v_h), 0, max_gain): the thrust factor of a rotor with hover induced velocity
/// v_h [m/s] in an axial inflow V [m/s]; 1 when v_h ≤ 0 (no thrust to change).
double AxialInflowThrustFactor(double hover_induced_velocity, double axial_inflow, double max_gain);

}  // namespace uamp::sim
