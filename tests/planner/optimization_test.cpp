// Trajectory optimisation: resampling, analytic gradients against finite differences, solves that
// keep every constraint.

#include "uamp/planner/optimization.h"

#include <gtest/gtest.h>

#include <random>

#include "optimization_fixtures.h"
#include "test_util.h"

namespace uamp::planner {
namespace {

using test::MakeDoorStep;
using test::MakePillarStep;
using uamp::test::MatricesNear;

// ---------------------------------------------------------------------------------------------
// Resampling and path measures

TEST(ResampleByArcLength, EquallySpacedOnThePolylineWithEndsKept) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    // n ≥ 2: random segments then meet only at their ends, so each point lies on one segment.
    const int n = 2 + trial % 6;
    const int points = 2 + trial % 9;
    std::vector<Eigen::VectorXd> path;
    for (int i = 0; i < points; ++i) path.push_back(Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); }));
    Eigen::VectorXd weights = Eigen::VectorXd::NullaryExpr(n, [&] { return 0.5 + std::abs(u(rng)); });
    const int T = 2 + trial % 40;
    const std::vector<Eigen::VectorXd> out = ResampleByArcLength(path, T, weights);
    ASSERT_EQ(static_cast<int>(out.size()), T);
    ASSERT_TRUE(MatricesNear(out.front(), path.front(), 0.0));
    ASSERT_TRUE(MatricesNear(out.back(), path.back(), 0.0));
    const double length = PathLength(path, weights);
    // Arc-length positions of the outputs along the polyline are k·L/(T−1): measure each one by
    // projecting onto the polyline segment it lies on.
    double s = 0.0;
    std::size_t segment = 1;
    for (int k = 0; k < T; ++k) {
      // Find the segment holding out[k] (collinear and between its ends).
      bool found = false;
      for (std::size_t j = segment; j < path.size() && !found; ++j) {
        const Eigen::VectorXd a = path[j - 1], b = path[j];
        const Eigen::VectorXd ab = (b - a).cwiseProduct(weights);
        const double len = ab.norm();
        const Eigen::VectorXd ap = (out[k] - a).cwiseProduct(weights);
        const double along = len > 0 ? ap.dot(ab) / len : 0.0;
        const double off = (ap - (len > 0 ? along / len : 0.0) * ab).norm();
        if (off < 1e-9 && along >= -1e-9 && along <= len + 1e-9) {
          double before = 0.0;
          for (std::size_t i = 1; i < j; ++i) before += (path[i] - path[i - 1]).cwiseProduct(weights).norm();
          s = before + along;
          segment = j;
          found = true;
        }
      }
      ASSERT_TRUE(found) << "trial " << trial << " waypoint " << k << " is not on the polyline";
      ASSERT_NEAR(s, length * k / (T - 1), 1e-9 * (1 + length)) << "trial " << trial << " k " << k;
    }
  }
}

TEST(ResampleByArcLength, DegenerateAndBadInput) {
  const Eigen::Vector2d p(1, 2);
  const std::vector<Eigen::VectorXd> single{p};
  for (const auto& q : ResampleByArcLength(single, 5)) EXPECT_TRUE(MatricesNear(q, p, 0.0));
  const std::vector<Eigen::VectorXd> still{p, p, p};
  EXPECT_EQ(ResampleByArcLength(still, 4).size(), 4u);
  auto expect_error = [](auto&& f, const std::string& text) {
    try {
      f();
      ADD_FAILURE() << "expected an error containing: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_error([] { ResampleByArcLength({}, 5); }, "the path is empty");
  expect_error([&] { ResampleByArcLength(single, 1); }, "need at least 2 waypoints, got 1");
  expect_error([&] { ResampleByArcLength({p, Eigen::Vector3d::Zero()}, 3); },
               "point 1 has 3 values, point 0 has 2");
  expect_error([&] { ResampleByArcLength(single, 3, Eigen::Vector3d::Ones()); },
               "3 weights for points of 2 values");
}

TEST(PathMeasures, LengthAndSmoothnessOfKnownPaths) {
  const std::vector<Eigen::VectorXd> line{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0),
                                          Eigen::Vector2d(2, 0)};
  EXPECT_DOUBLE_EQ(PathLength(line), 2.0);
  EXPECT_DOUBLE_EQ(PathSmoothness(line), 0.0);
  const std::vector<Eigen::VectorXd> corner{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0),
                                            Eigen::Vector2d(1, 1)};
  EXPECT_DOUBLE_EQ(PathLength(corner), 2.0);
  EXPECT_DOUBLE_EQ(PathSmoothness(corner), 2.0);  // Δ² = (−1, 1)
  EXPECT_DOUBLE_EQ(PathLength(corner, Eigen::Vector2d(2, 1)), 3.0);
}

