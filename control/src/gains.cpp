#include "uamp/control/gains.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uamp::control {

ThirdOrderGains GainsFromPoles(const std::array<std::complex<double>, 3>& poles) {
  for (const std::complex<double>& p : poles) {
    if (!(p.real() < 0.0) || !std::isfinite(p.real()) || !std::isfinite(p.imag())) {
      throw std::invalid_argument("every closed-loop pole needs a negative real part (got " +
                                  std::to_string(p.real()) + " + " + std::to_string(p.imag()) +
                                  "i)");
    }
  }
  // (s − p1)(s − p2)(s − p3) = s³ − (Σp) s² + (p1p2 + p1p3 + p2p3) s − p1p2p3.
  const std::complex<double> c1 = -(poles[0] + poles[1] + poles[2]);
  const std::complex<double> c2 = poles[0] * poles[1] + poles[0] * poles[2] + poles[1] * poles[2];
  const std::complex<double> c3 = -poles[0] * poles[1] * poles[2];
  const double scale = std::max({std::abs(c1), std::abs(c2), std::abs(c3), 1.0});
  if (std::abs(c1.imag()) + std::abs(c2.imag()) + std::abs(c3.imag()) > 1e-9 * scale) {
    throw std::invalid_argument(
        "complex closed-loop poles must come in conjugate pairs (the gains must be real)");
  }
  return {c1.real(), c2.real(), c3.real()};
}

ThirdOrderGains GainsFromPoles(double real_pole_rate, double natural_frequency, double damping) {
  if (!(real_pole_rate > 0.0 && natural_frequency > 0.0 && damping > 0.0)) {
    throw std::invalid_argument(
        "pole placement needs a positive real-pole rate, natural frequency and damping");
  }
  const double a = real_pole_rate;
  const double w = natural_frequency;
  const double z = damping;
  return {a + 2.0 * z * w, w * w + 2.0 * z * w * a, a * w * w};
}

std::array<std::complex<double>, 3> PolesFromGains(const ThirdOrderGains& gains) {
  Eigen::Matrix3d companion;
  companion << -gains.k1, -gains.k2, -gains.k3, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  const Eigen::Vector3cd roots = companion.eigenvalues();
  std::array<std::complex<double>, 3> poles{roots[0], roots[1], roots[2]};
  std::sort(poles.begin(), poles.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return poles;
}

AxisGains AxisGains::Uniform(const ThirdOrderGains& gains) {
  AxisGains g;
  g.k1.setConstant(gains.k1);
  g.k2.setConstant(gains.k2);
  g.k3.setConstant(gains.k3);
  return g;
}

}  // namespace uamp::control
