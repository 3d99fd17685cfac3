// The high-level controller in closed loop with the platform dynamics it models (integrated here
// with RK4, no physics engine): step and circular references, the error responses predicted by
// the placed poles (exactly, in discrete time, for position), and pole placement itself.

#include "uamp/control/vehicle_controller.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <iostream>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "test_platform.h"
#include "test_util.h"
#include "uamp/control/dynamics.h"
#include "uamp/control/reference.h"
#include "uamp/model/math.h"

namespace uamp::control {
namespace {

struct PlantState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
};

// One RK4 step of the platform dynamics (arm frozen) under a constant body wrench.
PlantState Step(const PlatformModel& platform, PlatformDynamicsModel model,
                const Eigen::Vector3d& p_BC, const Eigen::Matrix3d& I_BO, const PlantState& x,
                const Vector6d& u, double h) {
  struct Derivative {
    Eigen::Vector3d dp, dv;
    Eigen::Matrix3d dR;
    Eigen::Vector3d dw;
  };
  const auto f = [&](const PlantState& s) {
    const PlatformAcceleration a =
        CalcPlatformAcceleration(model, platform.mass(), p_BC, I_BO, s.R, s.w, u);
    return Derivative{s.v, a.a_WB, s.R * planner::Skew(s.w), a.dw_BB};
  };
  const auto add = [](const PlantState& s, const Derivative& d, double k) {
    return PlantState{s.p + k * d.dp, s.v + k * d.dv, s.R + k * d.dR, s.w + k * d.dw};
  };
  const Derivative k1 = f(x);
  const Derivative k2 = f(add(x, k1, h / 2));
  const Derivative k3 = f(add(x, k2, h / 2));
  const Derivative k4 = f(add(x, k3, h));
  PlantState next = x;
  next.p += h / 6 * (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp);
  next.v += h / 6 * (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv);
  next.R += h / 6 * (k1.dR + 2 * k2.dR + 2 * k3.dR + k4.dR);
  next.w += h / 6 * (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw);
  // Back onto SO(3) (the drift is O(h⁵) per step).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(next.R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  next.R = svd.matrixU() * svd.matrixV().transpose();
  return next;
}

VehicleState Measure(const PlantState& x) { return {x.p, x.v, x.R, x.w}; }

const Eigen::Vector3d kArm(0.4, -0.7, 0.3);  // A bent arm: the centre of mass is off the z axis.

// Exact discrete-time error response of one axis with the controller at period dt and the
// acceleration held between updates: state [∫e, e, ė].
Eigen::Matrix3d DiscreteErrorMatrix(double k1, double k2, double k3, double dt) {
  // ë_k = −(k1 ė_k + k2 e_k + k3 I_k);  e⁺ = e + dt ė + dt²/2 ë;  ė⁺ = ė + dt ë;  I⁺ = I + dt e.
  Eigen::Matrix3d Phi;
  Phi << 1, dt, 0,                                                          //
      -dt * dt / 2 * k3, 1 - dt * dt / 2 * k2, dt - dt * dt / 2 * k1,       //
      -dt * k3, -dt * k2, 1 - dt * k1;
  return Phi;
}

TEST(Gains, PolePlacementRoundTrip) {
  const std::array<std::complex<double>, 3> poles = {std::complex<double>(-2.0, 0.0),
                                                     std::complex<double>(-2.4, 1.8),
                                                     std::complex<double>(-2.4, -1.8)};
  const ThirdOrderGains g = GainsFromPoles(poles);
  const ThirdOrderGains h = GainsFromPoles(2.0, 3.0, 0.8);
  EXPECT_NEAR(g.k1, h.k1, 1e-12);
  EXPECT_NEAR(g.k2, h.k2, 1e-12);
  EXPECT_NEAR(g.k3, h.k3, 1e-12);
  const auto back = PolesFromGains(g);
  for (int i = 0; i < 3; ++i) {
    double best = 1e9;
    for (const auto& p : poles) best = std::min(best, std::abs(back[i] - p));
    EXPECT_LT(best, 1e-9) << back[i];
  }
  EXPECT_THAT([] { GainsFromPoles({std::complex<double>(1, 0), {-1, 0}, {-1, 0}}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("negative real")));
  EXPECT_THAT([] { GainsFromPoles({std::complex<double>(-1, 1), {-1, 2}, {-1, 0}}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("conjugate")));
}

TEST(Dynamics, WrenchAndAccelerationAreInverse) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    Eigen::Vector3d p_BC;
    Eigen::Matrix3d I_BO;
    platform.CalcMassProperties(2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)), &p_BC, &I_BO);
    const Eigen::Matrix3d R = planner::ExpSO3(3.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Eigen::Vector3d w(u(rng), u(rng), u(rng)), a(u(rng), u(rng), u(rng)), dw(u(rng), u(rng), u(rng));
    for (auto model : {PlatformDynamicsModel::kSimplified, PlatformDynamicsModel::kRigidBody}) {
      const Vector6d wrench = CalcPlatformWrench(model, platform.mass(), p_BC, I_BO, R, w, a, dw);
      const PlatformAcceleration back =
          CalcPlatformAcceleration(model, platform.mass(), p_BC, I_BO, R, w, wrench);
      ASSERT_TRUE(test::MatricesNear(back.a_WB, a, 1e-12)) << PlatformDynamicsModelName(model);
      ASSERT_TRUE(test::MatricesNear(back.dw_BB, dw, 1e-11)) << PlatformDynamicsModelName(model);
    }
  }
}