TEST(OptimizerAlgorithm, NamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (const std::string& name : OptimizerAlgorithmNames()) {
    EXPECT_EQ(OptimizerAlgorithmName(ParseOptimizerAlgorithm(name)), name);
  }
  try {
    ParseOptimizerAlgorithm("slsqp");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown optimizer \"slsqp\" (valid: \"none\", \"SLSQP\", \"AUGLAG\", \"CCSAQ\")");
  }
}

TEST(OptimizationOptions, ValidationNamesTheField) {
  EXPECT_TRUE(ValidateOptimizationOptions({}, 10).empty());
  OptimizationOptions o;
  o.waypoints = 2;
  o.chain_tolerance = 1e-3;
  o.variable_weights = Eigen::VectorXd::Ones(3);
  const std::vector<std::string> problems = ValidateOptimizationOptions(o, 10);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0], "waypoints must be at least 3 (got 2)");
  EXPECT_EQ(problems[1], "variable_weights must have one value per chain variable (10), got 3");
  EXPECT_EQ(problems[2], "chain_tolerance must be > 0 and below max_chain_error");
}

// ---------------------------------------------------------------------------------------------
// Finite-difference checks of every gradient

// Central differences with step h: truncation error ≤ h²/6 · |f'''| and rounding error
// ≈ ε·|f|/h. The functions here have third derivatives of order 10 (rotations and lever arms of
// a metre or less, the scaled goal and clearance rows ×1/tol²·h² is accounted for by `scale`), so
// the tolerance is 10·(h²·scale + ε·|f|/h).
double FdTolerance(double h, double scale, double magnitude) {
  return 10.0 * (h * h * scale + 2.2e-16 * std::max(1.0, magnitude) / h);
}

// Random z near a seed (so the chain, the goal and the clearance rows are all non-trivial).
Eigen::VectorXd RandomNear(std::mt19937& rng, const TrajectoryProblem& p,
                           const std::vector<Eigen::VectorXd>& seed, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd z = p.Pack(seed);
  for (int i = 0; i < z.size(); ++i) {
    z[i] = std::clamp(z[i] + spread * u(rng), p.lower_bounds()[i] + 1e-3,
                      p.upper_bounds()[i] - 1e-3);
  }
  return z;
}

void CheckObjectiveGradient(TrajectoryProblem* p, const Eigen::VectorXd& z, double h) {
  Eigen::VectorXd g(p->num_variables());
  const double f = p->Objective(z, g);
  Eigen::VectorXd fd(p->num_variables());
  Eigen::VectorXd none(0);
  for (int i = 0; i < z.size(); ++i) {
    Eigen::VectorXd zp = z, zm = z;
    zp[i] += h;
    zm[i] -= h;
    fd[i] = (p->Objective(zp, none) - p->Objective(zm, none)) / (2 * h);
  }
  // The objective is quadratic: central differences are exact up to rounding.
  EXPECT_TRUE(MatricesNear(g, fd, FdTolerance(h, 0.0, f))) << "objective gradient";
}

enum class Rows { kEquality, kInequality };

