// Property tests of the three allocation methods over random feasible wrenches and attitudes, the
// 80° pitch downwash case, infeasible wrenches, and error messages. Optimality against an NLopt
// multi-start reference: tests/crosscheck/allocation_reference_test.cpp.

#include "uamp/control/allocation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "allocation_test_util.h"
#include "test_platform.h"
#include "test_util.h"

namespace uamp::control {
namespace {

void ExpectLimitsHold(const PlatformModel& platform, const AllocationResult& r,
                      const std::string& context) {
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = platform.generator(i);
    const GeneratorCommand& c = r.commands[i];
    ASSERT_TRUE(c.thrust >= g.min_thrust && c.thrust <= g.max_thrust)
        << context << ": T_" << i + 1 << " = " << c.thrust;
    ASSERT_TRUE(c.alpha >= g.tilt.lower && c.alpha <= g.tilt.upper)
        << context << ": α_" << i + 1 << " = " << c.alpha;
    ASSERT_TRUE(c.beta >= g.twist.lower && c.beta <= g.twist.upper)
        << context << ": β_" << i + 1 << " = " << c.beta;
  }
}

// ------------------------------------------------------------------------------------------------

TEST(Platform, MatchesTheSeedPaperGeometry) {
  const PlatformModel platform = TestPlatform();
  EXPECT_NEAR(platform.mass(), 0.168 + 4 * 0.222 + 0.044 + 0.040 + 0.043 + 0.008, 1e-12);
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = platform.generator(i);
    const double psi = (45.0 + 90.0 * i) * M_PI / 180.0;
    EXPECT_NEAR(std::remainder(g.psi - psi, 2 * M_PI), 0.0, 1e-12) << g.name;
    EXPECT_TRUE(test::MatricesNear(g.p_BG, Eigen::Vector3d(0.21 * std::cos(psi), 0.21 * std::sin(psi), 0), 1e-12));
    EXPECT_DOUBLE_EQ(g.max_thrust, 10.4);
    EXPECT_NEAR(g.rotor.mass, 0.222, 1e-15);
  }
  // uam.md: A has rank 6 with singular values {2, 2, 2, 0.42, 0.297, 0.297} for l = 0.21.
  const ControlAllocator allocator(platform);
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 12>> svd(allocator.allocation_matrix());
  Eigen::Matrix<double, 6, 1> expected;
  expected << 2, 2, 2, 0.42, 0.21 * std::sqrt(2.0), 0.21 * std::sqrt(2.0);
  EXPECT_TRUE(test::MatricesNear(svd.singularValues(), expected, 1e-12));
  EXPECT_TRUE(test::MatricesNear(allocator.allocation_matrix() * allocator.nullspace(),
                                 Eigen::Matrix<double, 6, 6>::Zero(), 1e-14));
  EXPECT_TRUE(test::MatricesNear(allocator.nullspace().transpose() * allocator.nullspace(),
                                 Eigen::Matrix<double, 6, 6>::Identity(), 1e-14));
  // Downwash half-angles asin(r / ‖d_i − d_j‖): adjacent 0.297 m, opposite 0.42 m apart.
  EXPECT_NEAR(allocator.DownwashHalfAngle(0, 1), std::asin(0.08 / (0.21 * std::sqrt(2.0))), 1e-12);
  EXPECT_NEAR(allocator.DownwashHalfAngle(0, 2), std::asin(0.08 / 0.42), 1e-12);
}

TEST(Allocation, ThrustDirectionFollowsTheGimbalConvention) {
  // R_i = R_BA Rx(α) Ry(β): the thrust direction in A is Rx(α) Ry(β) ẑ.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int k = 0; k < 100; ++k) {
    const double a = u(rng), b = 0.5 * u(rng);
    const Eigen::Vector3d expected = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) *
                                     (Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(test::MatricesNear(ThrustDirection(a, b), expected, 1e-15));
  }
}

