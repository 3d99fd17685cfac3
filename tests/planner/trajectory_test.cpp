// Properties of timed trajectories and of time parameterisation: limits never exceeded (sampled
// at 1 kHz and at the analytic extrema), waypoints passed exactly, continuity, derivatives,
// duration against the bang-bang minimum, bad input, and allocation-free evaluation.

#include "uamp/model/trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "allocation_counter.h"
#include "test_util.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {
namespace {

using ::testing::HasSubstr;
using uamp::test::MatricesNear;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();

// The header's cubic Hermite formulas, written out independently of Trajectory::Evaluate: what a
// client rebuilding the curve from the plan document would do. Segment k at s ∈ [0, 1].
struct Sample {
  Eigen::VectorXd q, qd, qdd, jerk;
};
Sample Reference(const Trajectory& trajectory, int k, double s) {
  const double h = trajectory.knot_times()[k + 1] - trajectory.knot_times()[k];
  const Eigen::VectorXd& q0 = trajectory.knot_positions()[k];
  const Eigen::VectorXd& q1 = trajectory.knot_positions()[k + 1];
  const Eigen::VectorXd& v0 = trajectory.knot_velocities()[k];
  const Eigen::VectorXd& v1 = trajectory.knot_velocities()[k + 1];
  const Eigen::VectorXd d = (q1 - q0) / h;
  Sample r;
  r.q = (2 * s * s * s - 3 * s * s + 1) * q0 + (s * s * s - 2 * s * s + s) * h * v0 +
        (-2 * s * s * s + 3 * s * s) * q1 + (s * s * s - s * s) * h * v1;
  r.qd = 6 * s * (1 - s) * d + (3 * s * s - 4 * s + 1) * v0 + (3 * s * s - 2 * s) * v1;
  r.qdd = ((6 - 12 * s) * d + (6 * s - 4) * v0 + (6 * s - 2) * v1) / h;
  r.jerk = (-12 * d + 6 * v0 + 6 * v1) / (h * h);
  return r;
}

struct Evaluation {
  Eigen::VectorXd q, qd, qdd;
};
Evaluation Eval(const Trajectory& trajectory, double t) {
  const int n = trajectory.num_variables();
  Evaluation e{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  trajectory.Evaluate(t, e.q, e.qd, e.qdd);
  return e;
}

// A random waypoint path with repeated waypoints, steps where only some variables move, and
// tiny and huge steps; random limits, some unlimited.
struct RandomProblem {
  std::vector<Eigen::VectorXd> waypoints;
  TimingLimits limits;
  TimeParameterizationOptions options;
};
RandomProblem MakeRandomProblem(std::mt19937& rng, int trial) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) {
    return std::exp(std::log(lo) + unit(rng) * (std::log(hi) - std::log(lo)));
  };
  RandomProblem p;
  const int n = 1 + trial % 12;
  const int num_waypoints = 1 + std::uniform_int_distribution<int>(0, 39)(rng);
  p.limits.max_velocity.resize(n);
  p.limits.max_acceleration.resize(n);
  for (int i = 0; i < n; ++i) {
    p.limits.max_velocity[i] = unit(rng) < 0.08 ? kInf : log_uniform(0.2, 5.0);
    p.limits.max_acceleration[i] = unit(rng) < 0.08 ? kInf : log_uniform(0.2, 10.0);
  }
  const double scale = log_uniform(1e-4, 1.0);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = 3.0 * u(rng);
  p.waypoints.push_back(q);
  for (int w = 1; w < num_waypoints; ++w) {
    const double kind = unit(rng);
    if (kind < 0.1) {  // exact repeat
      p.waypoints.push_back(q);
      continue;
    }
    double step = scale;
    if (kind < 0.2)
      step *= 1e-9;  // tiny
    else if (kind < 0.25)
      step *= 10.0;  // huge
    for (int i = 0; i < n; ++i) {
      if (unit(rng) < 0.2) continue;  // this variable stays
      q[i] += step * u(rng);
    }
    p.waypoints.push_back(q);
  }
  if (trial % 5 == 0) {
    p.options.velocity_scale = 0.3 + 0.7 * unit(rng);
    p.options.acceleration_scale = 0.3 + 0.7 * unit(rng);
  }
  if (trial % 7 == 0) p.options.min_segment_duration = log_uniform(1e-5, 0.1);
  if (trial % 11 == 0) p.options.max_iterations = trial % 3;
  return p;
}

// Index of the knot each waypoint should land on: repeats share their predecessor's knot.
std::vector<int> WaypointKnots(const std::vector<Eigen::VectorXd>& waypoints) {
  std::vector<int> knots = {0};
  for (std::size_t w = 1; w < waypoints.size(); ++w) {
    knots.push_back(knots.back() + (waypoints[w] == waypoints[w - 1] ? 0 : 1));
  }
  return knots;
}

