#pragma once

/// @file
/// The wake of a thrust generator and what it does downstream: a momentum-theory jet model.
///
/// Sources: momentum theory of a hovering rotor (induced velocity at the disc
/// v_h = sqrt(T / (2 ρ A)), A = π R²; the ideal far wake contracts to ~0.71 R and reaches 2 v_h), a
/// wake that then spreads as a cone of half-angle θ (a few to ~10° in measurements; Su et al.,
/// "Downwash-aware control allocation for over-actuated UAV platforms", IROS 2022, treat each
/// generator's flow as a cone about its thrust axis), and momentum theory in climb for a rotor in
/// an axial inflow V (T ≈ T₀ (1 − V / (2 v_h)) at constant induced power).
///
/// The model, for a generator at p_W with unit thrust axis d (the force acts along +d, the air
/// leaves along w = −d) and thrust T ≥ 0:
///   - a point x is in the wake when it lies downstream, s = (x − p)·w > 0, and within the wake's
///     radius R_w(s) = κ R + s tan θ of the axis (radial distance r = ‖(x − p) − s w‖ < R_w);
///   - inside, the air moves along w with the uniform (top-hat) speed that conserves the jet's
///     momentum flux ρ π R_w² V² = T:  V(s) = sqrt(T / (ρ π R_w(s)²))  (= 2 v_h at s = 0 with
///     κ = 1/√2, and ∝ 1/s far downstream); outside it the air is still;
///   - a disc of radius R_j centred at x (a generator's rotor disc, or a body's cross-section)
///     overlaps the wake by the fraction φ ∈ [0, 1] of its area inside the circle R_w(s) of the
///     cross-section through x (the disc taken across the wake, its tilt ignored);
///   - a generator j in the wakes of others sees the axial inflow V_in = Σ_i φ_ij V_i (w_i · −d_j)⁺
///     (only flow that enters its disc from the intake side; flow from below, which would raise
///     its thrust, is ignored) and makes the thrust  T_j = T_j,cmd · max(0, 1 − V_in / (2 v_h,j)),
///     v_h,j from its own commanded thrust;
///   - a body of drag area C_d S at x feels  F = Σ_i ½ ρ C_d S φ_i V_i² w_i.
/// Every parameter lives in DownwashParameters below. Units: SI (m, N, kg/m³, m/s); frame W any
/// inertial frame (all positions and axes in the same one).
///
/// Thread safety: a DownwashModel is immutable; every method is const and allocation-free.

#include <Eigen/Core>
#include <cmath>
#include <span>

namespace uamp::sim {

/// The wake model's parameters, in one place (defaults: the bundled UAM's 3-inch-prop generators).
struct DownwashParameters {
  double air_density = 1.225;  ///< ρ [kg/m³], sea level, 15 °C.
  /// R [m]: the radius of a disc of the generator's total rotor area (four 3-inch props:
  /// 4 π 0.038² m² ≈ π 0.076² m²; the controller's downwash radius is 0.08 m).
  double disc_radius = 0.08;
  double contraction = M_SQRT1_2;   ///< κ: contracted wake radius / R (1/√2: half the area).
  double spread_half_angle = 0.14;  ///< θ [rad] (8°): the wake's growth beyond the contraction.
  double body_drag_coefficient = 1.0;  ///< C_d of a body in the wake (bluff body).
};

/// A generator as a source of a wake.
struct WakeSource {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();             ///< Rotor disc centre [m].
  Eigen::Vector3d thrust_axis_W = Eigen::Vector3d::UnitZ();  ///< d: unit, along the thrust.
  double thrust = 0.0;                                       ///< T [N], ≥ 0.
};

class DownwashModel {
 public:
  /// Throws std::invalid_argument when a parameter is not finite, or ρ, R, κ or C_d is not > 0, or
  /// θ is outside [0, π/2).
  explicit DownwashModel(const DownwashParameters& parameters = {});

  const DownwashParameters& parameters() const { return parameters_; }

  /// v_h = sqrt(T / (2 ρ π R²)) [m/s] of a generator making thrust T (0 for T ≤ 0).
  double HoverInducedVelocity(double thrust) const;

  /// R_w(s) [m], the wake's radius at the downstream distance s ≥ 0.
  double WakeRadius(double s) const;

  /// The air's velocity [m/s, in W] at p_W due to `source`'s wake: V(s) along w inside the wake,
  /// zero outside (upstream, beside it, or at zero thrust).
  Eigen::Vector3d WakeVelocity(const WakeSource& source, const Eigen::Vector3d& p_W) const;

  /// φ ∈ [0, 1]: the fraction of a disc of radius `radius` [m] > 0 centred at p_W, taken across the
  /// wake, that lies inside `source`'s wake (0 upstream of the source).
  double Overlap(const WakeSource& source, const Eigen::Vector3d& p_W, double radius) const;

  /// The factor in [0, 1] by which generator `j`'s thrust falls in the wakes of the other
  /// `sources` (sources[j] itself is generator j: its position, axis and commanded thrust).
  /// Precondition: 0 ≤ j < sources.size().
  double ThrustFactor(std::span<const WakeSource> sources, std::size_t j) const;

  /// The force [N, in W] of every source's wake on a body of frontal area `area` [m²] at p_W,
  /// the source `skip` excluded (pass sources.size() to exclude none).
  Eigen::Vector3d BodyForce(std::span<const WakeSource> sources, const Eigen::Vector3d& p_W,
                            double area, std::size_t skip) const;

  /// The area [m²] of the intersection of two discs of radii a and b whose centres are d apart.
  static double DiscIntersectionArea(double a, double b, double d);

 private:
  // s, r and the wake's radius at s of p_W in `source`'s wake (s ≤ 0: upstream).
  struct WakePoint {
    double s = 0.0;
    double r = 0.0;
    double wake_radius = 0.0;
  };
  WakePoint Locate(const WakeSource& source, const Eigen::Vector3d& p_W) const;
  double AxialSpeed(double thrust, double wake_radius) const;

  DownwashParameters parameters_;
};

}  // namespace uamp::sim