// ≥ 10,000 random feasible wrenches over the four attitudes, for every method.
TEST(Allocation, RandomFeasibleWrenchesAreReproducedWithinLimits) {
  const PlatformModel platform = TestPlatform();
  std::mt19937 rng(42);
  for (AllocationMethod method : {AllocationMethod::kPseudoInverse, AllocationMethod::kNullspace,
                                  AllocationMethod::kDownwashAware}) {
    AllocationOptions options;
    options.method = method;
    const ControlAllocator allocator(platform, options);
    AllocationWorkspace ws = allocator.MakeWorkspace();
    AllocationResult r;
    // The baseline on the same wrenches: where its flows hit a generator, the downwash-aware
    // result (asserted clear on every case) is the one that keeps them off.
    AllocationOptions pinv_options;
    pinv_options.method = AllocationMethod::kPseudoInverse;
    const ControlAllocator pinv(platform, pinv_options);
    AllocationWorkspace pinv_ws = pinv.MakeWorkspace();
    AllocationResult pinv_result;
    std::array<int, 4> pinv_hits{};
    int exact_expected = 0;
    double worst_error = 0.0, worst_clearance = M_PI;
    for (int k = 0; k < 10000; ++k) {
      const int a = k % 4;
      const Eigen::Matrix3d R = Attitude(rng, kTilts[a]);
      const Vector6d u = FeasibleWrench(rng, allocator, R);
      allocator.Reset(&ws);
      allocator.Allocate(u, 0.01, &ws, &r);
      const std::string context = std::string(AllocationMethodName(method)) + " case " +
                                  std::to_string(k) + " (" + kTiltNames[a] + ")";
      ExpectLimitsHold(platform, r, context);
      // The pseudo-inverse is exact when its own solution is within the limits; the nullspace
      // method starts from it; the downwash-aware one must be exact on every feasible wrench.
      bool must_be_exact = true;
      if (method != AllocationMethod::kDownwashAware) {
        const Eigen::Matrix<double, 12, 1> F0 = allocator.pseudo_inverse() * u;
        for (int i = 0; i < kNumGenerators; ++i) {
          const Eigen::Vector3d f = F0.segment<3>(3 * i);
          const double beta = std::atan2(f.x(), std::hypot(f.y(), f.z()));
          must_be_exact &= f.norm() <= 10.4 && std::abs(beta) <= 0.5 * M_PI;
        }
      }
      if (must_be_exact) {
        ++exact_expected;
        const double error = RelativeError(r.wrench_achieved, u);
        worst_error = std::max(worst_error, error);
        ASSERT_LE(error, kWrenchTolerance) << context << " status " << AllocationStatusName(r.status);
        ASSERT_NE(r.status, AllocationStatus::kSaturated) << context;
      }
      if (method == AllocationMethod::kDownwashAware) {
        worst_clearance = std::min(worst_clearance, r.downwash_clearance);
        ASSERT_GE(r.downwash_clearance, 0.0) << context;
        ASSERT_EQ(r.status, AllocationStatus::kExact) << context;
        pinv.Reset(&pinv_ws);
        pinv.Allocate(u, 0.01, &pinv_ws, &pinv_result);
        pinv_hits[a] += pinv_result.downwash_clearance < 0.0;
      }
    }
    std::cout << AllocationMethodName(method) << ": " << exact_expected
              << " exact-expected cases, worst relative wrench error " << worst_error;
    if (method == AllocationMethod::kDownwashAware) {
      std::cout << ", worst downwash clearance " << worst_clearance * 180 / M_PI << "°";
    }
    std::cout << "\n";
    if (method == AllocationMethod::kDownwashAware) {
      EXPECT_EQ(exact_expected, 10000);
      std::cout << "cases where the pseudo-inverse blows a flow onto another generator (all cleared "
                   "by the downwash-aware allocation):";
      for (int t = 0; t < 4; ++t) std::cout << " " << kTiltNames[t] << " " << pinv_hits[t] << "/2500";
      std::cout << "\n";
      EXPECT_GT(pinv_hits[2], 0) << "the 80° set should contain cases where the baseline fails";
    }
  }
}

// Gimbal limits (twist ±60°, tilt ±100°) bring the twist cones and the tilt wedge into play.
TEST(Allocation, LimitedGimbalsKeepTheirLimitsAndTheWrench) {
  test::TestUamOptions o;
  o.twist_lower = -M_PI / 3;
  o.twist_upper = M_PI / 3;
  o.tilt_lower = -100.0 * M_PI / 180.0;
  o.tilt_upper = 100.0 * M_PI / 180.0;
  const PlatformModel platform = TestPlatform(o);
  const ControlAllocator allocator(platform);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult r;
  std::mt19937 rng(5);
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Matrix3d R = Attitude(rng, kTilts[k % 3]);  // Not inverted: tilt ≤ 100°.
    const Vector6d u = FeasibleWrench(rng, allocator, R);
    allocator.Reset(&ws);
    allocator.Allocate(u, 0.01, &ws, &r);
    const std::string context = "case " + std::to_string(k);
    ExpectLimitsHold(platform, r, context);
    ASSERT_LE(RelativeError(r.wrench_achieved, u), kWrenchTolerance) << context;
    ASSERT_EQ(r.status, AllocationStatus::kExact) << context;
  }
}

