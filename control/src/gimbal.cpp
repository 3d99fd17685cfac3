#include "uamp/control/gimbal.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uamp/model/demand.h"

namespace uamp::control {

Eigen::Vector3d MotorPosition(const QuadcopterParameters& quad, int motor) {
  UAMP_DEMAND(motor >= 0 && motor < kMotorsPerGenerator, "motor index out of range");
  // At 45° + 90°·motor: (cos, sin) of those angles are (±1/√2, ±1/√2).
  constexpr double kSx[kMotorsPerGenerator] = {1.0, -1.0, -1.0, 1.0};
  constexpr double kSy[kMotorsPerGenerator] = {1.0, 1.0, -1.0, -1.0};
  const double a = quad.motor_arm_length * M_SQRT1_2;
  return {kSx[motor] * a, kSy[motor] * a, 0.0};
}

double MotorSpin(int motor) { return motor % 2 == 0 ? 1.0 : -1.0; }

Eigen::Vector4d RotorWrenchFromMotors(const QuadcopterParameters& quad, const MotorThrusts& t) {
  Eigen::Vector4d w = Eigen::Vector4d::Zero();
  for (int j = 0; j < kMotorsPerGenerator; ++j) {
    const Eigen::Vector3d p = MotorPosition(quad, j);
    w[0] += t[j];
    w[1] += p.y() * t[j];
    w[2] -= p.x() * t[j];
    w[3] += MotorSpin(j) * quad.yaw_moment_coefficient * t[j];
  }
  return w;
}

MixResult MixMotors(const QuadcopterParameters& quad, double thrust, double tau_x, double tau_y,
                    double tau_z) {
  const double a = quad.motor_arm_length / std::sqrt(2.0);
  const double k = quad.yaw_moment_coefficient;
  const double t_max = quad.motor_max_thrust;
  // Orthogonal rows: t = T/4 + d with d the torque part (B⁻¹ = Bᵀ diag(1/4, 1/4a², 1/4a², 1/4k²)).
  const double x = tau_x / (4.0 * a), y = tau_y / (4.0 * a), z = tau_z / (4.0 * k);
  std::array<double, kMotorsPerGenerator> d = {x - y + z, x + y - z, -x + y + z, -x - y - z};
  MixResult r;
  const double T = std::clamp(thrust, 0.0, kMotorsPerGenerator * t_max);
  r.saturated = T != thrust;
  const double lowest = *std::min_element(d.begin(), d.end());
  const double highest = *std::max_element(d.begin(), d.end());
  double collective = T / kMotorsPerGenerator;
  if (highest - lowest > t_max) {
    // The torques alone exceed the motors' range: scale them, lowest motor at zero.
    const double scale = t_max / (highest - lowest);
    for (double& v : d) v *= scale;
    collective = -lowest * scale;
    r.saturated = true;
  } else if (collective + lowest < 0.0 || collective + highest > t_max) {
    // Keep the torques, move the collective thrust into range.
    collective = std::clamp(collective, -lowest, t_max - highest);
    r.saturated = true;
  }
  for (int j = 0; j < kMotorsPerGenerator; ++j) {
    r.motor_thrust[j] = std::clamp(collective + d[j], 0.0, t_max);
  }
  r.achieved = RotorWrenchFromMotors(quad, r.motor_thrust);
  return r;
}

GimbalController::GimbalController(const PlatformModel& platform, int generator,
                                   const GimbalOptions& options)
    : quad_(platform.quadcopter()), options_(options) {
  if (generator < 0 || generator >= kNumGenerators) {
    throw std::invalid_argument("generator index must be 0.." + std::to_string(kNumGenerators - 1));
  }
  for (const ThirdOrderGains* g : {&options.tilt, &options.twist}) {
    if (!(g->k1 > 0.0 && g->k2 > 0.0 && g->k3 >= 0.0 && g->k1 * g->k2 > g->k3)) {
      throw std::invalid_argument("gimbal gains give an unstable loop");
    }
  }
  if (!(options.max_integral >= 0.0)) throw std::invalid_argument("gimbal integral bound < 0");
  I_rotor_ = platform.generator(generator).rotor.InertiaAboutOrigin();
  tilt_continuous_ = platform.generator(generator).tilt.unbounded();
  max_thrust_ = platform.generator(generator).max_thrust;
  if (!(TwistInertia() > 0.0 && TiltInertia(0.0) > 0.0)) {
    throw std::invalid_argument("generator " + platform.generator(generator).name +
                                " has no rotational inertia about its gimbal axes");
  }
}

double GimbalController::TiltInertia(double beta) const {
  const Eigen::Vector3d axis(std::cos(beta), 0.0, std::sin(beta));
  return axis.dot(I_rotor_ * axis);
}

double GimbalController::TwistInertia() const { return I_rotor_(1, 1); }

void GimbalController::Update(const GeneratorCommand& command, const GimbalMeasurement& m,
                              double dt, GimbalWorkspace* ws, GimbalOutput* out) const {
  UAMP_DEMAND(dt > 0.0, "the gimbal loop period must be positive");
  // A continuous tilt joint (the bundled gimbals turn all the way round): the error is the shorter
  // way round, else a command of +3.1 rad read against a measured −3.1 rad would swing the
  // quadcopter a whole turn (inverted flight sits exactly there).
  double e_alpha = command.alpha - m.alpha;
  if (tilt_continuous_) e_alpha = std::remainder(e_alpha, 2.0 * M_PI);
  const double e_beta = command.beta - m.beta;
  const ThirdOrderGains& ga = options_.tilt;
  const ThirdOrderGains& gb = options_.twist;
  const double tau_alpha =
      TiltInertia(m.beta) * (ga.k2 * e_alpha - ga.k1 * m.alpha_rate + ga.k3 * ws->alpha_integral);
  const double tau_beta =
      TwistInertia() * (gb.k2 * e_beta - gb.k1 * m.beta_rate + gb.k3 * ws->beta_integral);
  const double a = quad_.motor_arm_length / std::sqrt(2.0);
  const double k = quad_.yaw_moment_coefficient;
  const double c = std::cos(m.beta), s = std::sin(m.beta);
  const double D = a * a * c * c + k * k * s * s;
  const MixResult mix = MixMotors(quad_, command.thrust, tau_alpha * c * a * a / D, tau_beta,
                                  tau_alpha * s * k * k / D);
  out->motor_thrust = mix.motor_thrust;
  out->thrust = mix.achieved[0];
  out->tilt_torque = c * mix.achieved[1] + s * mix.achieved[3];
  out->twist_torque = mix.achieved[2];
  out->tilt_torque_command = tau_alpha;
  out->twist_torque_command = tau_beta;
  out->saturated = mix.saturated || command.thrust > max_thrust_;
  if (!mix.saturated) {
    ws->alpha_integral = std::clamp(ws->alpha_integral + dt * e_alpha, -options_.max_integral,
                                    options_.max_integral);
    ws->beta_integral = std::clamp(ws->beta_integral + dt * e_beta, -options_.max_integral,
                                   options_.max_integral);
  }
}

}  // namespace uamp::control