void CheckConstraintJacobian(TrajectoryProblem* p, Rows rows, const Eigen::VectorXd& z, double h,
                             double scale) {
  const bool eq = rows == Rows::kEquality;
  const int m = eq ? p->num_equality_constraints() : p->num_inequality_constraints();
  ASSERT_GT(m, 0);
  const int N = p->num_variables();
  Eigen::VectorXd c(m), cp(m), cm(m);
  RowMajorMatrixXd J(m, N), none(0, 0);
  auto eval = [&](const Eigen::VectorXd& x, Eigen::VectorXd* out, RowMajorMatrixXd* jac) {
    if (eq) {
      p->EqualityConstraints(x, *out, *jac);
    } else {
      p->InequalityConstraints(x, *out, *jac);
    }
  };
  eval(z, &c, &J);
  RowMajorMatrixXd fd(m, N);
  for (int i = 0; i < N; ++i) {
    Eigen::VectorXd zp = z, zm = z;
    zp[i] += h;
    zm[i] -= h;
    eval(zp, &cp, &none);
    eval(zm, &cm, &none);
    fd.col(i) = (cp - cm) / (2 * h);
  }
  for (int r = 0; r < m; ++r) {
    const double tol = FdTolerance(h, scale, std::abs(c[r]) + 1.0);
    ASSERT_TRUE(MatricesNear(J.row(r), fd.row(r), tol))
        << (eq ? p->EqualityName(r) : p->InequalityName(r));
  }
}

TEST(TrajectoryProblem, ClosedChainGradientsMatchFiniteDifferences) {
  std::mt19937 rng(11);
  const int T = 6;
  test::DoorStep step = MakeDoorStep(1.0, T);
  OptimizationOptions options;
  options.waypoints = T;
  TrajectoryProblem p(step.vkc->model(), step.vkc->closed_chain(), step.goal, step.start, options,
                      nullptr, 0.05, 0.05);
  p.EnableAllStepLimits();
  ASSERT_EQ(p.num_equality_constraints(), 6 * (T - 1));
  // The hinge target is a bound; the inequality rows are the step limits.
  ASSERT_EQ(p.num_inequality_constraints(), (2 * T - 3) * p.num_positions());
  const double h = 1e-5;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd z = RandomNear(rng, p, step.seed, 0.2);
    CheckObjectiveGradient(&p, z, h);
    CheckConstraintJacobian(&p, Rows::kEquality, z, h, 1.0);
    // Step rows (v² − r²)/(2r): third derivative 0, second 1/r = 20.
    CheckConstraintJacobian(&p, Rows::kInequality, z, h, 1e3);
  }
}

TEST(TrajectoryProblem, PoseGoalAndClearanceGradientsMatchFiniteDifferences) {
  std::mt19937 rng(12);
  const int T = 5;
  test::PillarStep step = MakePillarStep(T);
  // Pull the seed towards the pillar so that pairs enter the band.
  for (auto& x : step.seed) x[1] *= 0.35;
  // Pose targets with partial weights too.
  step.goal.pose_targets.push_back(PoseTarget{step.vkc->end_effector_link(),
                                              PoseFromXyzRpy({1.6, 0.1, 0.8}, {0.1, 1.4, -0.3})});
  step.goal.pose_targets.back().weights << 1, 0, 1, 0, 1, 1;
  OptimizationOptions options;
  options.waypoints = T;
  options.collision_band = 0.3;
  TrajectoryProblem p(step.vkc->model(), std::nullopt, step.goal, step.start, options,
                      step.clearance.get(), 0.3, 0.3);
  ASSERT_EQ(p.num_inequality_constraints(), 4 + (T - 1));
  const double h = 1e-5;
  int active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::VectorXd z = RandomNear(rng, p, step.seed, 0.3);
    Eigen::VectorXd c(p.num_inequality_constraints());
    RowMajorMatrixXd none(0, 0);
    p.InequalityConstraints(z, c, none);
    for (int t = 1; t < T; ++t) active += c[4 + t - 1] > -0.5 * options.collision_band;
    CheckObjectiveGradient(&p, z, h);
    // Rows (v² − r²)/(2r) have third derivatives of order (|v v'''| + 3|v' v''|)/r; the smallest
    // r is the goal's 0.005 m, so 1e3 bounds them.
    CheckConstraintJacobian(&p, Rows::kInequality, z, h, 1e3);
  }
  EXPECT_GT(active, 20) << "too few waypoints had pairs in the clearance band";
}

