// Trajectory optimisation: resampling, analytic gradients against finite differences, solves that
// keep every constraint.

#include "uamp/planner/optimization.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <random>

#include <atomic>
#include <chrono>
#include <thread>

#include "optimization_fixtures.h"
#include "planning_scenes.h"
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

TEST(ResampleKeepingVertices, KeepsEveryVertexAndCutsSegmentsEvenly) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 1 + trial % 6;
    const int points = 2 + trial % 8;
    const int T = points + trial % 30;  // at least one step per segment
    std::vector<Eigen::VectorXd> path;
    for (int i = 0; i < points; ++i) {
      path.push_back(Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); }));
    }
    const std::vector<Eigen::VectorXd> out = ResampleKeepingVertices(path, T);
    ASSERT_EQ(static_cast<int>(out.size()), T);
    // Every vertex appears, in order, exactly; between two vertices the steps are equal.
    std::size_t found = 0;
    for (int i = 0; i < points; ++i) {
      while (found < out.size() && !(out[found] == path[i])) ++found;
      ASSERT_LT(found, out.size()) << "trial " << trial << ": vertex " << i << " is missing";
    }
    ASSERT_NEAR(PathLength(out), PathLength(path), 1e-9 * (1.0 + PathLength(path)));
    // Segment i gets k_i ≥ 1 equal steps, within one of its share 1 + spare·L_i/L.
    const double total = PathLength(path);
    const int spare = T - 1 - (points - 1);
    std::size_t at = 0;
    for (int i = 1; i < points; ++i) {
      std::size_t next = at + 1;
      while (!(out[next] == path[i])) ++next;
      const int k = static_cast<int>(next - at);
      const double length = (path[i] - path[i - 1]).norm();
      ASSERT_GE(k, 1);
      ASSERT_LT(std::abs(k - 1 - spare * length / total), 1.0 + 1e-9) << "trial " << trial;
      for (std::size_t t = at + 1; t <= next; ++t) {
        ASSERT_NEAR((out[t] - out[t - 1]).norm(), length / k, 1e-12) << "trial " << trial;
      }
      at = next;
    }
  }
  // More segments than steps: plain arc-length resampling.
  std::vector<Eigen::VectorXd> many;
  for (int i = 0; i < 10; ++i) many.push_back(Eigen::Vector2d(i, i % 2));
  const auto out = ResampleKeepingVertices(many, 5);
  const auto expected = ResampleByArcLength(many, 5);
  for (int t = 0; t < 5; ++t) EXPECT_TRUE(MatricesNear(out[t], expected[t], 0.0)) << t;
  // Repeated points take no waypoints.
  const std::vector<Eigen::VectorXd> repeated{Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0),
                                              Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 0)};
  const auto cut = ResampleKeepingVertices(repeated, 5);
  ASSERT_EQ(cut.size(), 5u);
  for (int t = 0; t < 5; ++t) EXPECT_TRUE(MatricesNear(cut[t], Eigen::Vector2d(t / 4.0, 0), 1e-15));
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
  o.waypoints = 1;
  o.chain_tolerance = 1e-3;
  o.variable_weights = Eigen::VectorXd::Ones(3);
  const std::vector<std::string> problems = ValidateOptimizationOptions(o, 10);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0], "waypoints must be at least 2 (got 1)");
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
  // The sparse form (what AUGLAG's callbacks use): on a zero matrix it writes the same values, and
  // every non-zero entry lies inside a block it lists.
  {
    RowMajorMatrixXd sparse = RowMajorMatrixXd::Zero(m, N);
    Eigen::VectorXd c_sparse(m);
    std::vector<TrajectoryProblem::JacobianBlock> blocks;
    if (eq) {
      p->EqualityConstraints(z, c_sparse, sparse, &blocks);
    } else {
      p->InequalityConstraints(z, c_sparse, sparse, &blocks);
    }
    EXPECT_TRUE(c_sparse == c) << "values differ in the sparse form";
    EXPECT_TRUE(sparse == J) << "largest difference " << (sparse - J).cwiseAbs().maxCoeff();
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> listed =
        Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(m, N, false);
    for (const TrajectoryProblem::JacobianBlock& b : blocks) {
      ASSERT_TRUE(b.row >= 0 && b.row < m && b.column >= 0 && b.length > 0 &&
                  b.column + b.length <= N)
          << "block (" << b.row << ", " << b.column << ", " << b.length << ")";
      listed.row(b.row).segment(b.column, b.length).setConstant(true);
    }
    for (int r = 0; r < m; ++r) {
      for (int i = 0; i < N; ++i) {
        if (J(r, i) != 0.0) {
          ASSERT_TRUE(listed(r, i)) << "entry (" << r << ", " << i << ") unlisted";
        }
      }
    }
  }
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
  test::DoorStep step = MakeDoorStep(uamp::test::SourceDir(), 1.0, T);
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
  test::PillarStep step = MakePillarStep(uamp::test::SourceDir(), T);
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
  // Goal rows, then before tracking one clearance row per waypoint and segment midpoint.
  ASSERT_EQ(p.num_inequality_constraints(), 4 + 2 * (T - 1));
  // Track the pairs near the seed: they get rows of their own.
  p.TrackClearancePairs(p.Pack(step.seed));
  ASSERT_GT(p.num_inequality_constraints(), 4 + 2 * (T - 1));
  const double h = 1e-5;
  int active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::VectorXd z = RandomNear(rng, p, step.seed, 0.3);
    Eigen::VectorXd c(p.num_inequality_constraints());
    RowMajorMatrixXd none(0, 0);
    p.InequalityConstraints(z, c, none);
    for (int r = 4; r < c.size(); ++r) active += c[r] > -0.5 * options.collision_band;
    CheckObjectiveGradient(&p, z, h);
    // Rows (v² − r²)/(2r) have third derivatives of order (|v v'''| + 3|v' v''|)/r; the smallest
    // r is the goal's 0.005 m, so 1e3 bounds them.
    CheckConstraintJacobian(&p, Rows::kInequality, z, h, 1e3);
  }
  EXPECT_GT(active, 20) << "too few waypoints had pairs in the clearance band";
}