::testing::AssertionResult WithinLimit(const Eigen::VectorXd& value, const Eigen::VectorXd& limit,
                                       const char* what, double t) {
  for (Eigen::Index i = 0; i < value.size(); ++i) {
    if (!(std::abs(value[i]) <= limit[i])) {
      return ::testing::AssertionFailure()
             << what << " of variable " << i << " at t = " << t << ": |" << value[i] << "| > "
             << limit[i] << " (excess " << std::abs(value[i]) - limit[i] << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(TimeParameterize, RandomPathsMeetEveryLimitAndPassThroughTheWaypoints) {
  std::mt19937 rng(20240611);
  std::int64_t samples = 0;
  double worst_velocity_use = 0.0, worst_acceleration_use = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const RandomProblem p = MakeRandomProblem(rng, trial);
    const Trajectory trajectory = TimeParameterize(p.waypoints, p.limits, p.options);
    const int n = trajectory.num_variables();
    const int num_knots = trajectory.num_knots();
    const std::vector<double>& times = trajectory.knot_times();
    const Eigen::VectorXd v_max = p.options.velocity_scale * p.limits.max_velocity;
    const Eigen::VectorXd a_max = p.options.acceleration_scale * p.limits.max_acceleration;
    ASSERT_EQ(n, static_cast<int>(p.waypoints[0].size()));

    // Waypoints: each at its knot, exactly (repeats merged into one knot).
    const std::vector<int> knots = WaypointKnots(p.waypoints);
    ASSERT_EQ(num_knots, knots.back() + 1);
    for (std::size_t w = 0; w < p.waypoints.size(); ++w) {
      ASSERT_TRUE(MatricesNear(Eval(trajectory, times[knots[w]]).q, p.waypoints[w], 1e-12))
          << "waypoint " << w << " at knot " << knots[w];
    }
    ASSERT_EQ(times[0], 0.0);
    for (int k = 0; k + 1 < num_knots; ++k) {
      ASSERT_GE(times[k + 1] - times[k], p.options.min_segment_duration * (1 - 1e-12))
          << "segment " << k;
    }

    // At rest at both ends.
    ASSERT_TRUE(Eval(trajectory, 0.0).qd.isZero(0.0));
    ASSERT_TRUE(Eval(trajectory, trajectory.duration()).qd.isZero(0.0));
    ASSERT_TRUE(trajectory.knot_velocities().back().isZero(0.0));

    // Limits at 1 kHz.
    const double dt = 1e-3;
    Eigen::VectorXd sampled_peak_velocity = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd sampled_lower = trajectory.knot_positions()[0];
    Eigen::VectorXd sampled_upper = sampled_lower;
    for (std::int64_t j = 0;; ++j) {
      const double t = std::min(static_cast<double>(j) * dt, trajectory.duration());
      const Evaluation e = Eval(trajectory, t);
      ASSERT_TRUE(WithinLimit(e.qd, v_max, "velocity", t));
      ASSERT_TRUE(WithinLimit(e.qdd, a_max, "acceleration", t));
      sampled_peak_velocity = sampled_peak_velocity.cwiseMax(e.qd.cwiseAbs());
      sampled_lower = sampled_lower.cwiseMin(e.q);
      sampled_upper = sampled_upper.cwiseMax(e.q);
      ++samples;
      if (t == trajectory.duration()) break;
    }

    // Limits at the analytic extrema of every segment: both ends (acceleration is linear, so
    // these are its extremes; the left end through the reference formula) and the velocity's
    // vertex (where the acceleration crosses zero).
    Eigen::VectorXd peak_acceleration = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd peak_velocity = Eigen::VectorXd::Zero(n);
    for (int k = 0; k + 1 < num_knots; ++k) {
      const Sample start = Reference(trajectory, k, 0.0);
      const Sample end = Reference(trajectory, k, 1.0);
      ASSERT_TRUE(WithinLimit(start.qdd, a_max, "acceleration (segment start)", times[k]));
      ASSERT_TRUE(WithinLimit(end.qdd, a_max, "acceleration (segment end)", times[k + 1]));
      peak_acceleration =
          peak_acceleration.cwiseMax(start.qdd.cwiseAbs()).cwiseMax(end.qdd.cwiseAbs());
      peak_velocity = peak_velocity.cwiseMax(start.qd.cwiseAbs()).cwiseMax(end.qd.cwiseAbs());
      for (int i = 0; i < n; ++i) {
        if (start.qdd[i] * end.qdd[i] >= 0.0) continue;
        const double s = start.qdd[i] / (start.qdd[i] - end.qdd[i]);
        const double t = times[k] + s * (times[k + 1] - times[k]);
        const Evaluation e = Eval(trajectory, t);
        ASSERT_TRUE(WithinLimit(e.qd, v_max, "velocity (vertex)", t));
        const Sample vertex = Reference(trajectory, k, s);
        ASSERT_LE(std::abs(vertex.qd[i]), v_max[i])
            << "vertex of segment " << k << " variable " << i;
        peak_velocity[i] = std::max(peak_velocity[i], std::abs(vertex.qd[i]));
      }
    }
    // The library's own analytic peaks agree with these.
    ASSERT_TRUE(MatricesNear(trajectory.PeakVelocity(), peak_velocity,
                             1e-12 * (1.0 + peak_velocity.maxCoeff())));
    ASSERT_TRUE(MatricesNear(trajectory.PeakAcceleration(), peak_acceleration,
                             1e-12 * (1.0 + peak_acceleration.maxCoeff())));
    // Samples never beat the analytic peak; the peak is at most half a sample step of
    // acceleration above the best sample.
    for (int i = 0; i < n; ++i) {
      ASSERT_LE(sampled_peak_velocity[i], peak_velocity[i] * (1 + 1e-12) + 1e-300);
      ASSERT_LE(peak_velocity[i], sampled_peak_velocity[i] + peak_acceleration[i] * dt / 2 + 1e-12);
      if (std::isfinite(v_max[i])) {
        worst_velocity_use = std::max(worst_velocity_use, peak_velocity[i] / v_max[i]);
      }
      if (std::isfinite(a_max[i])) {
        worst_acceleration_use = std::max(worst_acceleration_use, peak_acceleration[i] / a_max[i]);
      }
    }
    // Exact position bounds contain every sample and are at most ½·a·(dt/2)² beyond them (at an
    // interior extremum q̇ = 0).
    Eigen::VectorXd lower(n), upper(n);
    trajectory.PositionBounds(lower, upper);
    for (int i = 0; i < n; ++i) {
      const double slack =
          0.5 * peak_acceleration[i] * dt * dt / 4 + 1e-12 * (1 + std::abs(upper[i]));
      ASSERT_LE(lower[i], sampled_lower[i] + 1e-12 * (1 + std::abs(lower[i]))) << "variable " << i;
      ASSERT_GE(upper[i], sampled_upper[i] - 1e-12 * (1 + std::abs(upper[i]))) << "variable " << i;
      ASSERT_GE(lower[i], sampled_lower[i] - slack) << "variable " << i;
      ASSERT_LE(upper[i], sampled_upper[i] + slack) << "variable " << i;
    }

    // Continuity at interior knots: velocity exactly (Hermite), acceleration up to the rounding
    // of the tridiagonal solve (relative to the accelerations involved).
    for (int k = 1; k + 1 < num_knots; ++k) {
      const Sample left = Reference(trajectory, k - 1, 1.0);
      const Sample right = Reference(trajectory, k, 0.0);
      const Evaluation at = Eval(trajectory, times[k]);
      ASSERT_TRUE(MatricesNear(left.qd, trajectory.knot_velocities()[k],
                               1e-12 * (1 + left.qd.cwiseAbs().maxCoeff())));
      ASSERT_TRUE(MatricesNear(at.qd, trajectory.knot_velocities()[k], 0.0));
      const double scale = left.qdd.cwiseAbs().maxCoeff() + right.qdd.cwiseAbs().maxCoeff() +
                           trajectory.knot_velocities()[k].cwiseAbs().maxCoeff() /
                               std::min(times[k] - times[k - 1], times[k + 1] - times[k]);
      ASSERT_TRUE(MatricesNear(left.qdd, right.qdd, 1e-9 * scale + 1e-300)) << "knot " << k;
    }
  }
  std::cout << "[ stats    ] " << samples << " samples at 1 kHz; peak use of the limits: velocity "
            << worst_velocity_use << ", acceleration " << worst_acceleration_use << "\n";
  EXPECT_GT(worst_velocity_use, 0.999);  // the limits are used, not only respected
  EXPECT_GT(worst_acceleration_use, 0.999);
}

TEST(Trajectory, EvaluateMatchesTheHermiteFormulaAndFiniteDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Steps of 2⁻¹⁶ s keep t ± δ exact, so the only errors are truncation and rounding of q.
  const double delta = std::ldexp(1.0, -16);
  int checked = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const RandomProblem p = MakeRandomProblem(rng, trial);
    const Trajectory trajectory = TimeParameterize(p.waypoints, p.limits, p.options);
    const std::vector<double>& times = trajectory.knot_times();
    for (int k = 0; k + 1 < trajectory.num_knots(); ++k) {
      const double h = times[k + 1] - times[k];
      const double s = unit(rng);
      const double t = times[k] + s * h;
      // Evaluate equals the reference formula.
      const Sample r = Reference(trajectory, k, (t - times[k]) / h);
      const Evaluation e = Eval(trajectory, t);
      const double q_scale = 1 + r.q.cwiseAbs().maxCoeff();
      ASSERT_TRUE(MatricesNear(e.q, r.q, 1e-13 * q_scale)) << "trial " << trial;
      ASSERT_TRUE(MatricesNear(e.qd, r.qd, 1e-9 * (1 + r.qd.cwiseAbs().maxCoeff())));
      ASSERT_TRUE(MatricesNear(e.qdd, r.qdd, 1e-9 * (1 + r.qdd.cwiseAbs().maxCoeff())));
      // Central differences strictly inside the segment.
      if (h < 8 * delta) continue;
      double t_mid = std::round(t / delta) * delta;
      t_mid = std::clamp(t_mid, times[k] + 2 * delta, times[k + 1] - 2 * delta);
      const Evaluation plus = Eval(trajectory, t_mid + delta);
      const Evaluation minus = Eval(trajectory, t_mid - delta);
      const Evaluation mid = Eval(trajectory, t_mid);
      const Sample jerk = Reference(trajectory, k, 0.5);
      for (int i = 0; i < trajectory.num_variables(); ++i) {
        // q is cubic: the central difference of q is off by δ²/6·|jerk| plus q's rounding over
        // 2δ; q̇ is quadratic: its central difference is exact up to rounding. Rounding of one
        // evaluation: of the Hermite sums, and of s = (t − t_k)/h (relative ε·(t + t_k)/h, i.e.
        // an error ε·(t + t_k) in time, times the next derivative).
        const double time_rounding = 2 * kEps * (t_mid + times[k] + delta);
        const double q_rounding =
            4 * kEps *
                (std::abs(trajectory.knot_positions()[k][i]) +
                 std::abs(trajectory.knot_positions()[k + 1][i]) +
                 h * std::abs(trajectory.knot_velocities()[k][i]) +
                 h * std::abs(trajectory.knot_velocities()[k + 1][i])) +
            time_rounding * std::max(std::abs(plus.qd[i]), std::abs(minus.qd[i]));
        const double qd_rounding =
            4 * kEps *
                (1.5 *
                     std::abs(trajectory.knot_positions()[k + 1][i] -
                              trajectory.knot_positions()[k][i]) /
                     h +
                 std::abs(trajectory.knot_velocities()[k][i]) +
                 std::abs(trajectory.knot_velocities()[k + 1][i])) +
            time_rounding * std::max(std::abs(plus.qdd[i]), std::abs(minus.qdd[i]));
        const double qd_fd = (plus.q[i] - minus.q[i]) / (2 * delta);
        const double qdd_fd = (plus.qd[i] - minus.qd[i]) / (2 * delta);
        const double qd_tolerance =
            delta * delta / 6 * std::abs(jerk.jerk[i]) + q_rounding / delta + 1e-300;
        const double qdd_tolerance = qd_rounding / delta + 1e-300;
        ASSERT_NEAR(mid.qd[i], qd_fd, qd_tolerance) << "trial " << trial << " segment " << k;
        ASSERT_NEAR(mid.qdd[i], qdd_fd, qdd_tolerance) << "trial " << trial << " segment " << k;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

// Minimum time of a rest-to-rest move of `distance` under |v| ≤ v_max, |a| ≤ a_max (bang-bang,
// with a cruise phase when the distance allows).
double BangBangTime(double distance, double v_max, double a_max) {
  if (distance >= v_max * v_max / a_max) return distance / v_max + v_max / a_max;
  return 2 * std::sqrt(distance / a_max);
}

TEST(TimeParameterize, StraightMoveTakesAtMostOneAndAHalfTimesTheBangBangMinimum) {
  // A single rest-to-rest cubic peaks at 1.5·Δ/h in velocity and 6·Δ/h² in acceleration, so its
  // minimum time is max(1.5·Δ/v, sqrt(6·Δ/a)): sqrt(6)/2 ≈ 1.22 of bang-bang for short moves,
  // 1.09 where the two bounds meet (Δ = 8v²/3a), approaching 1.5 for long cruising moves.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double lowest = kInf, highest = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = 1 + trial % 11;
    TimingLimits limits;
    limits.max_velocity = (Eigen::VectorXd::Random(n).array() + 1.5).matrix();
    limits.max_acceleration = (Eigen::VectorXd::Random(n).array() * 1.9 + 2.0).matrix();
    const Eigen::VectorXd start = Eigen::VectorXd::Random(n);
    const double scale = std::exp(std::log(1e-3) + unit(rng) * std::log(1e5));
    const Eigen::VectorXd goal = start + scale * Eigen::VectorXd::Random(n);
    const Trajectory trajectory = TimeParameterize({start, goal}, limits);
    double minimum = 0.0;
    for (int i = 0; i < n; ++i) {
      minimum = std::max(minimum, BangBangTime(std::abs(goal[i] - start[i]), limits.max_velocity[i],
                                               limits.max_acceleration[i]));
    }
    const double ratio = trajectory.duration() / minimum;
    lowest = std::min(lowest, ratio);
    highest = std::max(highest, ratio);
    ASSERT_GE(ratio, 1.0 - 1e-12) << "trial " << trial;
    ASSERT_LE(ratio, 1.5 + 1e-6) << "trial " << trial << ": " << trajectory.duration()
                                 << " s vs bang-bang " << minimum << " s";
  }
  std::cout << "[ stats    ] duration / bang-bang minimum in [" << lowest << ", " << highest
            << "]\n";
  EXPECT_LT(highest, 1.6);
  EXPECT_GT(highest, 1.45);  // long moves do reach the cruise penalty
  EXPECT_LT(lowest, 1.1);    // moves where both bounds meet
}

TEST(TimeParameterize, ResampledStraightLineIsNearTheBangBangMinimum) {
  // A straight move cut into many waypoints: the spline should cruise through them, not stop.
  const int n = 3;
  TimingLimits limits{Eigen::Vector3d(0.5, 1.0, 2.0), Eigen::Vector3d(1.0, 1.0, 1.0), {}};
  const Eigen::Vector3d start(0, 0, 0), goal(2.0, -1.0, 0.5);
  std::vector<Eigen::VectorXd> waypoints;
  const int num_waypoints = 30;
  for (int w = 0; w < num_waypoints; ++w) {
    waypoints.push_back(start + (goal - start) * w / (num_waypoints - 1.0));
  }
  const Trajectory trajectory = TimeParameterize(waypoints, limits);
  double minimum = 0.0;
  for (int i = 0; i < n; ++i) {
    minimum = std::max(minimum, BangBangTime(std::abs(goal[i] - start[i]), limits.max_velocity[i],
                                             limits.max_acceleration[i]));
  }
  const double ratio = trajectory.duration() / minimum;
  std::cout << "[ stats    ] 30-waypoint straight line: " << trajectory.duration()
            << " s, bang-bang " << minimum << " s, ratio " << ratio << "\n";
  EXPECT_LT(ratio, 1.6);
}

TEST(TimeParameterize, TinyAndHugeStepsInOnePath) {
  // Steps from 1e-9 to 1e4 (durations up to hours): checked at the analytic extrema only.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 6;
    TimingLimits limits{Eigen::VectorXd::Constant(n, 0.5), Eigen::VectorXd::Constant(n, 1.0), {}};
    std::vector<Eigen::VectorXd> waypoints = {Eigen::VectorXd::Zero(n)};
    for (int w = 0; w < 20; ++w) {
      const double step = std::pow(10.0, -9.0 + 13.0 * (u(rng) + 1.0) / 2.0);
      waypoints.push_back(waypoints.back() + step * Eigen::VectorXd::Random(n));
    }
    const Trajectory trajectory = TimeParameterize(waypoints, limits);
    ASSERT_EQ(trajectory.num_knots(), 21);
    for (int k = 0; k < trajectory.num_knots(); ++k) {
      const Evaluation e = Eval(trajectory, trajectory.knot_times()[k]);
      ASSERT_TRUE(
          MatricesNear(e.q, waypoints[k], 1e-12 * (1 + waypoints[k].cwiseAbs().maxCoeff())));
    }
    for (int k = 0; k + 1 < trajectory.num_knots(); ++k) {
      const Sample start = Reference(trajectory, k, 0.0);
      const Sample end = Reference(trajectory, k, 1.0);
      ASSERT_TRUE(WithinLimit(start.qdd, limits.max_acceleration, "acceleration", k));
      ASSERT_TRUE(WithinLimit(end.qdd, limits.max_acceleration, "acceleration", k + 1));
      for (int i = 0; i < n; ++i) {
        if (start.qdd[i] * end.qdd[i] >= 0.0) continue;
        const Sample vertex = Reference(trajectory, k, start.qdd[i] / (start.qdd[i] - end.qdd[i]));
        ASSERT_LE(std::abs(vertex.qd[i]), limits.max_velocity[i]) << "segment " << k;
      }
    }
    ASSERT_TRUE(WithinLimit(trajectory.PeakVelocity(), limits.max_velocity, "velocity", 0));
    ASSERT_TRUE(WithinLimit(trajectory.PeakAcceleration(), limits.max_acceleration, "accel", 0));
  }
}

TEST(TimeParameterize, SingleOrRepeatedWaypointIsAtRest) {
  TimingLimits limits{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 1.0), {"a", "b"}};
  const Eigen::Vector2d q(0.3, -0.2);
  for (const std::vector<Eigen::VectorXd>& path :
       {std::vector<Eigen::VectorXd>{q}, std::vector<Eigen::VectorXd>{q, q, q}}) {
    const Trajectory trajectory = TimeParameterize(path, limits);
    EXPECT_EQ(trajectory.num_knots(), 1);
    EXPECT_EQ(trajectory.duration(), 0.0);
    EXPECT_EQ(trajectory.variable_names(), limits.variable_names);
    for (double t : {-1.0, 0.0, 1.0}) {
      const Evaluation e = Eval(trajectory, t);
      EXPECT_TRUE(MatricesNear(e.q, q, 0.0));
      EXPECT_TRUE(e.qd.isZero(0.0));
      EXPECT_TRUE(e.qdd.isZero(0.0));
    }
  }
}

TEST(TimeParameterize, RepeatsAreMergedAndUnlimitedVariablesTakeTheMinimumDuration) {
  TimingLimits limits{Eigen::Vector2d(kInf, 1.0), Eigen::Vector2d(kInf, 1.0), {}};
  const Eigen::Vector2d a(0, 0), b(1, 0), c(1, 0.5);
  const Trajectory trajectory = TimeParameterize({a, a, b, b, b, c, c}, limits);
  ASSERT_EQ(trajectory.num_knots(), 3);
  EXPECT_TRUE(MatricesNear(trajectory.knot_positions()[1], b, 0.0));
  // Only the unlimited variable moves from a to b.
  TimeParameterizationOptions options;
  options.min_segment_duration = 0.01;
  const Trajectory fast = TimeParameterize({a, b}, limits, options);
  EXPECT_NEAR(fast.duration(), 0.01, 1e-15);
}

TEST(TimeParameterize, ScaleFactorsSlowTheTrajectoryExactly) {
  TimingLimits limits{Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d(2.0, 1.0), {}};
  std::vector<Eigen::VectorXd> path = {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.3, 0.1),
                                       Eigen::Vector2d(0.5, -0.2), Eigen::Vector2d(1.0, 0.0)};
  TimeParameterizationOptions scaled;
  scaled.velocity_scale = 0.5;
  scaled.acceleration_scale = 0.25;
  const Trajectory full = TimeParameterize(path, limits);
  const Trajectory slow = TimeParameterize(path, limits, scaled);
  // Halving v and quartering a is a uniform slow-down by 2: same iterates, durations ×2.
  EXPECT_NEAR(slow.duration(), 2 * full.duration(), 1e-9 * full.duration());
  EXPECT_TRUE(WithinLimit(slow.PeakVelocity(), 0.5 * limits.max_velocity, "velocity", 0));
  EXPECT_TRUE(WithinLimit(slow.PeakAcceleration(), 0.25 * limits.max_acceleration, "accel", 0));
}

TEST(TimeParameterize, BadInputThrowsWithAMessage) {
  TimingLimits limits{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 1.0), {"base_x", "arm_1"}};
  const Eigen::Vector2d q(0, 0);
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no exception)";
  };
  EXPECT_THAT(message([&] { TimeParameterize({}, limits); }), HasSubstr("no waypoints"));
  EXPECT_THAT(message([&] {
                TimeParameterize({q, Eigen::Vector3d(0, 0, 0)}, limits);
              }),
              HasSubstr("waypoint 1 has 3 entries, expected 2"));
  EXPECT_THAT(message([&] {
                TimeParameterize({q, Eigen::Vector2d(0, NAN)}, limits);
              }),
              HasSubstr("waypoint 1, variable 1 (arm_1) is not finite"));
  EXPECT_THAT(message([&] { TimeParameterize({Eigen::Vector2d(kInf, 0)}, limits); }),
              HasSubstr("waypoint 0, variable 0 (base_x) is not finite"));
  TimingLimits bad = limits;
  bad.max_velocity[1] = 0.0;
  EXPECT_THAT(message([&] { TimeParameterize({q}, bad); }),
              HasSubstr("max_velocity of variable 1 (arm_1) must be > 0"));
  bad = limits;
  bad.max_acceleration[0] = NAN;
  EXPECT_THAT(message([&] { TimeParameterize({q}, bad); }),
              HasSubstr("max_acceleration of variable 0 (base_x) must be > 0"));
  bad = limits;
  bad.max_acceleration = Eigen::Vector3d(1, 1, 1);
  EXPECT_THAT(message([&] { TimeParameterize({q}, bad); }),
              HasSubstr("2 max_velocity and 3 max_acceleration entries"));
  bad = limits;
  bad.variable_names = {"x"};
  EXPECT_THAT(message([&] { TimeParameterize({q}, bad); }), HasSubstr("1 variable names for 2"));
  bad = limits;
  bad.max_velocity[0] = 1e-300;
  EXPECT_THAT(message([&] {
                TimeParameterize({q, q, Eigen::Vector2d(1e10, 0)}, bad);
              }),
              HasSubstr("segment 0 (waypoints 1 to 2) would not end in finite time"));
  TimeParameterizationOptions options;
  options.velocity_scale = 1.5;
  EXPECT_THAT(message([&] { TimeParameterize({q}, limits, options); }),
              HasSubstr("options.velocity_scale must be in (0, 1], got 1.5"));
  options = {};
  options.acceleration_scale = 0.0;
  EXPECT_THAT(message([&] { TimeParameterize({q}, limits, options); }),
              HasSubstr("options.acceleration_scale must be in (0, 1]"));
  options = {};
  options.min_segment_duration = 0.0;
  EXPECT_THAT(message([&] { TimeParameterize({q}, limits, options); }),
              HasSubstr("options.min_segment_duration must be finite and > 0"));
  options = {};
  options.max_iterations = -1;
  EXPECT_THAT(message([&] { TimeParameterize({q}, limits, options); }),
              HasSubstr("options.max_iterations must be ≥ 0"));
}