// On the model it linearises, the position error follows the discrete-time closed loop of the
// placed poles exactly (controller at 100 Hz, wrench held between updates), for both models.
TEST(VehicleController, PositionStepFollowsThePlacedPolesExactly) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  for (auto model : {PlatformDynamicsModel::kSimplified, PlatformDynamicsModel::kRigidBody}) {
    VehicleControllerOptions options;
    options.model = model;
    options.max_position_integral.setConstant(100.0);
    const VehicleController controller(platform, options);
    VehicleControllerWorkspace ws = controller.MakeWorkspace();
    VehicleCommand out;
    Eigen::Vector3d p_BC;
    Eigen::Matrix3d I_BO;
    platform.CalcMassProperties(kArm, &p_BC, &I_BO);
    VehicleReference ref;
    ref.p_WB = Eigen::Vector3d(0.3, -0.2, 0.5);
    // Hold a pitched attitude: the thrust is not along the body z axis.
    ref.R_WB = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()).toRotationMatrix();
    PlantState x;
    x.R = ref.R_WB;
    const double dt = 0.01;
    const int substeps = 10;
    const auto& g = options.position;
    double worst = 0.0;
    for (int k = 0; k < 800; ++k) {
      // Prediction: Φ^k [0, e0, 0] per axis.
      for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Matrix3d Phi = DiscreteErrorMatrix(g.k1[axis], g.k2[axis], g.k3[axis], dt);
        Eigen::Vector3d predicted(0.0, ref.p_WB[axis], 0.0);
        for (int j = 0; j < k; ++j) predicted = Phi * predicted;
        worst = std::max(worst, std::abs((ref.p_WB[axis] - x.p[axis]) - predicted[1]));
      }
      out = controller.Update(Measure(x), ref, kArm, dt, &ws);
      ASSERT_EQ(out.status, AllocationStatus::kExact) << "step " << k;
      for (int s = 0; s < substeps; ++s) {
        x = Step(platform, model, p_BC, I_BO, x, out.wrench_achieved_B, dt / substeps);
      }
    }
    std::cout << PlatformDynamicsModelName(model)
              << ": worst deviation from the discrete prediction " << worst << " m\n";
    EXPECT_LT(worst, 1e-9) << PlatformDynamicsModelName(model);
    EXPECT_TRUE(test::MatricesNear(x.p, ref.p_WB, 1e-6));
    // The discrete poles are the placed continuous ones sampled: Φ = I + dt A + O(dt²) with A the
    // companion matrix of s³ + k1 s² + k2 s + k3, so z = exp(s dt) + O((ρ dt)²), ρ the largest
    // |s|; and the deviation shrinks with dt² (checked at dt/10).
    for (int axis = 0; axis < 3; ++axis) {
      const auto poles = PolesFromGains({g.k1[axis], g.k2[axis], g.k3[axis]});
      double rho = 0.0;
      for (const std::complex<double>& s : poles) rho = std::max(rho, std::abs(s));
      for (const double h : {dt, dt / 10}) {
        const Eigen::Vector3cd z =
            DiscreteErrorMatrix(g.k1[axis], g.k2[axis], g.k3[axis], h).eigenvalues();
        for (const std::complex<double>& s : poles) {
          double best = 1e9;
          for (int i = 0; i < 3; ++i) best = std::min(best, std::abs(z[i] - std::exp(s * h)));
          EXPECT_LT(best, 2.0 * (rho * h) * (rho * h)) << "pole " << s << " at dt " << h;
        }
      }
    }
  }
}

