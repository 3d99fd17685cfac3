// Motor mixing (round trip, limits, torque priority) and the gimbal loops in closed loop with the
// quadcopter's rigid-body dynamics on its passive two-axis gimbal.

#include "uamp/control/gimbal.h"

#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <iostream>
#include <random>

#include "test_platform.h"
#include "test_util.h"

namespace uamp::control {
namespace {

TEST(Mixing, RoundTripWhenWithinTheMotorRange) {
  const QuadcopterParameters quad;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0, torques_kept = 0;
  for (int k = 0; k < 20000; ++k) {
    const double T = 10.4 * std::abs(u(rng));
    const Eigen::Vector3d tau(0.1 * u(rng), 0.1 * u(rng), 0.02 * u(rng));
    const MixResult r = MixMotors(quad, T, tau.x(), tau.y(), tau.z());
    for (double t : r.motor_thrust) ASSERT_TRUE(t >= 0.0 && t <= quad.motor_max_thrust) << t;
    ASSERT_TRUE(test::MatricesNear(r.achieved, RotorWrenchFromMotors(quad, r.motor_thrust), 1e-15));
    if (!r.saturated) {
      ++checked;
      ASSERT_TRUE(test::MatricesNear(r.achieved, Eigen::Vector4d(T, tau.x(), tau.y(), tau.z()), 1e-12));
    } else if ((r.achieved.tail<3>() - tau).cwiseAbs().maxCoeff() <= 1e-12) {
      // Torques kept: the collective moved, by as little as the motor range allows. Raised: the
      // lowest motor sits at zero; lowered: the highest at t_max.
      ++torques_kept;
      const auto [lowest, highest] =
          std::minmax_element(r.motor_thrust.begin(), r.motor_thrust.end());
      if (r.achieved[0] > T + 1e-12) {
        ASSERT_NEAR(*lowest, 0.0, 1e-12) << "T " << T << " achieved " << r.achieved[0];
      } else {
        ASSERT_LT(r.achieved[0], T) << "saturated without any change";
        ASSERT_NEAR(*highest, quad.motor_max_thrust, 1e-12) << "T " << T;
      }
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_GT(torques_kept, 1000);
  std::cout << checked << " exact mixes, " << torques_kept << " with the collective moved\n";
}

TEST(Mixing, SaturationKeepsTheTorquesAndMovesTheThrust) {
  const QuadcopterParameters quad;
  // Full thrust and a roll torque: the torque is kept, the thrust reduced.
  MixResult r = MixMotors(quad, 10.4, 0.05, 0.0, 0.0);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.achieved[1], 0.05, 1e-12);
  EXPECT_LT(r.achieved[0], 10.4);
  // Zero thrust and a pitch torque: the collective is raised so that the torque exists.
  r = MixMotors(quad, 0.0, 0.0, 0.03, 0.0);
  EXPECT_NEAR(r.achieved[2], 0.03, 1e-12);
  // A torque beyond any motor set: scaled, direction kept.
  r = MixMotors(quad, 5.0, 1.0, 1.0, 0.0);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.achieved[1], r.achieved[2], 1e-12);
  for (double t : r.motor_thrust) EXPECT_TRUE(t >= 0.0 && t <= quad.motor_max_thrust);
}

TEST(Mixing, MotorGeometry) {
  const QuadcopterParameters quad;
  // Motor 0 at +45°: pushing it alone rolls +x, pitches −y (τ = p × f).
  MotorThrusts t{1.0, 0.0, 0.0, 0.0};
  const Eigen::Vector4d w = RotorWrenchFromMotors(quad, t);
  const Eigen::Vector3d p = MotorPosition(quad, 0);
  const Eigen::Vector3d torque = p.cross(Eigen::Vector3d(0, 0, 1.0));
  EXPECT_NEAR(p.norm(), quad.motor_arm_length, 1e-15);
  EXPECT_NEAR(w[1], torque.x(), 1e-15);
  EXPECT_NEAR(w[2], torque.y(), 1e-15);
  EXPECT_NEAR(w[3], quad.yaw_moment_coefficient, 1e-15);
}

// The quadcopter on its gimbal: rotor angular velocity Ω = α̇ (cos β, 0, sin β) + β̇ ŷ, inertia
// diag(I1, I2, I3) about the gimbal centre; Lagrange's equations
//   (I1 cos²β + I3 sin²β) α̈ + 2 (I3 − I1) sin β cos β α̇ β̇ = Q_α,
//   I2 β̈ − (I3 − I1) sin β cos β α̇² = Q_β,
// with Q_α = (cos β, 0, sin β)·τ_r and Q_β = τ_r,y from the motor thrusts.
struct GimbalState {
  double alpha = 0, beta = 0, alpha_rate = 0, beta_rate = 0;
};

GimbalState GimbalStep(const Eigen::Vector3d& I, const QuadcopterParameters& quad,
                       const MotorThrusts& t, const GimbalState& x, double h) {
  const Eigen::Vector4d w = RotorWrenchFromMotors(quad, t);
  const auto f = [&](const GimbalState& s) {
    const double c = std::cos(s.beta), sn = std::sin(s.beta);
    const double Qa = c * w[1] + sn * w[3], Qb = w[2];
    const double dda = (Qa - 2 * (I[2] - I[0]) * sn * c * s.alpha_rate * s.beta_rate) /
                       (I[0] * c * c + I[2] * sn * sn);
    const double ddb = (Qb + (I[2] - I[0]) * sn * c * s.alpha_rate * s.alpha_rate) / I[1];
    return GimbalState{s.alpha_rate, s.beta_rate, dda, ddb};
  };
  const auto add = [](const GimbalState& s, const GimbalState& d, double k) {
    return GimbalState{s.alpha + k * d.alpha, s.beta + k * d.beta, s.alpha_rate + k * d.alpha_rate,
                       s.beta_rate + k * d.beta_rate};
  };
  const GimbalState k1 = f(x), k2 = f(add(x, k1, h / 2)), k3 = f(add(x, k2, h / 2)),
                    k4 = f(add(x, k3, h));
  GimbalState n = x;
  n.alpha += h / 6 * (k1.alpha + 2 * k2.alpha + 2 * k3.alpha + k4.alpha);
  n.beta += h / 6 * (k1.beta + 2 * k2.beta + 2 * k3.beta + k4.beta);
  n.alpha_rate += h / 6 * (k1.alpha_rate + 2 * k2.alpha_rate + 2 * k3.alpha_rate + k4.alpha_rate);
  n.beta_rate += h / 6 * (k1.beta_rate + 2 * k2.beta_rate + 2 * k3.beta_rate + k4.beta_rate);
  return n;
}

TEST(GimbalLoop, TracksStepsOnTheCoupledGimbalWithinMotorLimits) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  const GimbalController controller(platform, 2);
  GimbalWorkspace ws = controller.MakeWorkspace();
  GimbalOutput out;
  const Eigen::Vector3d I = platform.generator(2).rotor.InertiaAboutOrigin().diagonal();
  GimbalState x;
  const double dt = 0.002;
  GeneratorCommand command{3.0, 0.0, 0.0};
  const std::array<std::array<double, 2>, 4> steps = {
      {{0.6, -0.4}, {-1.2, 0.8}, {2.5, 1.2}, {0.2, -1.3}}};
  double previous_alpha = 0.0;
  for (const auto& target : steps) {
    command.alpha = target[0];
    command.beta = target[1];
    for (int k = 0; k < 750; ++k) {  // 1.5 s per step.
      controller.Update(command, {x.alpha, x.beta, x.alpha_rate, x.beta_rate}, dt, &ws, &out);
      for (double t : out.motor_thrust) ASSERT_TRUE(t >= 0.0 && t <= 2.6) << t;
      for (int s = 0; s < 20; ++s) x = GimbalStep(I, controller.quadcopter(), out.motor_thrust, x, dt / 20);
    }
    // The bundled tilt joints are continuous: α and α ± 2π are the same attitude, and the loop takes
    // the shorter way (−1.2 → 2.5 goes 2.58 rad down to −3.78, not 3.7 rad up).
    EXPECT_NEAR(std::remainder(x.alpha - target[0], 2.0 * M_PI), 0.0, 1e-4) << "alpha " << x.alpha;
    EXPECT_LT(std::abs(x.alpha - previous_alpha), M_PI + 1e-3) << "the long way round";
    previous_alpha = x.alpha;
    EXPECT_NEAR(x.beta, target[1], 1e-4);
    EXPECT_NEAR(out.thrust, 3.0, 1e-9);  // Settled: no saturation, thrust as commanded.
  }
}

// A small tilt step at β = 0 (decoupled axis): the error follows the placed poles.
TEST(GimbalLoop, SmallTiltStepFollowsThePlacedPoles) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  const GimbalController controller(platform, 0);
  GimbalWorkspace ws = controller.MakeWorkspace();
  GimbalOutput out;
  const Eigen::Vector3d I = platform.generator(0).rotor.InertiaAboutOrigin().diagonal();
  GimbalState x;
  const double dt = 0.002, step = 0.05;
  const ThirdOrderGains g = GimbalOptions{}.tilt;
  // Discrete prediction with the torque held over each 2 ms period, state [∫e, e, ė].
  Eigen::Matrix3d Phi;
  Phi << 1, dt, 0, -dt * dt / 2 * g.k3, 1 - dt * dt / 2 * g.k2, dt - dt * dt / 2 * g.k1, -dt * g.k3,
      -dt * g.k2, 1 - dt * g.k1;
  Eigen::Vector3d predicted(0.0, step, 0.0);
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    worst = std::max(worst, std::abs((step - x.alpha) - predicted[1]));
    controller.Update({3.0, step, 0.0}, {x.alpha, x.beta, x.alpha_rate, x.beta_rate}, dt, &ws, &out);
    ASSERT_FALSE(out.saturated);
    for (int s = 0; s < 20; ++s) x = GimbalStep(I, controller.quadcopter(), out.motor_thrust, x, dt / 20);
    predicted = Phi * predicted;
  }
  EXPECT_LT(worst, 1e-9 * step + 1e-12) << "deviation from the discrete prediction";
  EXPECT_NEAR(x.beta, 0.0, 1e-12);
}

}  // namespace
}  // namespace uamp::control