TEST(TrajectoryProblem, RelativeViolationAndBestFeasibleTracking) {
  const int T = 8;
  test::DoorStep step = MakeDoorStep(uamp::test::SourceDir(), 1.0, T);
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
  // Moving the base of waypoint 1 by 1 mm along x opens the chain by 1 mm in x.
  Eigen::VectorXd broken = z;
  broken[0] += 1e-3;
  EXPECT_NEAR(p.RelativeViolation(broken), 1e-3 / options.chain_tolerance, 1e-3);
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

TEST(TrajectoryProblem, RelaxToSeedMakesAValidSeedFeasible) {
  const int T = 13;
  test::PillarStep step = MakePillarStep(uamp::test::SourceDir(), T);
  // Pass the pillar at 12 mm (base sphere 0.27 + pillar 0.25 + 0.012) on a straight leg, and end
  // 7 mm from the goal position: valid, but inside the margin and outside s·tol = 5 mm.
  const double y = 0.25 + 0.27 + 0.012;
  std::vector<Eigen::VectorXd> corners(4, step.start);
  corners[1].head<2>() << -0.6, y;
  corners[2].head<2>() << 0.6, y;
  corners[3].head<2>() << 1.5, 0.007;
  step.seed = ResampleByArcLength(corners, T);
  const double c6 = step.clearance->Clearance(step.seed[6]);
  ASSERT_NEAR(c6, 0.012, 1e-4);
  OptimizationOptions options;
  options.waypoints = T;
  options.safety_distance = 0.01;
  options.clearance_margin = 0.005;
  TrajectoryProblem p(step.vkc->model(), std::nullopt, step.goal, step.start, options,
                      step.clearance.get(), 1.0, 1.0);
  const Eigen::VectorXd z = p.Pack(step.seed);
  EXPECT_GT(p.RelativeViolation(z), 1.0);
  p.RelaxToSeed(z);
  EXPECT_LE(p.RelativeViolation(z), 1.0);
  EXPECT_NEAR(p.clearance_target(6), c6, 1e-12);
  EXPECT_DOUBLE_EQ(p.clearance_target(1), 0.015) << "far from the pillar the margin stays";
  // A seed below the safety distance is not excused: the aim never drops below it.
  for (auto& x : step.seed) x[1] = std::min(x[1], 0.25 + 0.27 + 0.008);
  const Eigen::VectorXd z_close = p.Pack(step.seed);
  p.RelaxToSeed(z_close);
  EXPECT_DOUBLE_EQ(p.clearance_target(6), 0.01);
  EXPECT_GT(p.RelativeViolation(z_close), 1.0);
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
  test::DoorStep step = MakeDoorStep(uamp::test::SourceDir(), opening, T);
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
  EXPECT_NEAR(path.back()[step.hinge_variable], -opening,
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
  test::PillarStep step = MakePillarStep(uamp::test::SourceDir(), T);
  OptimizationOptions options;
  options.waypoints = T;
  options.safety_distance = 0.01;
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
  EXPECT_GE(clearance, *options.safety_distance + options.clearance_margin - 1e-4);
  EXPECT_LT(PathLength(path), 0.7 * PathLength(step.seed));
  EXPECT_LT(PathSmoothness(path), 0.3 * PathSmoothness(step.seed));
}

INSTANTIATE_TEST_SUITE_P(Algorithms, PillarSolve,
                         ::testing::Values(SolveCase{OptimizerAlgorithm::kAuglag, 30},
                                           SolveCase{OptimizerAlgorithm::kCcsaq, 30}),
                         CaseName);


// ---------------------------------------------------------------------------------------------
// The optimisation stage against a real collision world (FCL signed distances)

StepGoal BaseGoal(const Vkc& vkc, const Eigen::Vector3d& p) {
  StepGoal goal;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  goal.pose_targets.push_back(PoseTarget{vkc.base_link(), X});
  return goal;
}

// Fly from (−1.5, 0, 1) to (1.5, 0, 1) past a pillar (radius 0.1) at the origin; the seed
// zig-zags around it on the +y side, turning and swinging the arm.
struct PillarFlight {
  test::FreeFlight flight;
  StepGoal goal;
  std::vector<Eigen::VectorXd> seed;
};

// `world_margin`: the collision world's safety margin (the checker's notion of valid).
PillarFlight MakePillarFlight(double world_margin = 0.005) {
  PillarFlight p{test::MakeFreeFlight({test::Floor(), test::Pillar("pillar", 0.0, 0.0)},
                                      {-1.5, 0.0, 1.0}),
                 {},
                 {}};
  if (world_margin != 0.005) {
    CollisionWorldOptions world_options = test::SceneOptions(p.flight.robot);
    world_options.safety_margin = world_margin;
    p.flight.checker = std::make_unique<ConfigurationChecker>(
        p.flight.vkc,
        CollisionWorld(p.flight.vkc->shared_model(),
                       {test::Floor(), test::Pillar("pillar", 0.0, 0.0)}, world_options));
  }
  const Vkc& vkc = *p.flight.vkc;
  p.goal = BaseGoal(vkc, {1.5, 0.0, 1.0});
  const int arm_1 = vkc.model().joint(*vkc.model().FindJoint("arm_1")).q_index;
  const double xs[] = {-1.5, -1.1, -0.6, -0.2, 0.3, 0.7, 1.1, 1.5};
  const double ys[] = {0.0, 0.5, 0.9, 0.7, 1.0, 0.8, 0.4, 0.0};
  for (int k = 0; k < 8; ++k) {
    Eigen::VectorXd c(vkc.num_positions());
    c = p.flight.start;
    const bool inner = k > 0 && k < 7;
    c[0] = xs[k];
    c[1] = ys[k];
    c[2] = 1.0 + (k % 2 ? 0.15 : -0.1) * inner;
    c[5] = (k % 2 ? 0.3 : -0.2) * inner;
    c[arm_1] = (k % 2 ? 0.4 : -0.3) * inner;
    p.seed.push_back(c);
  }
  return p;
}

double MinWaypointClearance(const ConfigurationChecker& checker,
                            const std::vector<Eigen::VectorXd>& path) {
  double c = std::numeric_limits<double>::infinity();
  for (const Eigen::VectorXd& x : path) c = std::min(c, checker.Clearance(x));
  return c;
}

TEST(OptimizeTrajectory, FreeFlightPastAPillarIsShorterSmootherAndKeepsTheSafetyDistance) {
  PillarFlight p = MakePillarFlight();
  const ConfigurationChecker& checker = *p.flight.checker;
  ASSERT_EQ(FirstInvalidSegment(checker, p.seed, 0.005), -1) << "the seed must be valid";
  // The straight line is blocked, or the pillar proves nothing.
  ASSERT_GE(FirstInvalidSegment(checker, {p.seed.front(), p.seed.back()}, 0.005), 0);
  OptimizationOptions options;  // AUGLAG, 30 waypoints, the world's margin as safety
  options.time_limit_s = 60.0;  // a correctness test: no wall-clock limit on a loaded machine
  const OptimizationResult r = OptimizeTrajectory(checker, p.seed, p.goal, options);
  ASSERT_EQ(r.status, OptimizationStatus::kOptimized) << r.message;
  ASSERT_EQ(static_cast<int>(r.path.size()), options.waypoints);
  EXPECT_TRUE(r.measures.valid) << r.measures.problem;
  const std::vector<Eigen::VectorXd> resampled =
      ResampleKeepingVertices(p.seed, options.waypoints);
  EXPECT_LT(PathLength(r.path), 0.7 * PathLength(resampled))
      << PathLength(r.path) << " vs seed " << PathLength(resampled);
  EXPECT_LT(PathSmoothness(r.path), 0.3 * PathSmoothness(resampled))
      << PathSmoothness(r.path) << " vs seed " << PathSmoothness(resampled);
  EXPECT_DOUBLE_EQ(r.seed_length, PathLength(resampled));
  // Independently: every waypoint clear by the safety distance, every segment densely valid.
  const double safety = checker.world().safety_margin();
  EXPECT_GE(MinWaypointClearance(checker, r.path), safety);
  EXPECT_GE(r.measures.min_clearance, safety);
  EXPECT_EQ(FirstInvalidSegment(checker, r.path, 0.002), -1);
  EXPECT_TRUE(r.path.front() == p.flight.start);
  EXPECT_TRUE(GoalReached(*p.flight.vkc, p.goal, r.path.back()));
  EXPECT_LT(r.objective_after, r.objective_before);
}

// A seed on the closed-chain manifold: the hinge moves linearly, every waypoint is projected
// onto the manifold by IK from a disturbed guess (valid, but far from smooth).
std::vector<Eigen::VectorXd> WigglyDoorSeed(const test::DoorOpening& d, double hinge_goal,
                                            int waypoints) {
  const Model& m = d.vkc->model();
  const ClosedChain& chain = *d.vkc->closed_chain();
  IkWorkspace w(m);
  std::vector<bool> hold(m.num_positions(), false);
  hold[d.hinge_variable] = true;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::VectorXd> seed(waypoints, d.start);
  IkOptions options;
  options.tolerance = 1e-9;
  options.max_iterations = 200;
  for (int t = 1; t < waypoints; ++t) {
    Eigen::VectorXd guess = seed[t - 1];
    guess[d.hinge_variable] = d.start[d.hinge_variable] +
                              (hinge_goal - d.start[d.hinge_variable]) * t / (waypoints - 1);
    guess[2] += 0.02 * u(rng);
    guess[5] += 0.03 * u(rng);
    SolveIk(m, {PoseTarget{chain.link, chain.X_WB_fixed, chain.weights}}, hold, options, &guess,
            &w);
    seed[t] = guess;
  }
  return seed;
}

TEST(OptimizeTrajectory, ClosedChainStaysClosedAtEveryWaypoint) {
  test::DoorOpening d = test::MakeDoorOpening();
  const ConfigurationChecker& checker = *d.checker;
  const double hinge_goal = d.vkc->variables()[d.hinge_variable].sign * 1.0;
  StepGoal goal;
  goal.variable_targets = {{d.hinge_variable, hinge_goal}};
  const std::vector<Eigen::VectorXd> seed = WigglyDoorSeed(d, hinge_goal, 40);
  ASSERT_EQ(FirstInvalidSegment(checker, seed, 0.005), -1) << "the seed must be valid";
  OptimizationOptions options;
  options.time_limit_s = 60.0;
  const OptimizationResult r = OptimizeTrajectory(checker, seed, goal, options);
  ASSERT_EQ(r.status, OptimizationStatus::kOptimized) << r.message;
  double worst = 0.0;
  for (const Eigen::VectorXd& x : r.path) worst = std::max(worst, checker.ChainError(x));
  EXPECT_LE(worst, 1e-4);
  EXPECT_DOUBLE_EQ(r.measures.max_chain_error, worst);
  EXPECT_NEAR(r.path.back()[d.hinge_variable], hinge_goal, goal.variable_tolerance);
  EXPECT_EQ(FirstInvalidSegment(checker, r.path, 0.002), -1);
  const std::vector<Eigen::VectorXd> resampled = ResampleByArcLength(seed, options.waypoints);
  EXPECT_LT(PathSmoothness(r.path), 0.3 * PathSmoothness(resampled))
      << PathSmoothness(r.path) << " vs seed " << PathSmoothness(resampled);
  EXPECT_LT(PathLength(r.path), PathLength(resampled));
}

TEST(OptimizeTrajectory, TheRecheckRejectsAnInfeasibleOptimumAndKeepsTheSeed) {
  // Asking the optimiser for no clearance at all while the checker's world keeps a 2 cm margin:
  // the shortest path hugs the pillar closer than the checker allows. NLopt calls that optimal;
  // the re-check must not.
  PillarFlight p = MakePillarFlight(0.02);
  ASSERT_EQ(FirstInvalidSegment(*p.flight.checker, p.seed, 0.005), -1) << "the seed must be valid";
  const ConfigurationChecker& checker = *p.flight.checker;
  ASSERT_GT(checker.world().safety_margin(), 0.0);
  OptimizationOptions options;
  options.safety_distance = 0.0;
  options.clearance_margin = 0.0;
  options.time_limit_s = 60.0;
  const OptimizationResult r = OptimizeTrajectory(checker, p.seed, p.goal, options);
  EXPECT_EQ(r.status, OptimizationStatus::kSeedKept) << r.message;
  EXPECT_NE(r.message.find("fails the re-check"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("pillar"), std::string::npos) << r.message;
  EXPECT_LT(r.objective_optimized, r.objective_before) << "the rejected optimum was better";
  // What comes back is the resampled seed, and it is valid.
  const std::vector<Eigen::VectorXd> resampled =
      ResampleKeepingVertices(p.seed, options.waypoints);
  ASSERT_EQ(r.path.size(), resampled.size());
  for (std::size_t t = 0; t < resampled.size(); ++t) EXPECT_TRUE(r.path[t] == resampled[t]) << t;
  EXPECT_TRUE(r.measures.valid) << r.measures.problem;
  EXPECT_EQ(FirstInvalidSegment(checker, r.path, 0.005), -1);
}

// The optimiser never hands back a trajectory with a higher objective than its own feasible seed:
// perturbed zig-zags past the pillar and their optimised paths as seeds again (hard to improve on),
// with budgets from a few evaluations to the default, some with few waypoints and no segment rows.
// There answers clip the pillar between waypoints and the solves that add rows start from an
// infeasible point: one of them (trial 5, 500 evaluations) ends feasible but above the seed's
// objective, and the seed must then be returned, saying why.
TEST(OptimizeTrajectory, NeverReturnsAnObjectiveAboveItsFeasibleSeeds) {
  PillarFlight p = MakePillarFlight();
  const ConfigurationChecker& checker = *p.flight.checker;
  const double inf = std::numeric_limits<double>::infinity();
  const double safety = checker.world().safety_margin();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int cases = 0, seeds_kept_as_better = 0, generated = 0;
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Eigen::VectorXd> zigzag = p.seed;
    for (std::size_t t = 1; t + 1 < zigzag.size(); ++t) {
      zigzag[t][1] += 0.1 * u(rng);
      zigzag[t][2] += 0.05 * u(rng);
    }
    if (FirstInvalidSegment(checker, zigzag, 0.005) >= 0) continue;
    OptimizationOptions options;
    options.time_limit_s = 60.0;
    if (trial % 2) {
      // Few waypoints and no segment rows: answers clip the pillar between waypoints, and the
      // solves that add rows there start from an infeasible point.
      options.waypoints = 10;
      options.segment_checks = 0;
    }
    const OptimizationResult first = OptimizeTrajectory(checker, zigzag, p.goal, options);
    const std::vector<Eigen::VectorXd>* seeds[] = {&zigzag, &first.path};
    for (const std::vector<Eigen::VectorXd>* seed : seeds) {
      for (int budget : {3, 10, 40, 500}) {
        options.max_evaluations = budget;
        const OptimizationResult r = OptimizeTrajectory(checker, *seed, p.goal, options);
        if (r.message.find("segment points added") != std::string::npos) ++generated;
        SCOPED_TRACE("trial " + std::to_string(trial) + " budget " + std::to_string(budget) +
                     ": " + r.message);
        ASSERT_NE(r.status, OptimizationStatus::kFailed);
        const std::vector<Eigen::VectorXd> resampled =
            ResampleKeepingVertices(*seed, options.waypoints);
        const TrajectoryMeasures seed_check =
            CheckTrajectory(checker, resampled, resampled.front(), p.goal, options, safety, inf,
                            inf);
        if (!seed_check.valid) continue;
        ++cases;
        EXPECT_LE(r.objective_after, r.objective_before)
            << "returned " << r.objective_after << " above the seed's " << r.objective_before
            << " (difference " << r.objective_after - r.objective_before << ")";
        if (r.status == OptimizationStatus::kSeedKept &&
            r.message.find("above the seed's") != std::string::npos) {
          ++seeds_kept_as_better;
          EXPECT_NE(r.message.find("has the objective"), std::string::npos);
        }
      }
    }
  }
  EXPECT_GE(cases, 30);
  EXPECT_GE(generated, 1) << "no solve added segment rows: the case that can go wrong is missing";
  std::printf("%d cases (%d with segment rows added), %d seeds kept because NLopt's feasible "
              "answer was worse\n",
              cases, generated, seeds_kept_as_better);
}

TEST(OptimizeTrajectory, NoneReturnsTheSeedAsGivenWithItsMeasures) {
  PillarFlight p = MakePillarFlight();
  OptimizationOptions options;
  options.algorithm = OptimizerAlgorithm::kNone;
  const OptimizationResult r = OptimizeTrajectory(*p.flight.checker, p.seed, p.goal, options);
  EXPECT_EQ(r.status, OptimizationStatus::kSkipped);
  ASSERT_EQ(r.path.size(), p.seed.size());
  for (std::size_t t = 0; t < p.seed.size(); ++t) EXPECT_TRUE(r.path[t] == p.seed[t]);
  EXPECT_TRUE(r.measures.valid) << r.measures.problem;
  EXPECT_DOUBLE_EQ(r.measures.length, PathLength(p.seed));
  EXPECT_EQ(r.evaluations, 0);
}

TEST(OptimizeTrajectory, CancelStopsTheSolveAndReturnsTheSeed) {
  PillarFlight p = MakePillarFlight();
  std::atomic<bool> cancel{true};
  const OptimizationResult before =
      OptimizeTrajectory(*p.flight.checker, p.seed, p.goal, {}, &cancel);
  EXPECT_EQ(before.status, OptimizationStatus::kCancelled);
  EXPECT_EQ(before.evaluations, 0);
  // Cancelled from another thread while NLopt runs (a solve takes tens of milliseconds).
  cancel = false;
  OptimizationOptions options;
  options.objective_tolerance = 1e-9;  // keep it busy
  options.max_evaluations = 100000;
  options.time_limit_s = 60.0;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    cancel = true;
  });
  const OptimizationResult r = OptimizeTrajectory(*p.flight.checker, p.seed, p.goal, options,
                                                  &cancel);
  stopper.join();
  EXPECT_EQ(r.status, OptimizationStatus::kCancelled) << r.message;
  EXPECT_EQ(r.path.size(), p.seed.size());
  EXPECT_LT(r.evaluations, options.max_evaluations);
}