TEST(TrajectoryProblem, RelativeViolationAndBestFeasibleTracking) {
  const int T = 8;
  test::DoorStep step = MakeDoorStep(1.0, T);
  OptimizationOptions options;
  options.waypoints = T;
  TrajectoryProblem p(step.vkc->model(), step.vkc->closed_chain(), step.goal, step.start, options,
                      nullptr, 1.0, 1.0);
  // The seed is on the manifold and reaches the goal: feasible.
  const Eigen::VectorXd z = p.Pack(step.seed);
  EXPECT_LE(p.RelativeViolation(z), 1.0);
  Eigen::VectorXd none(0);
  const double f = p.Objective(z, none);
  ASSERT_TRUE(p.best_feasible().has_value());
  EXPECT_DOUBLE_EQ(p.best_feasible_objective(), f);
  // Breaking the chain at one waypoint by 1 mm makes it infeasible by 1e-3 / tolerance.
  Eigen::VectorXd broken = z;
  broken[0] += 1e-3;  // base x of waypoint 1
  EXPECT_GT(p.RelativeViolation(broken), 100.0);
  // A better but infeasible point does not replace the best feasible one.
  Eigen::VectorXd straight = z;
  for (int t = 1; t < T; ++t) {
    straight.segment((t - 1) * p.num_positions(), p.num_positions()) =
        step.start + (step.seed.back() - step.start) * t / (T - 1.0);
  }
  const double f_straight = p.Objective(straight, none);
  ASSERT_LT(f_straight, f);
  EXPECT_GT(p.RelativeViolation(straight), 1.0);
  EXPECT_DOUBLE_EQ(p.best_feasible_objective(), f);
}

// ---------------------------------------------------------------------------------------------
// Solves

double MaxChainError(const Vkc& vkc, const std::vector<Eigen::VectorXd>& path) {
  const ClosedChain& chain = *vkc.closed_chain();
  KinematicsData data = MakeKinematicsData(vkc.model());
  Eigen::MatrixXd none(0, 0);
  double worst = 0.0;
  for (const Eigen::VectorXd& x : path) {
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
    worst = std::max(worst, CalcPoseResidual(vkc.model(), data, chain.link, chain.X_WB_fixed,
                                             chain.weights, none)
                                .cwiseAbs()
                                .maxCoeff());
  }
  return worst;
}

// The solvers that reach a feasible optimum on these steps. SLSQP does not here: on the door with
// T = 10 it stops at the seed, on the pillar with T = 12 it reports FTOL_REACHED inside the
// clearance band (NLopt #368) — cases for the re-check, tested with OptimizeTrajectory.
// CCSAQ cannot keep closed chains (no equality constraints; the ± band stalls it).
struct SolveCase {
  OptimizerAlgorithm algorithm;
  int waypoints;
};

std::string CaseName(const ::testing::TestParamInfo<SolveCase>& param_info) {
  return std::string(OptimizerAlgorithmName(param_info.param.algorithm)) + "_T" +
         std::to_string(param_info.param.waypoints);
}

class ClosedChainSolve : public ::testing::TestWithParam<SolveCase> {};