// The continuous prediction: a small attitude step (first-order regime of e_R) with the
// controller at 1 kHz.
TEST(VehicleController, AttitudeStepFollowsThePlacedPoles) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  const VehicleController controller(platform);
  VehicleControllerWorkspace ws = controller.MakeWorkspace();
  VehicleCommand out;
  Eigen::Vector3d p_BC;
  Eigen::Matrix3d I_BO;
  platform.CalcMassProperties(kArm, &p_BC, &I_BO);
  const Eigen::Vector3d step = 0.02 * Eigen::Vector3d(0.6, -0.48, 0.64);
  VehicleReference ref;
  ref.R_WB = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  PlantState x;
  x.R = ref.R_WB * planner::ExpSO3(-step);  // e_R ≈ step initially.
  const double dt = 0.001;
  const auto& g = controller.options().attitude;
  Eigen::Matrix3d A;
  A << 0, 1, 0, 0, 0, 1, -g.k3[0], -g.k2[0], -g.k1[0];
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Matrix3d R_err = x.R.transpose() * ref.R_WB;
    const Eigen::Vector3d e_R = 0.5 * planner::Vee(R_err - R_err.transpose());
    const Eigen::Vector3d predicted_state = (A * (k * dt)).exp() * Eigen::Vector3d(0, 1, 0);
    worst = std::max(worst, (e_R - predicted_state[1] * step).norm() / step.norm());
    out = controller.Update(Measure(x), ref, kArm, dt, &ws);
    x = Step(platform, PlatformDynamicsModel::kSimplified, p_BC, I_BO, x,
             out.wrench_achieved_B, dt);
  }
  std::cout << "attitude step: worst deviation from the continuous prediction " << 100 * worst
            << " % of the step\n";
  // Sampling at 1 kHz (k1·dt ≈ 1.7 %) and the O(e²) terms of the SO(3) error.
  EXPECT_LT(worst, 0.03);
}

// The closed loop linearised about a pitched hover with a bent arm (controller at 1 kHz, plant =
// the simplified model, wrench held over each period): the 18 eigenvalues of the one-step map's
// Jacobian (central differences) are the placed poles sampled, z = exp(s dt) + O((ρ dt)²), three
// per loop and axis. Printed back as continuous poles log(z)/dt.
TEST(VehicleController, LinearisedClosedLoopHasThePlacedPoles) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  const VehicleController controller(platform);
  VehicleControllerWorkspace ws = controller.MakeWorkspace();
  Eigen::Vector3d p_BC;
  Eigen::Matrix3d I_BO;
  platform.CalcMassProperties(kArm, &p_BC, &I_BO);
  VehicleReference ref;
  ref.p_WB = Eigen::Vector3d(0.2, -0.1, 1.0);
  ref.R_WB = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  const double dt = 0.001;
  using Vector18d = Eigen::Matrix<double, 18, 1>;
  // State: position and velocity errors, attitude R = R_r Exp(δθ), ω, the two integrators.
  const auto step = [&](const Vector18d& s) {
    PlantState x;
    x.p = ref.p_WB + s.segment<3>(0);
    x.v = s.segment<3>(3);
    x.R = ref.R_WB * planner::ExpSO3(s.segment<3>(6));
    x.w = s.segment<3>(9);
    ws.position_integral = s.segment<3>(12);
    ws.attitude_integral = s.segment<3>(15);
    const VehicleCommand out = controller.Update(Measure(x), ref, kArm, dt, &ws);
    x = Step(platform, PlatformDynamicsModel::kSimplified, p_BC, I_BO, x, out.wrench_B, dt);
    Vector18d next;
    next << x.p - ref.p_WB, x.v, planner::LogSO3(ref.R_WB.transpose() * x.R), x.w,
        ws.position_integral, ws.attitude_integral;
    return next;
  };
  ASSERT_TRUE(test::MatricesNear(step(Vector18d::Zero()), Vector18d::Zero(), 1e-12))
      << "the hover is not an equilibrium";
  Eigen::Matrix<double, 18, 18> jacobian;
  const double h = 1e-6;
  for (int j = 0; j < 18; ++j) {
    const Vector18d e = h * Vector18d::Unit(j);
    jacobian.col(j) = (step(e) - step(-e)) / (2 * h);
  }
  const Eigen::EigenSolver<Eigen::Matrix<double, 18, 18>> solver(jacobian, false);
  std::vector<std::complex<double>> z(solver.eigenvalues().data(),
                                      solver.eigenvalues().data() + 18);
  std::vector<bool> used(18, false);
  for (const AxisGains* loop : {&controller.options().position, &controller.options().attitude}) {
    const char* name = loop == &controller.options().position ? "position" : "attitude";
    for (int axis = 0; axis < 3; ++axis) {
      const auto poles = PolesFromGains({loop->k1[axis], loop->k2[axis], loop->k3[axis]});
      double rho = 0.0;
      for (const std::complex<double>& s : poles) rho = std::max(rho, std::abs(s));
      for (const std::complex<double>& s : poles) {
        const std::complex<double> expected = std::exp(s * dt);
        int best = -1;
        for (int i = 0; i < 18; ++i) {
          if (!used[i] && (best < 0 || std::abs(z[i] - expected) < std::abs(z[best] - expected))) {
            best = i;
          }
        }
        used[best] = true;
        EXPECT_LT(std::abs(z[best] - expected), 2.0 * (rho * dt) * (rho * dt))
            << name << " axis " << axis << ": eigenvalue " << z[best] << " vs exp(" << s
            << " dt) = " << expected;
        if (axis == 0) {
          std::cout << name << " pole " << s << " rad/s: from the linearised loop "
                    << std::log(z[best]) / dt << " rad/s\n";
        }
      }
    }
  }
}

