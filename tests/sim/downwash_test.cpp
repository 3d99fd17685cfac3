// The wake model (uamp/sim/downwash.h) by its properties: momentum theory at the contracted wake
// and momentum flux conserved downstream, no effect outside the wake or at zero thrust, monotone
// in overlap and in the upstream thrust, the lens area against a Monte-Carlo estimate, the climb
// formula for a generator fully inside a wake, and bad parameters rejected with a message.

#include "uamp/sim/downwash.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>

namespace uamp::sim {
namespace {

const DownwashModel kModel;

// A generator at the origin blowing straight down (thrust up), 5 N.
WakeSource Hovering(double thrust = 5.0) {
  WakeSource source;
  source.thrust = thrust;
  return source;
}

TEST(Downwash, ContractedWakeMovesAtTwiceTheInducedVelocityAndConservesMomentumFlux) {
  const WakeSource source = Hovering(5.0);
  const double v_h = kModel.HoverInducedVelocity(5.0);
  const DownwashParameters& p = kModel.parameters();
  EXPECT_NEAR(v_h, std::sqrt(5.0 / (2 * p.air_density * M_PI * p.disc_radius * p.disc_radius)),
              1e-12);
  const double s_small = 1e-9;
  const Eigen::Vector3d at_disc = kModel.WakeVelocity(source, Eigen::Vector3d(0, 0, -s_small));
  EXPECT_NEAR(at_disc.z(), -2.0 * v_h, 1e-6 * v_h) << "ideal far wake of momentum theory";
  EXPECT_NEAR(at_disc.head<2>().norm(), 0.0, 1e-15);
  for (const double s : {0.05, 0.2, 0.5, 1.0, 3.0}) {
    const double speed = kModel.WakeVelocity(source, Eigen::Vector3d(0, 0, -s)).norm();
    const double radius = kModel.WakeRadius(s);
    const double flux = p.air_density * M_PI * radius * radius * speed * speed;
    EXPECT_NEAR(flux, 5.0, 1e-9) << "momentum flux at s = " << s << " m";
  }
}

TEST(Downwash, NoEffectUpstreamBesideTheWakeOrAtZeroThrust) {
  const WakeSource source = Hovering(5.0);
  EXPECT_EQ(kModel.WakeVelocity(source, Eigen::Vector3d(0, 0, 0.3)), Eigen::Vector3d::Zero());
  EXPECT_EQ(kModel.Overlap(source, Eigen::Vector3d(0, 0, 0.3), 0.08), 0.0);
  const double s = 0.5;
  const double radius = kModel.WakeRadius(s);
  EXPECT_EQ(kModel.WakeVelocity(source, Eigen::Vector3d(radius * 1.0001, 0, -s)),
            Eigen::Vector3d::Zero());
  EXPECT_GT(kModel.WakeVelocity(source, Eigen::Vector3d(radius * 0.999, 0, -s)).norm(), 0.0);
  // A receiver whose disc is entirely beside the wake keeps its thrust.
  std::array<WakeSource, 2> pair = {source, Hovering(5.0)};
  pair[1].p_W = Eigen::Vector3d(radius + 0.08 + 1e-6, 0, -s);
  EXPECT_EQ(kModel.ThrustFactor(pair, 1), 1.0);
  // Zero thrust upstream: no wake at all.
  pair[0].thrust = 0.0;
  pair[1].p_W = Eigen::Vector3d(0, 0, -s);
  EXPECT_EQ(kModel.WakeVelocity(pair[0], pair[1].p_W), Eigen::Vector3d::Zero());
  EXPECT_EQ(kModel.ThrustFactor(pair, 1), 1.0);
  EXPECT_EQ(kModel.BodyForce(pair, pair[1].p_W, 0.01, 2), Eigen::Vector3d::Zero());
  // A generator never sits in its own wake.
  EXPECT_EQ(kModel.ThrustFactor(std::span<const WakeSource>(pair.data(), 1), 0), 1.0);
}

TEST(Downwash, ThrustFallsMonotonicallyWithOverlapAndWithTheUpstreamThrust) {
  std::array<WakeSource, 2> pair = {Hovering(5.0), Hovering(5.0)};
  const double s = 0.4;
  double previous = -1.0;
  for (double x = 0.0; x <= 0.4; x += 0.005) {  // sliding the receiver out of the wake
    pair[1].p_W = Eigen::Vector3d(x, 0, -s);
    const double factor = kModel.ThrustFactor(pair, 1);
    EXPECT_GE(factor, previous - 1e-15) << "at x = " << x << " m";
    EXPECT_GE(factor, 0.0);
    EXPECT_LE(factor, 1.0);
    previous = factor;
  }
  EXPECT_EQ(previous, 1.0);
  pair[1].p_W = Eigen::Vector3d(0.03, 0, -s);
  previous = 2.0;
  for (double thrust = 0.0; thrust <= 12.0; thrust += 0.5) {
    pair[0].thrust = thrust;
    const double factor = kModel.ThrustFactor(pair, 1);
    EXPECT_LE(factor, previous + 1e-15) << "upstream thrust " << thrust << " N";
    previous = factor;
  }
  EXPECT_LT(previous, 0.9) << "a 12 N wake 0.4 m upstream must cost thrust";
  // Farther downstream (same axis, the receiver's disc inside the wake: from ~0.17 m on) the
  // wake is slower: less loss.
  pair[0].thrust = 5.0;
  previous = -1.0;
  for (double depth = 0.2; depth <= 3.0; depth += 0.1) {
    pair[1].p_W = Eigen::Vector3d(0, 0, -depth);
    const double factor = kModel.ThrustFactor(pair, 1);
    EXPECT_GE(factor, previous - 1e-15) << "at " << depth << " m downstream";
    previous = factor;
  }
}

TEST(Downwash, FullyImmersedGeneratorFollowsMomentumTheoryInClimb) {
  std::array<WakeSource, 2> pair = {Hovering(6.0), Hovering(4.0)};
  const double s = 1.0;  // wake radius 0.057 + 0.14 m: the receiver's 0.08 m disc is inside
  pair[1].p_W = Eigen::Vector3d(0.0, 0.0, -s);
  ASSERT_EQ(kModel.Overlap(pair[0], pair[1].p_W, 0.08), 1.0);
  const double V = kModel.WakeVelocity(pair[0], pair[1].p_W).norm();
  const double expected = 1.0 - V / (2.0 * kModel.HoverInducedVelocity(4.0));
  EXPECT_NEAR(kModel.ThrustFactor(pair, 1), expected, 1e-12);
  // Tilted by 60°: only the axial component of the inflow counts (cos 60° = 0.5).
  pair[1].thrust_axis_W = Eigen::Vector3d(std::sin(M_PI / 3), 0, std::cos(M_PI / 3));
  EXPECT_NEAR(kModel.ThrustFactor(pair, 1),
              1.0 - 0.5 * V / (2.0 * kModel.HoverInducedVelocity(4.0)), 1e-12);
  // Flow from below (the receiver upside down) does not cost thrust in this model.
  pair[1].thrust_axis_W = -Eigen::Vector3d::UnitZ();
  EXPECT_EQ(kModel.ThrustFactor(pair, 1), 1.0);
  // A body in the wake is pushed along the flow, by ½ ρ C_d S V².
  const Eigen::Vector3d force = kModel.BodyForce(pair, pair[1].p_W, 0.01, 1);
  const DownwashParameters& p = kModel.parameters();
  EXPECT_NEAR(force.z(), -0.5 * p.air_density * p.body_drag_coefficient * 0.01 * V * V, 1e-12);
  EXPECT_NEAR(force.head<2>().norm(), 0.0, 1e-15);
}

TEST(Downwash, LensAreaMatchesMonteCarlo) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& [a, b, d] : {std::array<double, 3>{0.1, 0.08, 0.05},
                                {0.1, 0.08, 0.15},
                                {0.3, 0.08, 0.25},
                                {0.05, 0.2, 0.1},
                                {0.1, 0.1, 0.0}}) {
    int inside = 0;
    const int n = 400000;
    for (int k = 0; k < n; ++k) {
      const double x = b * u(rng), y = b * u(rng);  // square around disc b, centred at (d, 0)
      if (x * x + y * y <= b * b && (x + d) * (x + d) + y * y <= a * a) ++inside;
    }
    const double estimate = 4.0 * b * b * inside / n;
    const double sigma = 4.0 * b * b * std::sqrt(static_cast<double>(n)) / n;  // bound on 1 σ
    EXPECT_NEAR(DownwashModel::DiscIntersectionArea(a, b, d), estimate, 4.0 * sigma)
        << "a = " << a << ", b = " << b << ", d = " << d;
  }
  EXPECT_EQ(DownwashModel::DiscIntersectionArea(0.1, 0.1, 0.2), 0.0);
  EXPECT_NEAR(DownwashModel::DiscIntersectionArea(0.3, 0.1, 0.1), M_PI * 0.01, 1e-15);
}

TEST(Downwash, BadParametersAreRejectedWithTheirName) {
  DownwashParameters p;
  p.disc_radius = 0.0;
  try {
    DownwashModel model(p);
    FAIL() << "a zero disc radius was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disc_radius"), std::string::npos) << e.what();
  }
  p = DownwashParameters{};
  p.spread_half_angle = M_PI / 2;
  EXPECT_THROW(DownwashModel{p}, std::invalid_argument);
  p = DownwashParameters{};
  p.air_density = std::nan("");
  EXPECT_THROW(DownwashModel{p}, std::invalid_argument);
}

}  // namespace
}  // namespace uamp::sim