TEST(Trajectory, ConstructorValidatesTheKnots) {
  const Eigen::VectorXd z = Eigen::Vector2d::Zero();
  const Eigen::VectorXd one = Eigen::Vector2d::Ones();
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no exception)";
  };
  EXPECT_THAT(message([&] { Trajectory({}, {}, {}); }), HasSubstr("no knots"));
  EXPECT_THAT(message([&] {
                Trajectory({0.0, 1.0}, {z, one}, {z});
              }),
              HasSubstr("2 times but 2 positions and 1 velocities"));
  EXPECT_THAT(message([&] {
                Trajectory({0.5, 1.0}, {z, one}, {z, z});
              }),
              HasSubstr("times[0] must be 0, got 0.5"));
  EXPECT_THAT(message([&] {
                Trajectory({0.0, 1.0, 1.0}, {z, one, z}, {z, z, z});
              }),
              HasSubstr("strictly increasing: times[2] = 1 after times[1] = 1"));
  EXPECT_THAT(message([&] {
                Trajectory({0.0, kInf}, {z, one}, {z, z});
              }),
              HasSubstr("times[1] = inf"));
  EXPECT_THAT(message([&] {
                Trajectory({0.0, 1.0}, {z, Eigen::Vector3d::Zero()}, {z, z});
              }),
              HasSubstr("positions[1] has 3 entries, expected 2"));
  EXPECT_THAT(message([&] {
                Trajectory({0.0, 1.0}, {z, one}, {z, Eigen::Vector2d(0, NAN)});
              }),
              HasSubstr("velocities[1], variable 1 is not finite (nan)"));
  EXPECT_THAT(message([&] {
                Trajectory({0.0, 1.0}, {z, one}, {z, z}, {"a"});
              }),
              HasSubstr("1 variable names for 2 variables"));
  EXPECT_THAT(message([&] { Trajectory({0.0}, {z}, {one}); }),
              HasSubstr("single-knot (zero-duration) trajectory must have zero velocity"));
  EXPECT_THAT(message([&] { Trajectory({0.0}, {Eigen::VectorXd()}, {Eigen::VectorXd()}); }),
              HasSubstr("no variables"));
}