TEST_P(ClosedChainSolve, KeepsTheChainClosedAtEveryWaypointAndReachesTheGoal) {
  const int T = GetParam().waypoints;
  const double opening = 1.2;
  test::DoorStep step = MakeDoorStep(opening, T);
  OptimizationOptions options;
  options.waypoints = T;
  options.algorithm = GetParam().algorithm;
  options.max_evaluations = 3000;
  options.time_limit_s = 60.0;
  ASSERT_LT(MaxChainError(*step.vkc, step.seed), 1e-8);
  TrajectoryProblem p(step.vkc->model(), step.vkc->closed_chain(), step.goal, step.start, options,
                      nullptr, 0.2, 0.2);
  const Eigen::VectorXd z0 = p.Pack(step.seed);
  Eigen::VectorXd none(0);
  const double f0 = p.Objective(z0, none);
  const SolveReport report = SolveTrajectoryProblem(&p, z0, options);
  const std::vector<Eigen::VectorXd> path = p.Unpack(report.z);
  const double f1 = p.Objective(report.z, none);
  std::cout << OptimizerAlgorithmName(options.algorithm) << ": " << report.message << ", "
            << report.evaluations << " evaluations, " << report.time_s * 1e3
            << " ms, objective " << f0 << " -> " << f1 << ", chain error "
            << MaxChainError(*step.vkc, path) << ", smoothness " << PathSmoothness(step.seed)
            << " -> " << PathSmoothness(path) << "\n";
  EXPECT_LE(MaxChainError(*step.vkc, path), options.max_chain_error);
  EXPECT_NEAR(path.back()[step.hinge_variable], opening,
              options.goal_tolerance_fraction * step.goal.variable_tolerance + 1e-12);
  EXPECT_LT(f1, 0.8 * f0);
  EXPECT_LT(PathSmoothness(path), 0.3 * PathSmoothness(step.seed));
}

INSTANTIATE_TEST_SUITE_P(Algorithms, ClosedChainSolve,
                         ::testing::Values(SolveCase{OptimizerAlgorithm::kAuglag, 30}),
                         CaseName);

class PillarSolve : public ::testing::TestWithParam<SolveCase> {};

TEST_P(PillarSolve, ShorterSmootherAndClear) {
  const int T = GetParam().waypoints;
  test::PillarStep step = MakePillarStep(T);
  OptimizationOptions options;
  options.waypoints = T;
  options.algorithm = GetParam().algorithm;
  options.max_evaluations = 5000;
  options.time_limit_s = 60.0;
  TrajectoryProblem p(step.vkc->model(), std::nullopt, step.goal, step.start, options,
                      step.clearance.get(), 0.5, 0.5);
  const Eigen::VectorXd z0 = p.Pack(step.seed);
  const SolveReport report = SolveTrajectoryProblem(&p, z0, options);
  const std::vector<Eigen::VectorXd> path = p.Unpack(report.z);
  double clearance = std::numeric_limits<double>::infinity();
  for (const auto& x : path) clearance = std::min(clearance, step.clearance->Clearance(x));
  std::cout << OptimizerAlgorithmName(options.algorithm) << ": " << report.message << ", "
            << report.evaluations << " evaluations, " << report.time_s * 1e3 << " ms, length "
            << PathLength(step.seed) << " -> " << PathLength(path) << ", smoothness "
            << PathSmoothness(step.seed) << " -> " << PathSmoothness(path) << ", clearance "
            << clearance << "\n";
  // At the waypoints the optimiser aims for the safety distance plus the margin.
  EXPECT_GE(clearance, options.safety_distance + options.clearance_margin - 1e-4);
  EXPECT_LT(PathLength(path), 0.7 * PathLength(step.seed));
  EXPECT_LT(PathSmoothness(path), 0.3 * PathSmoothness(step.seed));
}

INSTANTIATE_TEST_SUITE_P(Algorithms, PillarSolve,
                         ::testing::Values(SolveCase{OptimizerAlgorithm::kAuglag, 30},
                                           SolveCase{OptimizerAlgorithm::kCcsaq, 30}),
                         CaseName);

}  // namespace
}  // namespace uamp::planner
