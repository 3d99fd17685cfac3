#include "uamp/sim/wind.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uamp::sim {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("wind velocity: " + what);
}

// ∫₀^h f(τ) dτ by 4 panels of 8-point Gauss–Legendre (the integrands are polynomials times
// exponentials: exact to rounding while h is below the filter's time constant, and still to ~1e-9
// relative at h = 5 T).
template <typename F>
Eigen::Matrix2d Integrate(double h, const F& f) {
  static constexpr double kNodes[] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                      -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                      0.7966664774136267,  0.9602898564975363};
  static constexpr double kWeights[] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                        0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                        0.2223810344533745, 0.1012285362903763};
  constexpr int kPanels = 4;
  const double panel = h / kPanels;
  Eigen::Matrix2d sum = Eigen::Matrix2d::Zero();
  for (int p = 0; p < kPanels; ++p) {
    const double mid = (p + 0.5) * panel;
    for (int k = 0; k < 8; ++k) sum += kWeights[k] * 0.5 * panel * f(mid + 0.5 * panel * kNodes[k]);
  }
  return sum;
}

}  // namespace

double AxialInflowThrustFactor(double hover_induced_velocity, double axial_inflow,
                               double max_gain) {
  if (!(hover_induced_velocity > 0.0)) return 1.0;
  return std::clamp(1.0 - axial_inflow / (2.0 * hover_induced_velocity), 0.0, max_gain);
}

double DrydenTurbulence::Psd(int axis, double sigma, double length_scale, double airspeed,
                             double omega) {
  const double a = length_scale * omega / airspeed;
  if (axis == 0) return sigma * sigma * (2.0 * length_scale / (M_PI * airspeed)) / (1.0 + a * a);
  return sigma * sigma * (length_scale / (M_PI * airspeed)) * (1.0 + 3.0 * a * a) /
         ((1.0 + a * a) * (1.0 + a * a));
}

DrydenTurbulence::Filter DrydenTurbulence::MakeFilter(int axis, double sigma, double length_scale,
                                                      double airspeed, double step_s,
                                                      std::mt19937* rng,
                                                      std::normal_distribution<double>* normal) {
  Filter f;
  const double T = length_scale / airspeed;  // the filter's time constant [s]
  Eigen::Matrix2d stationary = Eigen::Matrix2d::Zero();
  if (axis == 0) {
    // H_u = σ √(2T/π) / (1 + T s): an Ornstein–Uhlenbeck process of variance σ², here with unit
    // variance in the state and σ in the output.
    const double a = std::exp(-step_s / T);
    f.transition(0, 0) = a;
    f.noise(0, 0) = std::sqrt(1.0 - a * a);
    f.output << sigma, 0.0;
    stationary(0, 0) = 1.0;
  } else {
    // H = K (1 + √3 T s) / (1 + T s)², K = σ √(T/π): controllable form
    //   A = [0 1; −1/T² −2/T], B = [0; 1], C = K/T² [1, √3 T], white noise of intensity π
    // (one-sided PSD 1 per rad/s). A has the double eigenvalue λ = −1/T, so e^{Aτ} = e^{λτ}(I + τ(A
    // − λI)) and e^{Aτ}B = e^{−τ/T} [τ, 1 − τ/T].
    const double lambda = -1.0 / T;
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -1.0 / (T * T), -2.0 / T;
    const Eigen::Matrix2d N = A - lambda * Eigen::Matrix2d::Identity();
    f.transition = std::exp(lambda * step_s) * (Eigen::Matrix2d::Identity() + step_s * N);
    const Eigen::Matrix2d Q = Integrate(step_s, [T](double tau) {
      const Eigen::Vector2d g = std::exp(-tau / T) * Eigen::Vector2d(tau, 1.0 - tau / T);
      return Eigen::Matrix2d(M_PI * g * g.transpose());
    });
    const Eigen::LLT<Eigen::Matrix2d> llt(Q);
    Require(llt.info() == Eigen::Success, "the turbulence filter's noise covariance is singular");
    f.noise = llt.matrixL();
    const double K = sigma * std::sqrt(T / M_PI);
    f.output << K / (T * T), K * std::sqrt(3.0) / T;
    // A P + P Aᵀ + π B Bᵀ = 0: P = diag(π T³ / 4, π T / 4).
    stationary(0, 0) = M_PI * T * T * T / 4.0;
    stationary(1, 1) = M_PI * T / 4.0;
  }
  // Started stationary: x₀ ~ N(0, P∞) (P∞ diagonal in both forms).
  const double e0 = (*normal)(*rng);
  const double e1 = (*normal)(*rng);
  f.state << std::sqrt(stationary(0, 0)) * e0, std::sqrt(stationary(1, 1)) * e1;
  return f;
}