TEST(Trajectory, HandBuiltSegmentAndClamping) {
  // One segment from 0 to 1 in 2 s, at rest at both ends: q = 3s² − 2s³ with s = t/2.
  const Trajectory trajectory({0.0, 2.0}, {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1)},
                              {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)}, {"x"});
  const Evaluation mid = Eval(trajectory, 1.0);
  EXPECT_DOUBLE_EQ(mid.q[0], 0.5);
  EXPECT_DOUBLE_EQ(mid.qd[0], 0.75);  // 6s(1 − s)/h = 1.5/2
  EXPECT_DOUBLE_EQ(mid.qdd[0], 0.0);
  EXPECT_DOUBLE_EQ(Eval(trajectory, 0.0).qdd[0], 1.5);   // 6/h²
  EXPECT_DOUBLE_EQ(Eval(trajectory, 2.0).qdd[0], -1.5);  // the end value of the last segment
  const Evaluation before = Eval(trajectory, -3.0);
  const Evaluation after = Eval(trajectory, 7.0);
  EXPECT_EQ(before.q[0], 0.0);
  EXPECT_EQ(after.q[0], 1.0);
  EXPECT_EQ(before.qd[0], 0.0);
  EXPECT_EQ(after.qd[0], 0.0);
  EXPECT_EQ(before.qdd[0], 0.0);
  EXPECT_EQ(after.qdd[0], 0.0);
  EXPECT_DOUBLE_EQ(trajectory.PeakVelocity()[0], 0.75);
  EXPECT_DOUBLE_EQ(trajectory.PeakAcceleration()[0], 1.5);
  EXPECT_EQ(trajectory.variable_names(), std::vector<std::string>{"x"});
}

