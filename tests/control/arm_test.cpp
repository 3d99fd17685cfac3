// Arm dynamics against KDL and against their defining identities (M SPD, Ṁ − 2C skew, G = ∇V),
// the platform mass properties against the planner's kinematics, and the computed-torque loop.

#include "uamp/control/arm.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "test_platform.h"
#include "test_util.h"
#include "uamp/model/kinematics.h"

namespace uamp::control {
namespace {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// A physically valid inertia: a cloud of point masses around the centre of mass.
MassProperties RandomBody(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MassProperties p;
  p.mass = 0.02 + 0.3 * std::abs(u(rng));
  p.p_FCm = 0.08 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d r = 0.04 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    p.I_Cm_F += 0.25 * p.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  p.I_Cm_F += 1e-6 * Eigen::Matrix3d::Identity();
  return p;
}

std::vector<ArmBody> RandomChain(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<ArmBody> bodies(n);
  for (int i = 0; i < n; ++i) {
    ArmBody& b = bodies[i];
    b.joint_name = "j" + std::to_string(i);
    b.prismatic = i % 4 == 3;
    b.X_PJ.linear() = RandomRotation(rng);
    b.X_PJ.translation() = 0.15 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    b.axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    b.inertia = RandomBody(rng);
  }
  return bodies;
}

KDL::Chain ToKdl(const std::vector<ArmBody>& bodies) {
  KDL::Chain chain;
  for (const ArmBody& b : bodies) {
    const Eigen::Matrix3d& R = b.X_PJ.linear();
    const Eigen::Vector3d& p = b.X_PJ.translation();
    const Eigen::Vector3d a = R * b.axis;
    KDL::Frame f_tip(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                   R(2, 1), R(2, 2)),
                     KDL::Vector(p.x(), p.y(), p.z()));
    const KDL::Joint joint(b.joint_name, KDL::Vector(p.x(), p.y(), p.z()),
                           KDL::Vector(a.x(), a.y(), a.z()),
                           b.prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
    const Eigen::Matrix3d& I = b.inertia.I_Cm_F;
    const KDL::RigidBodyInertia inertia(
        b.inertia.mass, KDL::Vector(b.inertia.p_FCm.x(), b.inertia.p_FCm.y(), b.inertia.p_FCm.z()),
        KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    chain.addSegment(KDL::Segment(b.joint_name, joint, f_tip, inertia));
  }
  return chain;
}

KDL::JntArray ToKdl(const Vector& v) {
  KDL::JntArray a(v.size());
  a.data = v;
  return a;
}

Vector RandomVector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

TEST(ArmDynamics, AgreesWithKdlOnRandomChains) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 7;
    const std::vector<ArmBody> bodies = RandomChain(rng, n);
    const ArmDynamics dynamics(bodies);
    const KDL::Chain chain = ToKdl(bodies);
    const Eigen::Vector3d g = 9.81 * Eigen::Vector3d(RandomVector(rng, 3, 1.0)).normalized();
    KDL::ChainDynParam kdl(chain, KDL::Vector(g.x(), g.y(), g.z()));
    KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(g.x(), g.y(), g.z()));
    const Vector q = RandomVector(rng, n, 2.0), v = RandomVector(rng, n, 3.0),
                 a = RandomVector(rng, n, 5.0);
    Matrix M(n, n);
    dynamics.MassMatrix(q, M);
    KDL::JntSpaceInertiaMatrix M_kdl(n);
    ASSERT_EQ(kdl.JntToMass(ToKdl(q), M_kdl), 0);
    ASSERT_TRUE(test::MatricesNear(M, M_kdl.data, 1e-12)) << "mass matrix, trial " << trial;
    Vector c(n), G(n), tau(n);
    dynamics.CoriolisVector(q, v, c);
    KDL::JntArray c_kdl(n), G_kdl(n), tau_kdl(n);
    ASSERT_EQ(kdl.JntToCoriolis(ToKdl(q), ToKdl(v), c_kdl), 0);
    ASSERT_TRUE(test::MatricesNear(c, c_kdl.data, 1e-12)) << "C q̇, trial " << trial;
    dynamics.Gravity(q, g, G);
    ASSERT_EQ(kdl.JntToGravity(ToKdl(q), G_kdl), 0);
    ASSERT_TRUE(test::MatricesNear(G, G_kdl.data, 1e-12)) << "gravity, trial " << trial;
    dynamics.InverseDynamics(q, v, a, g, tau);
    KDL::Wrenches none(chain.getNrOfSegments(), KDL::Wrench::Zero());
    ASSERT_EQ(rne.CartToJnt(ToKdl(q), ToKdl(v), ToKdl(a), none, tau_kdl), 0);
    ASSERT_TRUE(test::MatricesNear(tau, tau_kdl.data, 1e-12)) << "RNEA, trial " << trial;
    // And the pieces add up.
    ASSERT_TRUE(test::MatricesNear(tau, M * a + c + G, 1e-12));
  }
}