// Reference: a horizontal circle flown with the yaw turning along and a constant 30° pitch, from
// an initial offset of 0.2 m and 0.2 rad.
VehicleReference Circle(double t) {
  const double r = 0.5, w = 0.8;
  VehicleReference ref;
  ref.p_WB = Eigen::Vector3d(r * std::cos(w * t), r * std::sin(w * t), 1.0);
  ref.v_WB = Eigen::Vector3d(-r * w * std::sin(w * t), r * w * std::cos(w * t), 0.0);
  ref.a_WB = Eigen::Vector3d(-r * w * w * std::cos(w * t), -r * w * w * std::sin(w * t), 0.0);
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitY()).toRotationMatrix();
  ref.R_WB = Eigen::AngleAxisd(w * t, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pitch;
  ref.w_BB = pitch.transpose() * Eigen::Vector3d(0, 0, w);  // Constant in the body.
  ref.dw_BB.setZero();
  return ref;
}

void FlyCircle(double dt, int substeps, double duration, double* position_error,
               double* attitude_error) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  const VehicleController controller(platform);
  VehicleControllerWorkspace ws = controller.MakeWorkspace();
  VehicleCommand out;
  Eigen::Vector3d p_BC;
  Eigen::Matrix3d I_BO;
  platform.CalcMassProperties(kArm, &p_BC, &I_BO);
  PlantState x;
  const VehicleReference start = Circle(0.0);
  x.p = start.p_WB + Eigen::Vector3d(0.1, -0.1, 0.14);
  x.R = start.R_WB * planner::ExpSO3(Eigen::Vector3d(0.1, 0.15, -0.08));
  const int steps = static_cast<int>(duration / dt);
  for (int k = 0; k <= steps; ++k) {
    const VehicleReference ref = Circle(k * dt);
    out = controller.Update(Measure(x), ref, kArm, dt, &ws);
    ASSERT_NE(out.status, AllocationStatus::kSaturated) << "step " << k;
    for (int s = 0; s < substeps; ++s) {
      x = Step(platform, PlatformDynamicsModel::kSimplified, p_BC, I_BO, x,
               out.wrench_achieved_B, dt / substeps);
    }
  }
  *position_error = out.e_p.norm();
  *attitude_error = out.e_R.norm();
}

TEST(VehicleController, TracksACircleWithErrorsGoingToZero) {
  double e_p = 0.0, e_R = 0.0;
  FlyCircle(0.001, 1, 20.0, &e_p, &e_R);
  std::cout << "circle at 1 kHz after 20 s: |e_p| " << e_p << " m, |e_R| " << e_R << " rad\n";
  EXPECT_LT(e_p, 1e-5);
  EXPECT_LT(e_R, 1e-5);
  // At the paper's 100 Hz the reference is sampled (held for 10 ms): a small residual remains.
  FlyCircle(0.01, 10, 20.0, &e_p, &e_R);
  std::cout << "circle at 100 Hz after 20 s: |e_p| " << e_p << " m, |e_R| " << e_R << " rad\n";
  EXPECT_LT(e_p, 2e-3);
  EXPECT_LT(e_R, 2e-3);
}

