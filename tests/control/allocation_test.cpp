// Property tests of the three allocation methods over random feasible wrenches and attitudes, the
// 80° pitch downwash case, optimality against an NLopt multi-start reference, infeasible wrenches,
// and error messages.

#include "uamp/control/allocation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlopt.hpp>
#include <random>

#include "test_platform.h"
#include "test_util.h"

namespace uamp::control {
namespace {

constexpr double kWrenchTolerance = 1e-6;  // Relative, as the issue asks.

double RelativeError(const Vector6d& achieved, const Vector6d& requested) {
  return (achieved - requested).norm() / std::max(requested.norm(), 1.0);
}

Eigen::Matrix3d Attitude(std::mt19937& rng, double tilt) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  const double yaw = u(rng);
  const double axis_angle = u(rng);
  const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.0);
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, axis))
      .toRotationMatrix();
}

Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// Is the arm-frame force f allowed by the gimbal limits and outside every cone (solver's angles)?
bool Admissible(const ControlAllocator& allocator, int i, const Eigen::Vector3d& f) {
  const Generator& g = allocator.platform().generator(i);
  const double T = f.norm();
  if (T > g.max_thrust || T < g.min_thrust) return false;
  const double beta = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  if (beta < g.twist.lower || beta > g.twist.upper) return false;
  if (!g.tilt.unbounded()) {
    const double alpha = std::atan2(-f.y(), f.z());
    bool inside = false;
    for (int k = -1; k <= 1; ++k) {
      const double a = alpha + 2 * M_PI * k;
      inside |= a >= g.tilt.lower && a <= g.tilt.upper;
    }
    if (!inside) return false;
  }
  for (const ControlAllocator::Cone& cone : allocator.cones(i)) {
    if (std::acos(std::clamp(cone.axis_A.dot(f) / T, -1.0, 1.0)) < cone.half_angle + 1e-3) {
      return false;
    }
  }
  return true;
}

// A wrench that is feasible by construction: every generator's force is admissible (limits and
// downwash cones with the solver's margin). Forces are spread around the hover direction of R_WB.
Vector6d FeasibleWrench(std::mt19937& rng, const ControlAllocator& allocator,
                        const Eigen::Matrix3d& R_WB) {
  const PlatformModel& platform = allocator.platform();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d up_B = R_WB.transpose() * Eigen::Vector3d::UnitZ();
  Eigen::Matrix<double, 12, 1> F;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = platform.generator(i);
    for (int attempt = 0;; ++attempt) {
      // Direction within ~50° of the world's up, magnitude 0.3–7 N.
      const Eigen::Vector3d direction_B = (up_B + 0.8 * u(rng) * RandomUnit(rng)).normalized();
      const Eigen::Vector3d f = g.R_BA.transpose() * direction_B * (0.3 + 6.7 * u(rng));
      if (Admissible(allocator, i, f)) {
        F.segment<3>(3 * i) = f;
        break;
      }
      if (attempt > 100000) {
        ADD_FAILURE() << "no admissible force found";
        break;
      }
    }
  }
  return allocator.allocation_matrix() * F;
}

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

// --- NLopt multi-start reference for the minimal total thrust with every constraint (true cones,
// or the solver's cones with margin). Constraint values are re-checked here, not trusted.
struct ReferenceProblem {
  const ControlAllocator* allocator;
  Eigen::Matrix<double, 12, 1> F0;
  bool with_margin;
  Eigen::Matrix<double, 12, 1> Forces(const double* z) const {
    return F0 + allocator->nullspace() * Eigen::Map<const Eigen::Matrix<double, 6, 1>>(z);
  }
};

double ReferenceObjective(unsigned, const double* z, double* grad, void* data) {
  const auto* p = static_cast<const ReferenceProblem*>(data);
  const auto F = p->Forces(z);
  double total = 0.0;
  Eigen::Matrix<double, 12, 1> dF;
  for (int i = 0; i < kNumGenerators; ++i) {
    const double phi = std::sqrt(F.segment<3>(3 * i).squaredNorm() + 1e-10);
    total += phi;
    dF.segment<3>(3 * i) = F.segment<3>(3 * i) / phi;
  }
  if (grad != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 6, 1>> gradient(grad);
    gradient = p->allocator->nullspace().transpose() * dF;
  }
  return total;
}

// Row layout: per generator, T ≤ T_max then one row per cone (all ≤ 0 when satisfied).
int NumReferenceRows(const ControlAllocator& a) {
  int rows = 0;
  for (int i = 0; i < kNumGenerators; ++i) rows += 1 + static_cast<int>(a.cones(i).size());
  return rows;
}