TEST(ArmDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(19);
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = 1 + trial % 8;
    const ArmDynamics dynamics(RandomChain(rng, n));
    Matrix M(n, n);
    dynamics.MassMatrix(RandomVector(rng, n, 3.0), M);
    ASSERT_TRUE(test::MatricesNear(M, M.transpose(), 1e-15)) << "trial " << trial;
    const Eigen::SelfAdjointEigenSolver<Matrix> eig(M);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << "trial " << trial << "\n" << M;
  }
}

// Ṁ from central differences along q̇: error O(h²)·|d³M| + round-off ~1e-16·|M|/h.
TEST(ArmDynamics, MdotMinusTwoCIsSkewSymmetric) {
  std::mt19937 rng(23);
  const double h = 1e-6;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = 1 + trial % 8;
    const ArmDynamics dynamics(RandomChain(rng, n));
    const Vector q = RandomVector(rng, n, 3.0), v = RandomVector(rng, n, 3.0);
    Matrix Mp(n, n), Mm(n, n), C(n, n);
    dynamics.MassMatrix(q + h * v, Mp);
    dynamics.MassMatrix(q - h * v, Mm);
    const Matrix Mdot = (Mp - Mm) / (2 * h);
    dynamics.CoriolisMatrix(q, v, C);
    const Matrix S = Mdot - 2 * C;
    const double tolerance = 1e-7 * (1.0 + Mdot.cwiseAbs().maxCoeff());
    ASSERT_TRUE(test::MatricesNear(S, -S.transpose(), tolerance)) << "trial " << trial;
    Vector c(n);
    dynamics.CoriolisVector(q, v, c);
    ASSERT_TRUE(test::MatricesNear(C * v, c, 1e-12)) << "C q̇ differs from RNEA, trial " << trial;
  }
}

// G = ∂V/∂q by central differences: error O(h²)·|d³V| + round-off ~1e-16·|V|/h.
TEST(ArmDynamics, GravityIsTheGradientOfThePotentialEnergy) {
  std::mt19937 rng(29);
  const double h = 1e-6;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = 1 + trial % 8;
    const ArmDynamics dynamics(RandomChain(rng, n));
    const Eigen::Vector3d g = 9.81 * Eigen::Vector3d(RandomVector(rng, 3, 1.0)).normalized();
    const Vector q = RandomVector(rng, n, 3.0);
    Vector G(n), G_fd(n);
    dynamics.Gravity(q, g, G);
    for (int i = 0; i < n; ++i) {
      Vector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      G_fd[i] = (dynamics.PotentialEnergy(qp, g) - dynamics.PotentialEnergy(qm, g)) / (2 * h);
    }
    ASSERT_TRUE(test::MatricesNear(G, G_fd, 1e-8)) << "trial " << trial;
  }
}

TEST(ArmDynamics, BaseAccelerationActsLikeGravity) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 8;
    const ArmDynamics dynamics(RandomChain(rng, n));
    const Vector q = RandomVector(rng, n, 3.0), v = RandomVector(rng, n, 3.0),
                 a = RandomVector(rng, n, 3.0);
    const Eigen::Vector3d g = Eigen::Vector3d(RandomVector(rng, 3, 10.0));
    Vector tau_gravity(n), tau_accelerating(n);
    dynamics.InverseDynamics(q, v, a, g, tau_gravity);
    ArmBaseMotion base;
    base.a_O = -g;
    dynamics.InverseDynamics(q, v, a, Eigen::Vector3d::Zero(), tau_accelerating, base);
    ASSERT_TRUE(test::MatricesNear(tau_accelerating, tau_gravity, 1e-12));
  }
}

// The platform's lumped arm bodies and whole-body mass properties against the planner's own
// forward kinematics of the link tree.
TEST(PlatformModel, MassPropertiesMatchTheLinkTree) {
  const planner::Model model = test::MakeTestUamModel();
  const PlatformModel platform = PlatformModel::FromModel(model);
  ASSERT_EQ(platform.num_arm_joints(), 3);
  planner::KinematicsData data = planner::MakeKinematicsData(model);
  std::mt19937 rng(37);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector q_arm = RandomVector(rng, 3, 2.5);
    Vector q = model.HomePositions();
    for (int k = 0; k < 3; ++k) q[model.joint(platform.arm_joint_indices()[k]).q_index] = q_arm[k];
    planner::CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), q, &data);
    Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    for (int l = 0; l < model.num_links(); ++l) {
      const planner::Inertial& in = model.link(l).inertial;
      const Eigen::Vector3d c = data.X_WL[l] * in.p_LCm;
      const Eigen::Matrix3d R = data.X_WL[l].linear();
      first_moment += in.mass * c;
      inertia += R * in.I_Cm_L * R.transpose() +
                 in.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    }
    Eigen::Vector3d p_BC;
    Eigen::Matrix3d I_BO;
    platform.CalcMassProperties(q_arm, &p_BC, &I_BO);
    ASSERT_TRUE(test::MatricesNear(p_BC, first_moment / model.TotalMass(), 1e-14));
    ASSERT_TRUE(test::MatricesNear(I_BO, inertia, 1e-14));
  }
}