TEST(Allocation, DownwashAwareClearsTheFlowsAt80DegreesPitchWherePseudoInverseDoesNot) {
  const PlatformModel platform = TestPlatform();
  const Eigen::Matrix3d R_WB =
      Eigen::AngleAxisd(80.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Vector6d u = Vector6d::Zero();
  u.head<3>() = platform.mass() * kGravity * R_WB.transpose() * Eigen::Vector3d::UnitZ();
  AllocationOptions pinv_options;
  pinv_options.method = AllocationMethod::kPseudoInverse;
  const ControlAllocator pinv(platform, pinv_options);
  const ControlAllocator downwash(platform);
  AllocationWorkspace ws1 = pinv.MakeWorkspace(), ws2 = downwash.MakeWorkspace();
  AllocationResult r_pinv, r_dw;
  pinv.Allocate(u, 0.01, &ws1, &r_pinv);
  downwash.Allocate(u, 0.01, &ws2, &r_dw);
  std::cout << "80° pitch hover: pseudo-inverse ΣT " << r_pinv.total_thrust << " N, clearance "
            << r_pinv.downwash_clearance * 180 / M_PI << "°; downwash-aware ΣT "
            << r_dw.total_thrust << " N, clearance " << r_dw.downwash_clearance * 180 / M_PI
            << "°\n";
  for (int i = 0; i < kNumGenerators; ++i) {
    std::cout << "  gen" << i + 1 << ": pinv T " << r_pinv.commands[i].thrust << " α "
              << r_pinv.commands[i].alpha * 180 / M_PI << " β " << r_pinv.commands[i].beta * 180 / M_PI
              << " | downwash-aware T " << r_dw.commands[i].thrust << " α "
              << r_dw.commands[i].alpha * 180 / M_PI << " β " << r_dw.commands[i].beta * 180 / M_PI
              << "\n";
  }
  // The pseudo-inverse blows generators 2 and 3 onto 1 and 4 (≈ 5.6° inside their cones).
  EXPECT_LT(r_pinv.downwash_clearance, -0.09);
  EXPECT_EQ(r_pinv.status, AllocationStatus::kDownwashViolated);
  EXPECT_LE(RelativeError(r_pinv.wrench_achieved, u), 1e-12);
  EXPECT_EQ(r_dw.status, AllocationStatus::kExact);
  EXPECT_GE(r_dw.downwash_clearance, downwash.options().downwash_margin - 1e-9);
  EXPECT_LE(RelativeError(r_dw.wrench_achieved, u), 1e-12);
  // Costs little: ≤ 1 % more thrust than the (downwash-blind) optimum ‖u_f‖.
  EXPECT_LE(r_dw.total_thrust, 1.01 * u.head<3>().norm());
}


TEST(Allocation, WrenchBeyondTheLimitsSaturatesKeepingTheForce) {
  const PlatformModel platform = TestPlatform();
  const ControlAllocator allocator(platform);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult r;
  // Hover force plus an impossible yaw torque: the force is kept, the torque scaled down.
  Vector6d u = Vector6d::Zero();
  u[2] = platform.mass() * kGravity;
  u[5] = 20.0;
  allocator.Allocate(u, 0.01, &ws, &r);
  EXPECT_EQ(r.status, AllocationStatus::kSaturated);
  ExpectLimitsHold(platform, r, "yaw torque");
  EXPECT_TRUE(test::MatricesNear(r.wrench_achieved.head<3>(), u.head<3>(), 1e-6));
  EXPECT_LT(r.torque_scale, 1.0);
  EXPECT_GT(r.torque_scale, 0.0);
  EXPECT_TRUE(test::MatricesNear(r.wrench_achieved.tail<3>(), r.torque_scale * u.tail<3>(), 1e-4));
  EXPECT_GE(r.downwash_clearance, 0.0);
  // A force no generator set can produce: everything scaled, limits kept.
  u << 0, 0, 60.0, 0, 0, 0;
  allocator.Allocate(u, 0.01, &ws, &r);
  EXPECT_EQ(r.status, AllocationStatus::kSaturated);
  ExpectLimitsHold(platform, r, "force");
  EXPECT_NEAR(r.force_scale, 41.6 / 60.0, 1e-3);
  EXPECT_NEAR(r.wrench_achieved[2], 41.6, 0.05);
}

TEST(Allocation, InfeasibleDownwashKeepsTheWrenchAndReportsTheViolation) {
  // 41 N along −x_B: reachable with all four generators parallel (≤ 41.6 N), not with the
  // rear generators tilted out of the cones towards the front ones.
  const PlatformModel platform = TestPlatform();
  const ControlAllocator allocator(platform);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult r;
  Vector6d u = Vector6d::Zero();
  u[0] = -41.0;
  allocator.Allocate(u, 0.01, &ws, &r);
  EXPECT_EQ(r.status, AllocationStatus::kDownwashViolated);
  EXPECT_LE(RelativeError(r.wrench_achieved, u), kWrenchTolerance);
  ExpectLimitsHold(platform, r, "41 N");
  EXPECT_LT(r.downwash_clearance, 0.0);
}

TEST(Allocation, NullspaceTracksSlowWrenchesWithinRateLimitsAndFlagsJumps) {
  // A continuous tilt joint: a tilt stop at ±π would block inverted flight for a rate-limited
  // allocator (it cannot swing the gimbal round within one period).
  test::TestUamOptions o;
  o.tilt_continuous = true;
  const PlatformModel platform = TestPlatform(o);
  AllocationOptions options;
  options.method = AllocationMethod::kNullspace;
  const ControlAllocator allocator(platform, options);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult r;
  std::mt19937 rng(3);
  std::normal_distribution<double> n;
  double worst_excess = -1.0, worst_error = 0.0;
  for (int sequence = 0; sequence < 40; ++sequence) {
    allocator.Reset(&ws);
    Eigen::Matrix3d R = Attitude(rng, kTilts[sequence % 4]);
    Vector6d u = Vector6d::Zero();
    u.head<3>() = platform.mass() * kGravity * R.transpose() * Eigen::Vector3d::UnitZ();
    for (int k = 0; k < 250; ++k) {
      // A slowly rotating, slowly varying wrench (the attitude turns by ≤ 0.5 rad/s).
      R = R * planner::ExpSO3(0.005 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
      u.head<3>() = platform.mass() * kGravity * R.transpose() * Eigen::Vector3d::UnitZ();
      u.tail<3>() = 0.98 * u.tail<3>() + 0.002 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      allocator.Allocate(u, 0.01, &ws, &r);
      const std::string context = "sequence " + std::to_string(sequence) + " step " + std::to_string(k);
      ExpectLimitsHold(platform, r, context);
      worst_error = std::max(worst_error, RelativeError(r.wrench_achieved, u));
      ASSERT_LE(RelativeError(r.wrench_achieved, u), kWrenchTolerance) << context;
      worst_excess = std::max(worst_excess, r.rate_excess);
      ASSERT_LE(r.rate_excess, 0.05) << context;
    }
  }
  std::cout << "nullspace on slow wrenches: worst relative error " << worst_error
            << ", worst rate excess " << worst_excess << "\n";
  // A jump of the wrench by 90° cannot be followed within one 10 ms period.
  Vector6d u = Vector6d::Zero();
  u[2] = platform.mass() * kGravity;
  allocator.Reset(&ws);
  for (int k = 0; k < 50; ++k) allocator.Allocate(u, 0.01, &ws, &r);
  EXPECT_EQ(r.status, AllocationStatus::kExact);
  u << platform.mass() * kGravity, 0, 0, 0, 0, 0;
  allocator.Allocate(u, 0.01, &ws, &r);
  EXPECT_EQ(r.status, AllocationStatus::kRateExceeded);
  EXPECT_GT(r.rate_excess, 1.0);
  EXPECT_LE(RelativeError(r.wrench_achieved, u), kWrenchTolerance);
}

TEST(Allocation, BadOptionsAndModelsAreRejectedWithAMessage) {
  const PlatformModel platform = TestPlatform();
  AllocationOptions bad;
  bad.thrust_regularisation = 0.0;
  try {
    ControlAllocator a(platform, bad);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("regularisation"));
  }
  PlatformOptions wide;
  wide.quadcopter.downwash_radius = 0.35;
  try {
    ControlAllocator a(PlatformModel::FromModel(test::MakeTestUamModel(), wide));
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("downwash radius"));
  }
  // A tilt joint about the wrong axis.
  planner::Model model = [] {
    planner::Model m("bad");
    m.AddLink(planner::Link{.name = "base_link", .inertial = test::MakeInertial(1.0, {0, 0, 0}, {1, 1, 1})});
    return m;
  }();
  model.Finalize();
  try {
    PlatformModel::FromModel(model);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("gen1_tilt"));
  }
  PlatformOptions arm;
  arm.arm_joints = {"arm_2", "arm_1"};
  try {
    PlatformModel::FromModel(test::MakeTestUamModel(), arm);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("serial chain"));
  }
}

}  // namespace
}  // namespace uamp::control