// The paper's simplified linearisation still converges on the exact rigid-body plant (the
// neglected centre-of-mass coupling is a disturbance the integrators remove), but leaves the
// predicted response; the rigid-body linearisation stays on it.
TEST(VehicleController, SimplifiedModelIsRobustToTheCentreOfMassCoupling) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  Eigen::Vector3d p_BC;
  Eigen::Matrix3d I_BO;
  platform.CalcMassProperties(kArm, &p_BC, &I_BO);
  double deviation[2];
  for (int m = 0; m < 2; ++m) {
    VehicleControllerOptions options;
    options.model = m == 0 ? PlatformDynamicsModel::kSimplified : PlatformDynamicsModel::kRigidBody;
    const VehicleController controller(platform, options);
    VehicleControllerWorkspace ws = controller.MakeWorkspace();
    VehicleCommand out;
    VehicleReference ref;
    ref.p_WB = Eigen::Vector3d(0.5, 0.3, -0.2);
    PlantState x;
    const double dt = 0.01;
    deviation[m] = 0.0;
    const auto& g = options.position;
    for (int k = 0; k < 1500; ++k) {
      for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Matrix3d Phi = DiscreteErrorMatrix(g.k1[axis], g.k2[axis], g.k3[axis], dt);
        Eigen::Vector3d predicted(0.0, ref.p_WB[axis], 0.0);
        for (int j = 0; j < k; ++j) predicted = Phi * predicted;
        deviation[m] = std::max(deviation[m], std::abs((ref.p_WB[axis] - x.p[axis]) - predicted[1]));
      }
      out = controller.Update(Measure(x), ref, kArm, dt, &ws);
      for (int s = 0; s < 10; ++s) {
        x = Step(platform, PlatformDynamicsModel::kRigidBody, p_BC, I_BO, x,
                 out.wrench_achieved_B, dt / 10);
      }
    }
    EXPECT_LT(out.e_p.norm(), 1e-4) << PlatformDynamicsModelName(options.model);
    EXPECT_LT(out.e_R.norm(), 1e-4) << PlatformDynamicsModelName(options.model);
  }
  std::cout << "on the rigid-body plant, deviation from the predicted response: simplified "
            << deviation[0] << " m, rigid body " << deviation[1] << " m\n";
  EXPECT_LT(deviation[1], 1e-9);
  EXPECT_GT(deviation[0], 1e-4);
}

TEST(VehicleController, RejectsUnstableGains) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  VehicleControllerOptions options;
  options.attitude.k3[1] = 1e6;
  EXPECT_THAT([&] { VehicleController c(platform, options); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("attitude gains on axis 1")));
}

// The attitude gains scheduled by how the generators make torque: thrust differences (roll and
// pitch upright or inverted, yaw on the side) or tilting (the others), weighted by n_z² of the
// commanded force's direction n.
TEST(VehicleController, AttitudeGainsFollowTheThrustDirection) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  VehicleControllerOptions options;
  const AxisGains fast = options.attitude;
  const AxisGains slow = AxisGains::Uniform(GainsFromPoles(2.5, 5.0, 0.8));
  // Without the option: the same gains whatever the force.
  {
    const VehicleController c(platform, options);
    const AxisGains g = c.AttitudeGains(Eigen::Vector3d(0.0, 12.0, 0.0));
    EXPECT_TRUE(test::MatricesNear(g.k2, fast.k2, 0.0));
  }
  options.attitude_through_tilt = slow;
  const VehicleController c(platform, options);
  auto expect_blend = [&](const Eigen::Vector3d& force, const Eigen::Vector3d& weight) {
    const AxisGains g = c.AttitudeGains(force);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(g.k1[i], slow.k1[i] + weight[i] * (fast.k1[i] - slow.k1[i]), 1e-12) << i;
      EXPECT_NEAR(g.k2[i], slow.k2[i] + weight[i] * (fast.k2[i] - slow.k2[i]), 1e-12) << i;
      EXPECT_NEAR(g.k3[i], slow.k3[i] + weight[i] * (fast.k3[i] - slow.k3[i]), 1e-12) << i;
    }
  };
  expect_blend(Eigen::Vector3d(0.0, 0.0, 12.0), Eigen::Vector3d(1.0, 1.0, 0.0));   // upright
  expect_blend(Eigen::Vector3d(0.0, 0.0, -12.0), Eigen::Vector3d(1.0, 1.0, 0.0));  // inverted
  expect_blend(Eigen::Vector3d(0.0, 12.0, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0));   // on its side
  expect_blend(Eigen::Vector3d(3.0, 4.0, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0));
  expect_blend(Eigen::Vector3d(0.0, 1.0, 1.0), Eigen::Vector3d(0.5, 0.5, 0.5));  // 45° roll
  expect_blend(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 1.0));         // no force
  // Every blend of two stable sets with these gains is stable (the constructor's check).
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 200; ++k) {
    const AxisGains g = c.AttitudeGains(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
    for (int i = 0; i < 3; ++i) {
      ASSERT_GT(g.k1[i] * g.k2[i], g.k3[i]) << "axis " << i;
      ASSERT_GE(g.k2[i], std::min(slow.k2[i], fast.k2[i]) - 1e-12);
      ASSERT_LE(g.k2[i], std::max(slow.k2[i], fast.k2[i]) + 1e-12);
    }
  }
}