TEST(OptimizeTrajectory, BadInputIsAFailureWithAReason) {
  PillarFlight p = MakePillarFlight();
  const ConfigurationChecker& checker = *p.flight.checker;
  OptimizationResult r = OptimizeTrajectory(checker, {}, p.goal, {});
  EXPECT_EQ(r.status, OptimizationStatus::kFailed);
  EXPECT_EQ(r.message, "the seed path is empty");
  std::vector<Eigen::VectorXd> short_point = p.seed;
  short_point[3] = Eigen::VectorXd::Zero(4);
  r = OptimizeTrajectory(checker, short_point, p.goal, {});
  EXPECT_EQ(r.status, OptimizationStatus::kFailed);
  EXPECT_EQ(r.message, "seed waypoint 3 is not a finite configuration of 10 values");
  OptimizationOptions options;
  options.waypoints = 1;
  options.time_limit_s = 0.0;
  r = OptimizeTrajectory(checker, p.seed, p.goal, options);
  EXPECT_EQ(r.status, OptimizationStatus::kFailed);
  EXPECT_EQ(r.message,
            "invalid optimisation options: waypoints must be at least 2 (got 1); time_limit_s "
            "must be finite and > 0 s");
  // A seed through the pillar comes back as given with "none", and the re-check names the problem.
  std::vector<Eigen::VectorXd> colliding = p.seed;
  colliding[4][1] = 0.0;  // through the pillar
  colliding[4][0] = 0.0;
  options = {};
  options.algorithm = OptimizerAlgorithm::kNone;
  r = OptimizeTrajectory(checker, colliding, p.goal, options);
  EXPECT_EQ(r.status, OptimizationStatus::kSkipped);
  EXPECT_FALSE(r.measures.valid);
  EXPECT_NE(r.measures.problem.find("at waypoint 4 (base_link — pillar) is below the safety"),
            std::string::npos)
      << r.measures.problem;
  EXPECT_NE(r.message.find("fails the re-check"), std::string::npos) << r.message;
}