DrydenTurbulence::DrydenTurbulence(const planner::WindTurbulence& options, double airspeed,
                                   double step_s)
    : airspeed_(airspeed), step_s_(step_s), rng_(options.seed) {
  Require(std::isfinite(airspeed) && airspeed > 0.0, "the turbulence's airspeed must be > 0");
  Require(std::isfinite(step_s) && step_s > 0.0, "the step must be > 0");
  for (int k = 0; k < 3; ++k) {
    Require(std::isfinite(options.sigma_m_s[k]) && options.sigma_m_s[k] >= 0.0,
            "turbulence sigma_m_s must be >= 0");
    Require(std::isfinite(options.length_scale_m[k]) && options.length_scale_m[k] > 0.0,
            "turbulence length_scale_m must be > 0");
  }
  for (int k = 0; k < 3; ++k) {
    filters_[k] = MakeFilter(k, options.sigma_m_s[k], options.length_scale_m[k], airspeed, step_s,
                             &rng_, &normal_);
  }
}

Eigen::Vector3d DrydenTurbulence::Velocity() const {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = filters_[k].output * filters_[k].state;
  return v;
}

void DrydenTurbulence::Advance() {
  for (Filter& f : filters_) {
    const double e0 = normal_(rng_);
    const double e1 = normal_(rng_);
    f.state = f.transition * f.state + f.noise * Eigen::Vector2d(e0, e1);
  }
}

Eigen::Vector3d WindField::GustVelocity(const planner::WindGust& gust, double t) {
  const double since = t - gust.start_s;
  if (since < 0.0 || since > gust.duration_s) return Eigen::Vector3d::Zero();
  return 0.5 * gust.amplitude_m_s * (1.0 - std::cos(2.0 * M_PI * since / gust.duration_s)) *
         gust.direction_W;
}

Eigen::Matrix3d WindField::TurbulenceAxes(const Eigen::Vector3d& mean_W) {
  Eigen::Vector3d u(mean_W.x(), mean_W.y(), 0.0);
  u = u.norm() > 1e-9 ? Eigen::Vector3d(u.normalized()) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d w = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R;
  R.col(0) = u;
  R.col(1) = w.cross(u);
  R.col(2) = w;
  return R;
}

double WindField::TurbulenceAirspeed(const planner::WindVelocity& options) {
  if (options.turbulence && options.turbulence->airspeed_m_s > 0.0) {
    return options.turbulence->airspeed_m_s;
  }
  return std::max(options.mean_W.norm(), 1.0);
}

WindField::WindField(const planner::WindVelocity& options, double step_s)
    : options_(options), step_s_(step_s) {
  Require(options.mean_W.allFinite(), "the mean must be finite");
  Require(std::isfinite(step_s) && step_s > 0.0, "the step must be > 0");
  if (options.gust) {
    const planner::WindGust& g = *options.gust;
    Require(std::isfinite(g.start_s) && std::isfinite(g.amplitude_m_s) && g.direction_W.allFinite(),
            "the gust's values must be finite");
    Require(std::isfinite(g.duration_s) && g.duration_s > 0.0, "the gust's duration must be > 0");
    Require(std::abs(g.direction_W.norm() - 1.0) < 1e-6,
            "the gust's direction must be a unit vector");
  }
  R_WT_ = TurbulenceAxes(options.mean_W);
  if (options.turbulence)
    turbulence_.emplace(*options.turbulence, TurbulenceAirspeed(options), step_s);
}

Eigen::Vector3d WindField::Velocity() const {
  Eigen::Vector3d v = options_.mean_W;
  if (options_.gust) v += GustVelocity(*options_.gust, time_);
  if (turbulence_) v += R_WT_ * turbulence_->Velocity();
  return v;
}

void WindField::Advance() {
  time_ += step_s_;
  if (turbulence_) turbulence_->Advance();
}

}  // namespace uamp::sim