TEST(Trajectory, EvaluateDoesNotAllocate) {
  std::mt19937 rng(9);
  const RandomProblem p = MakeRandomProblem(rng, 10);  // 11 variables
  const Trajectory trajectory = TimeParameterize(p.waypoints, p.limits);
  const int n = trajectory.num_variables();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), qd = q, qdd = q;
  Eigen::MatrixXd block(n, 3);
  double checksum = 0.0;
  // The counter itself sees operator new and (where counted) Eigen's malloc.
  {
    test::AllocationCounter counter;
    std::vector<double>* volatile heap = new std::vector<double>(static_cast<std::size_t>(n));
    delete heap;
    EXPECT_GE(counter.count(), 2);
  }
  if (test::CountsMalloc()) {
    test::AllocationCounter counter;
    const Eigen::VectorXd temporary = q + qd;
    checksum += temporary.sum();
    EXPECT_GE(counter.count(), 1);
  }
  test::AllocationCounter counter;
  for (int j = -10; j < 20000; ++j) {
    const double t = j * 1e-3 * trajectory.duration() / 10000.0;
    trajectory.Evaluate(t, q, qd, qdd);
    trajectory.Evaluate(t, block.col(0), block.col(1), block.col(2));  // Ref to matrix columns
    checksum += q.sum() + qd.sum() + qdd.sum() + block.sum();
  }
  EXPECT_EQ(counter.count(), 0) << "Evaluate allocated (malloc counted: " << test::CountsMalloc()
                                << ")";
  EXPECT_TRUE(std::isfinite(checksum));
}

