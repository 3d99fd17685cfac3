// Disturbances and model mismatch in the physics (PhysicsOptions / the task's simulation options):
// the wind's drag and its effect on each rotor's inflow, the mismatch acting on the simulated
// vehicle and not on the controller's model, a degraded generator, and the closed loop under them.

#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.h"
#include "uamp/model/trajectory.h"
#include "uamp/sim/physics.h"
#include "uamp/sim/simulate.h"

namespace uamp::sim {
namespace {

// The sum of the four generators' thrusts [N].
double TotalThrust(const PhysicsWorld& world) {
  double total = 0.0;
  for (int i = 0; i < 4; ++i) total += world.GeneratorThrust(i);
  return total;
}

void SetAllMotors(PhysicsWorld* world, double per_motor) {
  for (int i = 0; i < 4; ++i)
    world->SetMotorThrusts(i, {per_motor, per_motor, per_motor, per_motor});
}

TEST(Mismatch, ScaledMassNeedsProportionallyMoreThrustInThePhysicsOnly) {
  const planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  PhysicsWorld nominal(task);
  PhysicsOptions options;
  options.mismatch.mass_scale = 1.2;
  PhysicsWorld heavy(task, options);
  // The controller's model (platform()) is the nominal one in both.
  EXPECT_EQ(heavy.platform().mass(), nominal.platform().mass());
  const double m = nominal.platform().mass(), g = 9.81, h = 0.001;
  // The nominal hover thrust: the heavy vehicle sinks at g (1/1.2 − 1); 1.2 times it holds it.
  for (const double thrust_factor : {1.0, 1.2}) {
    PhysicsWorld world(task, options);
    SetAllMotors(&world, thrust_factor * m * g / 16.0);
    const int steps = 200;
    for (int k = 0; k < steps; ++k) ASSERT_TRUE(world.Step()) << world.divergence();
    const double a = world.BaseVelocity().z() / (steps * h);
    const double expected = g * (thrust_factor / 1.2 - 1.0);
    EXPECT_NEAR(a, expected, 0.02 * g) << "thrust " << thrust_factor << " m g";
    EXPECT_NEAR(TotalThrust(world), thrust_factor * m * g, 1e-9);
  }
}

TEST(Mismatch, ThrustScaleAndTheDegradedGeneratorScaleTheMeasuredThrust) {
  const planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  PhysicsOptions options;
  options.mismatch.thrust_scale = 1.1;
  options.degraded_generator = planner::DegradedGenerator{2, 0.6};
  PhysicsWorld world(task, options);
  SetAllMotors(&world, 0.5);
  ASSERT_TRUE(world.Step());
  for (int i = 0; i < 4; ++i) {
    const double expected = 2.0 * 1.1 * (i == 2 ? 0.6 : 1.0);
    EXPECT_NEAR(world.GeneratorThrust(i), expected, 1e-12) << "generator " << i;
    // The motors' own (commanded, lagged) thrusts are what the controller asked for.
    EXPECT_EQ(world.MotorThrusts(i)[0], 0.5);
  }
  // A degraded generator tilts the vehicle: generator 3's side (index 2) sinks, so the vehicle
  // rolls or pitches away from level.
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(world.Step());
  const Eigen::Vector3d p_BG = world.platform().generator(2).p_BG;
  const Eigen::Vector3d p_WG = world.BasePose() * p_BG;
  const Eigen::Vector3d p_WO = world.BasePose().translation();
  // (The start is level: the gimbal centre's height over B's origin was p_BG.z.)
  EXPECT_LT(p_WG.z() - p_WO.z() - p_BG.z(), -1e-3) << "the degraded generator's side did not sink";
}

TEST(Mismatch, MotorTimeConstantScaleSlowsTheLag) {
  const planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  PhysicsOptions options;
  options.mismatch.motor_time_constant_scale = 2.0;
  PhysicsWorld world(task, options);
  world.SetMotorCommands(0, {1.0, 1.0, 1.0, 1.0});
  for (int k = 0; k < 25; ++k) ASSERT_TRUE(world.Step());
  const double expected =
      1.0 - std::exp(-world.time_s() / (2.0 * options.motor_time_constant_up_s));
  EXPECT_NEAR(world.MotorThrusts(0)[0], expected, 1e-9);
}

TEST(Mismatch, CentreOfMassOffsetPitchesTheVehicleUnderEqualThrust) {
  const planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  double rate_y[2] = {0.0, 0.0};
  for (int offset = 0; offset < 2; ++offset) {
    PhysicsOptions options;
    if (offset) options.mismatch.com_offset_B = Eigen::Vector3d(0.01, 0.0, 0.0);
    PhysicsWorld world(task, options);
    SetAllMotors(&world, world.platform().mass() * 9.81 / 16.0);
    for (int k = 0; k < 100; ++k) ASSERT_TRUE(world.Step());
    rate_y[offset] = world.BaseAngularVelocity().y();
  }
  // The weight acts 1 cm ahead of the thrusts' centre: a torque of +0.01 m g about y (nose down).
  EXPECT_GT(rate_y[1] - rate_y[0], 0.05)
      << "pitch rate with the offset " << rate_y[1] << ", without " << rate_y[0];
}

TEST(Mismatch, GimbalRateScaleCapsTheGimbalsPhysicalRate) {
  for (const bool limited : {false, true}) {
    planner::Task task = test::RobotOverFloorTask();
    PhysicsOptions options;
    options.gravity = 0.0;
    if (limited) options.mismatch.gimbal_rate_scale = 0.1;
    PhysicsWorld world(task, options);
    const double limit = 0.1 * world.platform().generator(0).tilt.rate;
    SetAllMotors(&world, 1.0);
    world.SetMotorThrusts(0, {1.4, 1.4, 0.6, 0.6});  // a strong tilt torque on generator 0
    // The limit binds at the physics step: a rate may pass it by one step's change before it is
    // pulled back.
    double max_rate = 0.0, max_change = 0.0, previous = 0.0, late_sum = 0.0;
    const int steps = 200;
    for (int k = 0; k < steps; ++k) {
      ASSERT_TRUE(world.Step()) << world.divergence();
      const double rate = std::abs(world.Gimbal(0).alpha_rate);
      max_rate = std::max(max_rate, rate);
      max_change = std::max(max_change, rate - previous);
      previous = rate;
      if (k >= steps - 100) late_sum += rate / 100.0;
    }
    if (limited) {
      EXPECT_LT(max_rate, limit + 1.01 * max_change)
          << "limit " << limit << ", step change " << max_change;
      EXPECT_LT(late_sum, limit + 0.6 * max_change)
          << "mean rate over the last 100 steps, limit " << limit;
      EXPECT_GT(late_sum, 0.9 * limit);
    } else {
      EXPECT_GT(late_sum, 2.0 * limit) << "the unlimited gimbal should outrun the limit";
    }
  }
}

TEST(Mismatch, BadValuesAreRejectedWithTheirName) {
  const planner::Task task = test::RobotOverFloorTask();
  PhysicsOptions options;
  options.mismatch.mass_scale = 0.0;
  try {
    PhysicsWorld world(task, options);
    FAIL() << "accepted a zero mass scale";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass_scale"), std::string::npos) << e.what();
  }
  options = {};
  options.degraded_generator = planner::DegradedGenerator{4, 0.5};
  EXPECT_THROW(PhysicsWorld(task, options), std::invalid_argument);
}

TEST(Wind, InflowFromAboveCutsEachRotorsThrustByMomentumTheoryAndFromBelowRaisesIt) {
  const planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  const DownwashModel momentum;  // ρ and R of the inflow relation
  const double per_motor = 0.75, v_h = momentum.HoverInducedVelocity(4.0 * per_motor);
  for (const double w : {-2.0, 2.0, 0.0}) {
    PhysicsOptions options;
    options.wind_velocity = planner::WindVelocity{};
    options.wind_velocity->mean_W = Eigen::Vector3d(0.0, 0.0, w);
    PhysicsWorld world(task, options);
    SetAllMotors(&world, per_motor);
    ASSERT_TRUE(world.Step());
    // At rest, upright: the axial inflow V = −v_rel · ẑ = −w (air coming down through the disc).
    const double expected = 1.0 - (-w) / (2.0 * v_h);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(world.GeneratorInflowFactor(i), expected, 1e-9)
          << "w = " << w << ", generator " << i;
      EXPECT_NEAR(world.GeneratorThrust(i), expected * 4.0 * per_motor, 1e-9);
    }
    if (w < 0.0) {
      EXPECT_LT(world.GeneratorInflowFactor(0), 1.0);
    } else if (w > 0.0) {
      EXPECT_GT(world.GeneratorInflowFactor(0), 1.0);
    }
  }
  // A horizontal wind has no axial component through an upright disc.
  PhysicsOptions options;
  options.wind_velocity = planner::WindVelocity{};
  options.wind_velocity->mean_W = Eigen::Vector3d(3.0, 0.0, 0.0);
  PhysicsWorld world(task, options);
  SetAllMotors(&world, per_motor);
  ASSERT_TRUE(world.Step());
  EXPECT_NEAR(world.GeneratorInflowFactor(1), 1.0, 1e-12);
}

TEST(Wind, GustDragFollowsTheOneCosineProfile) {
  const planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  PhysicsOptions options;
  options.gravity = 0.0;
  options.mismatch.mass_scale = 10.0;  // the vehicle barely moves: v_rel ≈ the wind
  planner::WindVelocity wind;
  // start 0.1 s, duration 0.5 s, amplitude 5 m/s, along y.
  const planner::WindGust gust{0.1, 0.5, 5.0, Eigen::Vector3d::UnitY()};
  wind.gust = gust;
  options.wind_velocity = wind;
  PhysicsWorld world(task, options);
  const double rho = options.downwash_parameters.air_density;
  const double cds = options.wind_drag.drag_coefficient *
                     (options.wind_drag.frame_area + 4.0 * options.wind_drag.quadcopter_area);
  double peak = 0.0, peak_time = 0.0;
  for (int k = 0; k < 800; ++k) {
    const double t = world.time_s();
    ASSERT_TRUE(world.Step());
    const double v = WindField::GustVelocity(gust, t).y();
    const double vb = world.BaseVelocity().y();
    const double expected = 0.5 * rho * cds * v * v;
    const Eigen::Vector3d f = world.WindDragForce();
    // The bodies' own speed (≤ a few cm/s) is the tolerance: ρ C_d S |v| |v_body| and its square.
    const double tolerance = rho * cds * (std::abs(v) + 0.1) * (std::abs(vb) + 0.01) + 1e-9;
    ASSERT_NEAR(f.y(), expected, tolerance) << "t = " << t;
    ASSERT_LT(std::hypot(f.x(), f.z()), tolerance) << "t = " << t;
    if (f.y() > peak) {
      peak = f.y();
      peak_time = t;
    }
  }
  EXPECT_NEAR(peak_time, 0.35, 0.002);
  EXPECT_NEAR(peak, 0.5 * rho * cds * 25.0, 0.02 * peak);
  EXPECT_EQ(world.WindVelocity(), Eigen::Vector3d::Zero());  // after the gust
}

// A hover at p for `duration` seconds: one goto step from p to p.
std::pair<planner::Task, planner::PlanResult> Hover(double duration) {
  const Eigen::Vector3d p(0.0, 0.0, 1.2);
  planner::Task task = test::RobotOverFloorTask(p);
  planner::GotoStep go;
  go.X_WB = task.start.X_WB;
  task.steps.push_back(go);
  const std::vector<std::string> names = {"base_x",   "base_y", "base_z", "base_roll", "base_pitch",
                                          "base_yaw", "arm_1",  "arm_2",  "arm_3",     "gripper"};
  Eigen::VectorXd q = Eigen::VectorXd::Zero(10);
  q.head<3>() = p;
  q[9] = 0.0175;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(10);
  planner::PlanResult plan;
  planner::StepPlan step;
  step.action = "goto";
  step.status = planner::PlanStatus::kSuccess;
  step.trajectory = planner::Trajectory({0.0, duration}, {q, q}, {zero, zero}, names);
  plan.steps.push_back(step);
  plan.duration_s = duration;
  task.simulation.duration_margin_s = 0.5;
  return {task, plan};
}

double FinalTotalThrust(const SimulationResult& result) {
  const TimeSeries& ts = result.timeseries;
  const int column = 20;  // T_1 (no arm columns beyond the three, see simulate.h)
  EXPECT_EQ(ts.columns[column], "T_1");
  double total = 0.0;
  for (int i = 0; i < 4; ++i) total += ts.at(ts.num_rows() - 1, column + i);
  return total;
}

TEST(Mismatch, ClosedLoopHoverThrustRisesWithTheMassWhileTheControllerKeepsItsModel) {
  auto [task, plan] = Hover(4.0);
  task.simulation.noise = false;
  const SimulationResult nominal = Simulate(task, plan);
  ASSERT_EQ(nominal.status, SimulationStatus::kSuccess) << nominal.message;
  task.simulation.mismatch.mass_scale = 1.2;
  const SimulationResult heavy = Simulate(task, plan);
  ASSERT_EQ(heavy.status, SimulationStatus::kSuccess) << heavy.message;
  // The integrators take up the unmodelled 20 %: the thrust rises by it.
  const double ratio = FinalTotalThrust(heavy) / FinalTotalThrust(nominal);
  EXPECT_NEAR(ratio, 1.2, 0.01) << FinalTotalThrust(heavy) << " N vs " << FinalTotalThrust(nominal);
  // With thrust_scale 1.25 the physics makes 25 % more than commanded: the same weight needs
  // 1/1.25 of the command, and the measured thrust stays the weight.
  task.simulation.mismatch = {};
  task.simulation.mismatch.thrust_scale = 1.25;
  const SimulationResult strong = Simulate(task, plan);
  ASSERT_EQ(strong.status, SimulationStatus::kSuccess) << strong.message;
  EXPECT_NEAR(FinalTotalThrust(strong) / FinalTotalThrust(nominal), 1.0, 0.01);
}

TEST(Wind, ClosedLoopHoverRidesOutAModerateGustAndTurbulenceDeterministically) {
  auto [task, plan] = Hover(4.0);
  planner::WindVelocity wind;
  wind.mean_W = Eigen::Vector3d(1.0, 0.0, 0.0);
  wind.gust = planner::WindGust{1.0, 1.0, 3.0, Eigen::Vector3d::UnitX()};  // 3 m/s over [1, 2] s
  planner::WindTurbulence turbulence;
  turbulence.sigma_m_s = Eigen::Vector3d(0.3, 0.3, 0.2);
  turbulence.seed = 4;
  wind.turbulence = turbulence;
  task.simulation.wind_velocity = wind;
  const SimulationResult a = Simulate(task, plan);
  ASSERT_EQ(a.status, SimulationStatus::kSuccess) << a.message;
  const SimulationResult b = Simulate(task, plan);
  EXPECT_EQ(a.timeseries.data, b.timeseries.data);
  // The gust pushes the vehicle downwind (+x) while it blows.
  const TimeSeries& ts = a.timeseries;
  double max_x = 0.0;
  for (int r = 0; r < ts.num_rows(); ++r) max_x = std::max(max_x, ts.at(r, 8));
  EXPECT_GT(max_x, 0.002) << "the gust did not move the vehicle";
  EXPECT_GT(a.steps[0].max_wind_speed_m_s, 3.5);
  task.simulation.wind_velocity->turbulence->seed = 5;
  const SimulationResult c = Simulate(task, plan);
  EXPECT_NE(a.timeseries.data, c.timeseries.data);
}

}  // namespace
}  // namespace uamp::sim