// Computed torque on the exact model: the error obeys ë + k1 ė + k2 e + k3 ∫e = 0. Integrated with
// RK4 at 0.1 ms and the controller at 500 Hz, a step's error follows the continuous prediction.
TEST(ArmController, ErrorFollowsThePlacedPoles) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  ArmControllerOptions options;
  options.default_max_torque = 100.0;  // No saturation in this test.
  options.max_integral = 10.0;
  // Poles well below the 500 Hz sampling (k1·dt = 0.08), so the continuous prediction applies; the
  // defaults (k1·dt = 0.2) are checked by the simulator's closed loop.
  options.gains = {GainsFromPoles(12.0, 17.5, 0.857)};
  const ArmController controller(platform, options);
  const ArmDynamics& dynamics = controller.dynamics();
  ArmControllerWorkspace ws = controller.MakeWorkspace();
  ArmControllerOutput out;
  const int n = 3;
  const Eigen::Vector3d g_B(1.0, -2.0, -9.5);  // A tilted platform.
  Vector q = Vector::Zero(n), v = Vector::Zero(n);
  const Vector q_r = Eigen::Vector3d(0.3, -0.2, 0.5);
  const Vector zero = Vector::Zero(n);
  // Continuous prediction of e for a step: state [∫e, e, ė], ẋ = A x.
  const ThirdOrderGains& k = controller.gains(0);
  Eigen::Matrix3d A;
  A << 0, 1, 0, 0, 0, 1, -k.k3, -k.k2, -k.k1;
  const double dt_control = 0.002, dt_sim = 1e-4;
  double worst = 0.0;
  const auto acceleration = [&](const Vector& qq, const Vector& vv, const Vector& tau) {
    Matrix M(n, n);
    dynamics.MassMatrix(qq, M);
    Vector bias(n);
    dynamics.InverseDynamics(qq, vv, zero, g_B, bias);
    return Vector(M.ldlt().solve(tau - bias));
  };
  for (int step = 0; step < 1000; ++step) {
    controller.Update(q, v, q_r, zero, zero, g_B, dt_control, &ws, &out);
    ASSERT_FALSE(out.saturated);
    const Vector tau = out.tau;
    for (int sub = 0; sub < 20; ++sub) {
      const Vector k1v = acceleration(q, v, tau), k1q = v;
      const Vector k2v = acceleration(q + 0.5 * dt_sim * k1q, v + 0.5 * dt_sim * k1v, tau),
                   k2q = v + 0.5 * dt_sim * k1v;
      const Vector k3v = acceleration(q + 0.5 * dt_sim * k2q, v + 0.5 * dt_sim * k2v, tau),
                   k3q = v + 0.5 * dt_sim * k2v;
      const Vector k4v = acceleration(q + dt_sim * k3q, v + dt_sim * k3v, tau), k4q = v + dt_sim * k3v;
      q += dt_sim / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      v += dt_sim / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    const double t = (step + 1) * dt_control;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d predicted = (A * t).exp() * Eigen::Vector3d(0.0, q_r[i], 0.0);
      worst = std::max(worst, std::abs((q_r[i] - q[i]) - predicted[1]) / std::abs(q_r[i]));
    }
  }
  // Sampling the torque at 500 Hz instead of continuously: O(k1 · dt) relative deviation.
  EXPECT_LT(worst, 0.05) << "worst relative deviation from the continuous error response";
  EXPECT_TRUE(test::MatricesNear(q, q_r, 1e-6));
}

TEST(ArmController, RejectsWrongGainsWithAMessage) {
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  ArmControllerOptions options;
  options.gains = {GainsFromPoles(5, 5, 1), GainsFromPoles(5, 5, 1)};
  EXPECT_THAT([&] { ArmController c(platform, options); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("2 gain sets for 3 joints")));
  options.gains = {ThirdOrderGains{1.0, 1.0, 5.0}};
  EXPECT_THAT([&] { ArmController c(platform, options); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("unstable")));
}

}  // namespace
}  // namespace uamp::control
