#pragma once

/// @file
/// Gains of the third-order (PID-type) error dynamics used by every loop of the controller:
///   ë + k1 ė + k2 e + k3 ∫e = 0,   characteristic polynomial s³ + k1 s² + k2 s + k3,
/// so k1 is the rate gain, k2 the proportional gain and k3 the integral gain. Gains are chosen by
/// pole placement: (s − p1)(s − p2)(s − p3) = s³ + k1 s² + k2 s + k3.

#include <Eigen/Core>
#include <array>
#include <complex>

namespace uamp::control {

struct ThirdOrderGains {
  double k1 = 0.0;  ///< Rate gain [1/s].
  double k2 = 0.0;  ///< Proportional gain [1/s²].
  double k3 = 0.0;  ///< Integral gain [1/s³].
};

/// Gains whose closed loop has exactly the poles `poles` [rad/s]. The poles must have negative
/// real parts and come in conjugate pairs (one real pole and a pair, or three real poles), else
/// std::invalid_argument.
ThirdOrderGains GainsFromPoles(const std::array<std::complex<double>, 3>& poles);

/// One real pole at −a and a pair with natural frequency ω_n and damping ζ (a, ω_n > 0, ζ > 0):
/// (s + a)(s² + 2ζω_n s + ω_n²).
ThirdOrderGains GainsFromPoles(double real_pole_rate, double natural_frequency, double damping);

/// The three roots of s³ + k1 s² + k2 s + k3 (for checks and documentation).
std::array<std::complex<double>, 3> PolesFromGains(const ThirdOrderGains& gains);

/// Per-axis gains for a 3-D loop (x, y, z in the loop's frame).
struct AxisGains {
  Eigen::Vector3d k1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d k2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d k3 = Eigen::Vector3d::Zero();
  /// The same gains on every axis.
  static AxisGains Uniform(const ThirdOrderGains& gains);
};

}  // namespace uamp::control