// The clearance rows with real signed distances (boxes and prisms, FCL): gradients against
// central differences where the closest features do not change within the step.
TEST(TrajectoryProblem, CollisionClearanceRowsMatchFiniteDifferences) {
  PillarFlight p = MakePillarFlight();
  const ConfigurationChecker& checker = *p.flight.checker;
  const int T = 8;
  CollisionClearance clearance(checker.world());
  OptimizationOptions options;
  options.waypoints = T;
  options.safety_distance = 0.005;
  options.collision_band = 0.3;  // wide, so that many pairs take part
  TrajectoryProblem problem(p.flight.vkc->model(), std::nullopt, p.goal, p.flight.start, options,
                            &clearance, 1.0, 1.0);
  std::mt19937 rng(21);
  std::vector<Eigen::VectorXd> near = ResampleByArcLength(p.seed, T);
  for (auto& x : near) x[1] *= 0.5;  // closer to the pillar
  const int m = problem.num_inequality_constraints();
  const int N = problem.num_variables();
  const double h = 1e-6;
  int checked = 0, active = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd z = RandomNear(rng, problem, near, 0.05);
    Eigen::VectorXd c(m), cp(m), cm(m);
    RowMajorMatrixXd J(m, N), none(0, 0);
    problem.InequalityConstraints(z, c, J);
    for (int i = 0; i < N; ++i) {
      Eigen::VectorXd zp = z, zm = z;
      zp[i] += h;
      zm[i] -= h;
      problem.InequalityConstraints(zp, cp, none);
      problem.InequalityConstraints(zm, cm, none);
      for (int r = 2; r < m; ++r) {  // the clearance rows (after the 2 goal rows)
        const double fd = (cp[r] - cm[r]) / (2 * h);
        // Where a closest feature switches inside ±h the one-sided slopes differ; skip those
        // (the second difference exposes them), check the rest.
        const double curvature = std::abs(cp[r] - 2 * c[r] + cm[r]) / (h * h);
        if (curvature > 1e3) continue;
        ++checked;
        active += std::abs(J(r, i)) > 1e-9;
        ASSERT_NEAR(J(r, i), fd, 1e-6 * (1.0 + std::abs(fd)))
            << problem.InequalityName(r) << " column " << i << " trial " << trial;
      }
    }
  }
  EXPECT_GT(active, 200) << "too few clearance gradients were non-zero (" << checked << " checked)";
}

}  // namespace
}  // namespace uamp::planner