// Two stable gain sets whose blend is not: (1, 1, 0.5) and (10, 10, 99) — half-way k1 k2 = 30.25
// against k3 = 49.75.
TEST(VehicleController, RejectsAnUnstableBlendOfAttitudeGains) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  VehicleControllerOptions options;
  options.attitude = AxisGains::Uniform({10.0, 10.0, 99.0});
  options.attitude_through_tilt = AxisGains::Uniform({1.0, 1.0, 0.5});
  EXPECT_THAT([&] { VehicleController c(platform, options); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("some blend of the two gain sets is unstable")));
}

// References from a planner trajectory of the virtual base joints: ω and ω̇ against finite
// differences of the sampled attitude.
TEST(Reference, VirtualJointsGiveConsistentRates) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-5;
  for (int k = 0; k < 300; ++k) {
    Vector6d q, qd, qdd;
    for (int i = 0; i < 6; ++i) {
      q[i] = 1.2 * u(rng);
      qd[i] = u(rng);
      qdd[i] = u(rng);
    }
    const auto at = [&](double t) {
      return VehicleReferenceFromVirtualJoints(q + t * qd + 0.5 * t * t * qdd, qd + t * qdd, qdd);
    };
    const VehicleReference r = at(0.0), rp = at(h), rm = at(-h);
    ASSERT_TRUE(test::MatricesNear(r.R_WB,
                                   Eigen::AngleAxisd(q[3], Eigen::Vector3d::UnitX()) *
                                       Eigen::AngleAxisd(q[4], Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(q[5], Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                   1e-15));
    const Eigen::Vector3d w_fd = planner::LogSO3(rm.R_WB.transpose() * rp.R_WB) / (2 * h);
    ASSERT_TRUE(test::MatricesNear(r.w_BB, w_fd, 1e-8));
    ASSERT_TRUE(test::MatricesNear(r.dw_BB, (rp.w_BB - rm.w_BB) / (2 * h), 1e-8));
  }
}

TEST(Reference, SamplesANamedPlannerTrajectory) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  std::vector<std::string> names = {"base_x", "base_y", "base_z", "base_roll", "base_pitch",
                                    "base_yaw", "arm_1", "arm_2", "arm_3", "gripper"};
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(10), q1 = Eigen::VectorXd::LinSpaced(10, 0.1, 1.0);
  auto trajectory = std::make_shared<planner::Trajectory>(
      std::vector<double>{0.0, 2.0}, std::vector<Eigen::VectorXd>{q0, q1},
      std::vector<Eigen::VectorXd>{Eigen::VectorXd::Zero(10), Eigen::VectorXd::Zero(10)}, names);
  const TrajectoryReference reference(trajectory, platform);
  TrajectoryReferenceWorkspace ws = reference.MakeWorkspace();
  VehicleReference base;
  Eigen::VectorXd q(3), v(3), a(3);
  reference.Sample(2.0, &ws, &base, q, v, a);
  EXPECT_TRUE(test::MatricesNear(base.p_WB, q1.head<3>(), 1e-15));
  EXPECT_TRUE(test::MatricesNear(q, q1.segment<3>(6), 1e-15));
  names[7] = "elbow";
  auto renamed = std::make_shared<planner::Trajectory>(
      std::vector<double>{0.0, 2.0}, std::vector<Eigen::VectorXd>{q0, q1},
      std::vector<Eigen::VectorXd>{Eigen::VectorXd::Zero(10), Eigen::VectorXd::Zero(10)}, names);
  EXPECT_THAT([&] { TrajectoryReference r(renamed, platform); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("arm_2")));
}

}  // namespace
}  // namespace uamp::control
