#include "uamp/sim/downwash.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uamp::sim {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("downwash parameters: " + what);
}

}  // namespace

DownwashModel::DownwashModel(const DownwashParameters& parameters) : parameters_(parameters) {
  const DownwashParameters& p = parameters_;
  Require(std::isfinite(p.air_density) && p.air_density > 0.0, "air_density must be > 0");
  Require(std::isfinite(p.disc_radius) && p.disc_radius > 0.0, "disc_radius must be > 0");
  Require(std::isfinite(p.contraction) && p.contraction > 0.0, "contraction must be > 0");
  Require(std::isfinite(p.spread_half_angle) && p.spread_half_angle >= 0.0 &&
              p.spread_half_angle < M_PI / 2,
          "spread_half_angle must be in [0, pi/2)");
  Require(std::isfinite(p.body_drag_coefficient) && p.body_drag_coefficient > 0.0,
          "body_drag_coefficient must be > 0");
}

double DownwashModel::HoverInducedVelocity(double thrust) const {
  if (!(thrust > 0.0)) return 0.0;
  const double area = M_PI * parameters_.disc_radius * parameters_.disc_radius;
  return std::sqrt(thrust / (2.0 * parameters_.air_density * area));
}

double DownwashModel::WakeRadius(double s) const {
  return parameters_.contraction * parameters_.disc_radius +
         std::max(s, 0.0) * std::tan(parameters_.spread_half_angle);
}

DownwashModel::WakePoint DownwashModel::Locate(const WakeSource& source,
                                               const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d w = -source.thrust_axis_W;
  const Eigen::Vector3d x = p_W - source.p_W;
  WakePoint point;
  point.s = x.dot(w);
  point.r = (x - point.s * w).norm();
  point.wake_radius = WakeRadius(point.s);
  return point;
}

double DownwashModel::AxialSpeed(double thrust, double wake_radius) const {
  // Momentum flux conserved along the jet: ρ π R_w² V² = T.
  return std::sqrt(thrust / (parameters_.air_density * M_PI * wake_radius * wake_radius));
}

Eigen::Vector3d DownwashModel::WakeVelocity(const WakeSource& source,
                                            const Eigen::Vector3d& p_W) const {
  if (!(source.thrust > 0.0)) return Eigen::Vector3d::Zero();
  const WakePoint point = Locate(source, p_W);
  if (point.s <= 0.0 || point.r >= point.wake_radius) return Eigen::Vector3d::Zero();
  return -AxialSpeed(source.thrust, point.wake_radius) * source.thrust_axis_W;
}

double DownwashModel::DiscIntersectionArea(double a, double b, double d) {
  if (a <= 0.0 || b <= 0.0 || d >= a + b) return 0.0;
  if (d <= std::abs(a - b)) {
    const double smaller = std::min(a, b);
    return M_PI * smaller * smaller;
  }
  // Two circular segments (the lens).
  const double alpha = std::acos(std::clamp((d * d + a * a - b * b) / (2.0 * d * a), -1.0, 1.0));
  const double beta = std::acos(std::clamp((d * d + b * b - a * a) / (2.0 * d * b), -1.0, 1.0));
  return a * a * (alpha - std::sin(2.0 * alpha) / 2.0) +
         b * b * (beta - std::sin(2.0 * beta) / 2.0);
}

double DownwashModel::Overlap(const WakeSource& source, const Eigen::Vector3d& p_W,
                              double radius) const {
  if (!(radius > 0.0)) return 0.0;
  const WakePoint point = Locate(source, p_W);
  if (point.s <= 0.0) return 0.0;
  return std::clamp(
      DiscIntersectionArea(point.wake_radius, radius, point.r) / (M_PI * radius * radius), 0.0,
      1.0);
}

double DownwashModel::ThrustFactor(std::span<const WakeSource> sources, std::size_t j) const {
  const WakeSource& self = sources[j];
  const double v_h = HoverInducedVelocity(self.thrust);
  if (v_h <= 0.0) return 1.0;  // no thrust to lose
  double inflow = 0.0;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const WakeSource& other = sources[i];
    if (i == j || !(other.thrust > 0.0)) continue;
    const double phi = Overlap(other, self.p_W, parameters_.disc_radius);
    if (phi <= 0.0) continue;
    // The other's air moves along w_i = −d_i; it enters j's intake when w_i · (−d_j) > 0.
    const double alignment = other.thrust_axis_W.dot(self.thrust_axis_W);
    if (alignment <= 0.0) continue;
    const WakePoint point = Locate(other, self.p_W);
    inflow += phi * AxialSpeed(other.thrust, point.wake_radius) * alignment;
  }
  return std::max(0.0, 1.0 - inflow / (2.0 * v_h));
}

Eigen::Vector3d DownwashModel::BodyForce(std::span<const WakeSource> sources,
                                         const Eigen::Vector3d& p_W, double area,
                                         std::size_t skip) const {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  if (!(area > 0.0)) return force;
  const double radius = std::sqrt(area / M_PI);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const WakeSource& source = sources[i];
    if (i == skip || !(source.thrust > 0.0)) continue;
    const double phi = Overlap(source, p_W, radius);
    if (phi <= 0.0) continue;
    const double speed = AxialSpeed(source.thrust, Locate(source, p_W).wake_radius);
    force -= 0.5 * parameters_.air_density * parameters_.body_drag_coefficient * area * phi *
             speed * speed * source.thrust_axis_W;
  }
  return force;
}

}  // namespace uamp::sim