// A chain with the six virtual base joints and an arm, as Vkc::Build makes it.
Model BaseAndArm() {
  Model model("vkc");
  int parent = model.AddLink(Link{.name = "world"});
  auto add = [&](const std::string& name, JointType type, double velocity) {
    const int child = model.AddLink(Link{.name = name + "_link"});
    Joint joint;
    joint.name = name;
    joint.type = type;
    joint.parent_link = parent;
    joint.child_link = child;
    joint.limits = {-1.0, 1.0, velocity, 0.0};
    model.AddJoint(joint);
    parent = child;
  };
  for (int i = 0; i < 6; ++i) {
    add(kVirtualBaseJointNames[i], i < 3 ? JointType::kPrismatic : JointType::kRevolute, 0.0);
  }
  add("arm_1", JointType::kRevolute, 2.5);
  add("arm_2", JointType::kContinuous, 0.0);
  add("gripper", JointType::kPrismatic, 0.02);
  add("drawer_slider", JointType::kPrismatic, 0.0);
  model.Finalize();
  return model;
}

TEST(MakeTimingLimits, VehicleLimitsForTheBaseUrdfOrDefaultsForJoints) {
  const Model model = BaseAndArm();
  VehicleLimits vehicle;
  vehicle.max_speed_m_s = 0.4;
  vehicle.max_angular_speed = 0.8;
  const TimingLimits limits = MakeTimingLimits(model, vehicle);
  ASSERT_EQ(limits.max_velocity.size(), 10);
  Eigen::VectorXd v(10), a(10);
  v << 0.4, 0.4, 0.4, 0.8, 0.8, 0.8, 2.5, kDefaultRevoluteVelocity, 0.02, kDefaultPrismaticVelocity;
  a << 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, kDefaultRevoluteAcceleration, kDefaultRevoluteAcceleration,
      kDefaultPrismaticAcceleration, kDefaultPrismaticAcceleration;
  EXPECT_TRUE(MatricesNear(limits.max_velocity, v, 0.0));
  EXPECT_TRUE(MatricesNear(limits.max_acceleration, a, 0.0));
  EXPECT_EQ(limits.variable_names, model.PositionNames());
  EXPECT_EQ(limits.variable_names[5], "base_yaw");
  // Defaults of VehicleLimits.
  const TimingLimits defaults = MakeTimingLimits(model);
  EXPECT_EQ(defaults.max_velocity[0], 0.5);
  EXPECT_EQ(defaults.max_acceleration[0], 1.0);
  EXPECT_EQ(defaults.max_velocity[3], 1.0);
  EXPECT_EQ(defaults.max_acceleration[3], 2.0);
  // The limits drive a valid parameterisation.
  const Trajectory trajectory =
      TimeParameterize({Eigen::VectorXd::Zero(10), Eigen::VectorXd::Constant(10, 0.01)}, limits);
  EXPECT_EQ(trajectory.variable_names(), model.PositionNames());
}