void ReferenceConstraints(unsigned m, double* result, unsigned, const double* z, double* grad,
                          void* data) {
  const auto* p = static_cast<const ReferenceProblem*>(data);
  const auto F = p->Forces(z);
  const auto& N = p->allocator->nullspace();
  unsigned row = 0;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Eigen::Vector3d f = F.segment<3>(3 * i);
    const double rho = std::max(f.norm(), 1e-12);
    const Eigen::Vector3d u = f / rho;
    result[row] = rho - p->allocator->platform().generator(i).max_thrust;
    if (grad != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 1, 6>> gradient(grad + 6 * row);
      gradient = u.transpose() * N.middleRows<3>(3 * i);
    }
    ++row;
    for (const ControlAllocator::Cone& cone : p->allocator->cones(i)) {
      const double h = p->with_margin ? cone.half_angle : cone.true_half_angle;
      // e·f − cos h ‖f‖ ≤ 0 keeps f outside the cone.
      result[row] = cone.axis_A.dot(f) - std::cos(h) * rho;
      if (grad != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 1, 6>> gradient(grad + 6 * row);
        gradient = (cone.axis_A - std::cos(h) * u).transpose() * N.middleRows<3>(3 * i);
      }
      ++row;
    }
  }
  EXPECT_EQ(row, m);
}

// Best feasible total thrust over many SLSQP starts (the solver's own solution among them).
double ReferenceMinimumThrust(const ControlAllocator& allocator, const Vector6d& u,
                              const Eigen::Matrix<double, 12, 1>& F_start, bool with_margin,
                              std::mt19937& rng) {
  ReferenceProblem problem{&allocator, allocator.pseudo_inverse() * u, with_margin};
  const int rows = NumReferenceRows(allocator);
  nlopt::opt opt(nlopt::LD_SLSQP, 6);
  opt.set_min_objective(ReferenceObjective, &problem);
  opt.add_inequality_mconstraint(ReferenceConstraints, &problem, std::vector<double>(rows, 1e-10));
  opt.set_xtol_rel(1e-10);
  opt.set_maxeval(400);
  std::normal_distribution<double> n(0.0, 3.0);
  double best = std::numeric_limits<double>::infinity();
  for (int start = 0; start < 24; ++start) {
    std::vector<double> z(6, 0.0);
    if (start == 1) {
      Eigen::Map<Eigen::Matrix<double, 6, 1>>(z.data()) =
          allocator.nullspace().transpose() * (F_start - problem.F0);
    } else if (start > 1) {
      for (double& v : z) v = n(rng);
    }
    double value = 0.0;
    try {
      opt.optimize(z, value);
    } catch (const std::exception&) {
      // Failed starts simply do not count.
    }
    std::vector<double> c(rows);
    ReferenceConstraints(rows, c.data(), 6, z.data(), nullptr, &problem);
    if (*std::max_element(c.begin(), c.end()) > 1e-7) continue;
    const auto F = problem.Forces(z.data());
    double total = 0.0;
    for (int i = 0; i < kNumGenerators; ++i) total += F.segment<3>(3 * i).norm();
    best = std::min(best, total);
  }
  return best;
}

PlatformModel TestPlatform(const test::TestUamOptions& o = {}) {
  return PlatformModel::FromModel(test::MakeTestUamModel(o));
}

const std::array<double, 4> kTilts = {0.0, M_PI / 4, 80.0 * M_PI / 180.0, M_PI};
const char* const kTiltNames[] = {"upright", "45°", "80°", "inverted"};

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

// Total thrust against the best of 24 SLSQP starts on the exact nonconvex program.
TEST(Allocation, DownwashAwareThrustIsNearTheMinimum) {
  const PlatformModel platform = TestPlatform();
  const ControlAllocator allocator(platform);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult r;
  std::mt19937 rng(7);
  double worst_excess = 0.0, worst_excess_true = 0.0, mean_excess = 0.0;
  int count = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Matrix3d R = Attitude(rng, kTilts[k % 4]);
    const Vector6d u = FeasibleWrench(rng, allocator, R);
    allocator.Reset(&ws);
    allocator.Allocate(u, 0.01, &ws, &r);
    ASSERT_EQ(r.status, AllocationStatus::kExact);
    Eigen::Matrix<double, 12, 1> F;
    for (int i = 0; i < kNumGenerators; ++i) {
      F.segment<3>(3 * i) = r.commands[i].thrust * ThrustDirection(r.commands[i].alpha, r.commands[i].beta);
    }
    const double reference = ReferenceMinimumThrust(allocator, u, F, true, rng);
    const double reference_true = ReferenceMinimumThrust(allocator, u, F, false, rng);
    ASSERT_TRUE(std::isfinite(reference)) << "case " << k;
    const double excess = (r.total_thrust - reference) / reference;
    worst_excess = std::max(worst_excess, excess);
    worst_excess_true = std::max(worst_excess_true, (r.total_thrust - reference_true) / reference_true);
    mean_excess += excess;
    ++count;
    // Documented margin (control/README.md): ≤ 2 % above the minimum with the same cones.
    EXPECT_LE(r.total_thrust, 1.02 * reference) << "case " << k << " (" << kTiltNames[k % 4] << ")";
  }
  std::cout << "total thrust above the multi-start minimum: worst " << 100 * worst_excess
            << " %, mean " << 100 * mean_excess / count << " % (same cones); worst "
            << 100 * worst_excess_true << " % against cones without the margin\n";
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