TEST(MakeTimingLimits, BundledRobotChain) {
  UrdfImportOptions import_options;
  import_options.load_meshes = false;
  const UrdfImport robot = LoadUrdfFile(test::SourceDir() + "/models/uam.urdf", import_options);
  const ChainRobot chain{robot.model, robot.robot.end_effector, robot.robot.gripper_joint,
                         robot.robot.arm_joints};
  const Vkc vkc = Vkc::Build(chain, robot.model->HomePositions(), {});
  const TimingLimits limits = MakeTimingLimits(vkc.model());
  const std::vector<std::string> names = {"base_x",   "base_y", "base_z", "base_roll", "base_pitch",
                                          "base_yaw", "arm_1",  "arm_2",  "arm_3",     "gripper"};
  ASSERT_EQ(limits.variable_names, names);
  Eigen::VectorXd v(10);
  v << 0.5, 0.5, 0.5, 1.0, 1.0, 1.0, 10.9, 10.9, 10.9, 0.05;  // URDF velocity for the arm
  EXPECT_TRUE(MatricesNear(limits.max_velocity, v, 0.0));
  EXPECT_EQ(limits.max_acceleration[6], kDefaultRevoluteAcceleration);
  EXPECT_EQ(limits.max_acceleration[9], kDefaultPrismaticAcceleration);
  // A short step of the whole chain.
  Eigen::VectorXd goal = Eigen::VectorXd::Zero(10);
  goal << 1.0, -0.5, 0.3, 0.1, -0.1, 0.5, 0.4, -0.6, 0.2, 0.01;
  const Trajectory trajectory =
      TimeParameterize({Eigen::VectorXd::Zero(10), 0.5 * goal, goal}, limits);
  EXPECT_EQ(trajectory.variable_names(), names);
  EXPECT_TRUE(WithinLimit(trajectory.PeakVelocity(), limits.max_velocity, "velocity", 0));
  EXPECT_TRUE(
      WithinLimit(trajectory.PeakAcceleration(), limits.max_acceleration, "acceleration", 0));
}

TEST(MakeTimingLimits, BadInputThrows) {
  Model unfinished("open");
  unfinished.AddLink(Link{.name = "a"});
  try {
    MakeTimingLimits(unfinished);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("the model 'open' is not finalized"));
  }
  VehicleLimits vehicle;
  vehicle.max_angular_acceleration = -1.0;
  try {
    MakeTimingLimits(BaseAndArm(), vehicle);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("vehicle.max_angular_acceleration must be > 0"));
  }
}

}  // namespace
}  // namespace uamp::planner
