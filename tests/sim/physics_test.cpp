// The ODE world against the planner's model: joint readings, link poses, gimbal signs, gravity,
// actuation, grasping and divergence detection.

#include "uamp/sim/physics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim_test_util.h"
#include "uamp/model/kinematics.h"

namespace uamp::sim {
namespace {

using test::MatricesNear;

// Planner forward kinematics of the robot at the task's start.
Eigen::Isometry3d PlannerLinkPose(const planner::Task& task, const std::string& link) {
  const planner::Model& model = *task.robot.model;
  Eigen::VectorXd q = model.HomePositions();
  for (const auto& [name, value] : task.start.joints) {
    q[model.joint(*model.FindJoint(name)).q_index] = value;
  }
  planner::KinematicsData data = planner::MakeKinematicsData(model);
  planner::CalcForwardKinematics(model, task.start.X_WB, q, &data);
  return data.X_WL[*model.FindLink(link)];
}

TEST(PhysicsWorld, JointReadingsAndLinkPosesMatchThePlannerModel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector3d arm(1.5 * u(rng), 2.0 * u(rng), 1.8 * u(rng));
    planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(u(rng), u(rng), 1.5), arm);
    task.start.X_WB.linear() = Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    task.start.joints["gripper"] = 0.01;
    PhysicsWorld world(task);
    Eigen::VectorXd q(3), v(3);
    world.ArmState(q, v);
    EXPECT_TRUE(MatricesNear(q, arm, 1e-9)) << "trial " << trial;
    EXPECT_TRUE(MatricesNear(v, Eigen::Vector3d::Zero(), 1e-12));
    EXPECT_NEAR(world.GripperPosition(), 0.01, 1e-9);
    for (const char* link : {"base_link", "arm_link_2", "ee_link", "gen3_rotor", "gripper_finger_left"}) {
      EXPECT_TRUE(MatricesNear(world.RobotLinkPose(link).matrix(), PlannerLinkPose(task, link).matrix(),
                               1e-9))
          << link << ", trial " << trial;
    }
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(world.Gimbal(i).alpha, 0.0, 1e-12);
      EXPECT_NEAR(world.Gimbal(i).beta, 0.0, 1e-12);
    }
  }
}

// Motor thrusts of one generator that make a pure torque about its rotor's x (tilt, at β = 0) or y
// (twist) axis on top of a common thrust (control/gimbal.h's geometry: a(t0 + t1 − t2 − t3) about x,
// −a(t0 − t1 − t2 + t3) about y).
std::array<double, 4> Differential(double base, double delta, bool about_x) {
  if (about_x) return {base + delta, base + delta, base - delta, base - delta};
  return {base - delta, base + delta, base + delta, base - delta};
}

TEST(PhysicsWorld, GimbalSignsAPositiveTiltTorqueIncreasesAlphaAndTwistTorqueBeta) {
  for (int generator = 0; generator < 4; ++generator) {
    for (const bool about_x : {true, false}) {
      for (const double sign : {1.0, -1.0}) {
        planner::Task task = test::RobotOverFloorTask();
        PhysicsOptions options;
        options.gravity = 0.0;
        PhysicsWorld world(task, options);
        // Equal thrust on every generator (a pure translation without gravity), the torque on one.
        for (int i = 0; i < 4; ++i) world.SetMotorThrusts(i, {1.0, 1.0, 1.0, 1.0});
        world.SetMotorThrusts(generator, Differential(1.0, sign * 0.2, about_x));
        for (int k = 0; k < 50; ++k) ASSERT_TRUE(world.Step()) << world.divergence();
        const GimbalState g = world.Gimbal(generator);
        const double moved = about_x ? g.alpha : g.beta;
        const double other = about_x ? g.beta : g.alpha;
        // 0.2 N on each side, a = 0.046 m: τ = 4 · 0.2 · 0.046 ≈ 0.037 N·m on ~2.5e-4 kg·m² for 50 ms
        // moves the gimbal by ~0.1 rad (plus the frame's reaction).
        EXPECT_GT(sign * moved, 0.02) << "generator " << generator << (about_x ? " tilt" : " twist")
                                      << " sign " << sign << ": " << moved;
        EXPECT_LT(std::abs(other), 0.2 * std::abs(moved))
            << "generator " << generator << " cross-coupling " << other;
        // The rate has the same sign.
        EXPECT_GT(sign * (about_x ? g.alpha_rate : g.beta_rate), 0.0);
      }
    }
  }
}

TEST(PhysicsWorld, FreeFallFollowsGravityAndThrustHoldsTheTotalWeight) {
  planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  {
    PhysicsWorld world(task);
    for (int k = 0; k < 300; ++k) ASSERT_TRUE(world.Step());
    // ODE's semi-implicit Euler: z_n = z_0 − g h² n (n + 1) / 2.
    const double h = world.options().step_s;
    EXPECT_NEAR(world.BasePose().translation().z(), 2.0 - 9.81 * h * h * 300 * 301 / 2.0, 1e-9);
  }
  {
    PhysicsWorld world(task);
    const double per_motor = world.platform().mass() * 9.81 / 16.0;
    for (int i = 0; i < 4; ++i) world.SetMotorThrusts(i, {per_motor, per_motor, per_motor, per_motor});
    for (int k = 0; k < 500; ++k) ASSERT_TRUE(world.Step());
    EXPECT_NEAR(world.BasePose().translation().z(), 2.0, 2e-3);
    EXPECT_NEAR(world.BaseVelocity().norm(), 0.0, 1e-2);
    double total = 0.0;
    for (int i = 0; i < 4; ++i) total += world.GeneratorThrust(i);
    EXPECT_NEAR(total, world.platform().mass() * 9.81, 1e-9);
  }
}

TEST(PhysicsWorld, MotorLagIsFirstOrderAndSaturates) {
  planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  PhysicsOptions options;
  PhysicsWorld world(task, options);
  world.SetMotorCommands(0, {1.0, 1.0, 1.0, 5.0});
  for (int k = 0; k < 25; ++k) ASSERT_TRUE(world.Step());
  const std::array<double, 4> t = world.MotorThrusts(0);
  const double expected = 1.0 - std::exp(-world.time_s() / options.motor_time_constant_up_s);
  EXPECT_NEAR(t[0], expected, 1e-9);
  EXPECT_NEAR(t[3], 2.6 * expected, 1e-9);  // 5 N clamped at the motor's 2.6 N
}

TEST(PhysicsWorld, ArmTorqueMovesTheJointItsWay) {
  planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  PhysicsOptions options;
  options.gravity = 0.0;
  PhysicsWorld world(task, options);
  world.SetArmTorques(Eigen::Vector3d(0.0, 0.01, 0.0));
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(world.Step());
  Eigen::VectorXd q(3), v(3);
  world.ArmState(q, v);
  EXPECT_GT(q[1], 0.01);
  EXPECT_GT(v[1], 0.0);
}

TEST(PhysicsWorld, DivergenceIsDetectedBeforeOdeSeesIt) {
  planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 2.0));
  {
    PhysicsWorld world(task);
    world.SetMotorCommands(1, {std::nan(""), 1.0, 1.0, 1.0});
    EXPECT_FALSE(world.Step());
    EXPECT_TRUE(world.diverged());
    EXPECT_NE(world.divergence().find("non-finite motor command"), std::string::npos) << world.divergence();
    EXPECT_FALSE(world.Step());  // stays diverged, never steps
  }
  {
    PhysicsWorld world(task);
    world.SetArmTorques(Eigen::Vector3d(1e300, 0.0, 0.0));
    bool stepped = true;
    for (int k = 0; k < 1000 && stepped; ++k) stepped = world.Step();
    EXPECT_FALSE(stepped);
    EXPECT_EQ(world.divergence().find("'robot/"), 0u) << world.divergence();
  }
  {
    PhysicsOptions options;
    options.max_speed = 1.0;
    PhysicsWorld world(task, options);
    bool stepped = true;
    for (int k = 0; k < 1000 && stepped; ++k) stepped = world.Step();
    EXPECT_FALSE(stepped);  // free fall passes 1 m/s after ~0.1 s
    EXPECT_NE(world.divergence().find("moves at"), std::string::npos) << world.divergence();
    EXPECT_NEAR(world.time_s(), 1.0 / 9.81, 0.01);
  }
}

TEST(PhysicsWorld, GraspNeedsTheGraspFrameWithinToleranceAndThenHolds) {
  planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, 1.0));
  test::AddUrdfObject(&task, "toy", "toy.urdf", Eigen::Vector3d(0.3, 0.0, 0.03), true);
  PhysicsWorld world(task);
  const Eigen::Isometry3d X_LE = world.GraspFrame("toy", "toy");
  EXPECT_TRUE(MatricesNear(X_LE.translation(), Eigen::Vector3d(-0.01, 0, 0), 1e-12));
  GraspOutcome far = world.Grasp("toy", "toy", X_LE, 0.01, 0.15);
  EXPECT_FALSE(far.grasped);
  EXPECT_FALSE(world.holding());
  EXPECT_NE(far.message.find("mm and"), std::string::npos) << far.message;
  EXPECT_GT(far.position_error_m, 0.1);
  // With a tolerance that covers the distance the toy is fixed to the hand: it falls with the robot.
  GraspOutcome held = world.Grasp("toy", "toy", X_LE, 10.0, 10.0);
  EXPECT_TRUE(held.grasped);
  EXPECT_TRUE(world.holding());
  EXPECT_EQ(world.held_object(), "toy");
  EXPECT_THROW(world.Grasp("toy", "toy", X_LE, 10.0, 10.0), std::invalid_argument);
  const Eigen::Isometry3d X_EO = world.RobotLinkPose("ee_link").inverse() * world.ObjectLinkPose("toy");
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(world.Step());
  const Eigen::Isometry3d X_EO_after = world.RobotLinkPose("ee_link").inverse() * world.ObjectLinkPose("toy");
  EXPECT_TRUE(MatricesNear(X_EO_after.matrix(), X_EO.matrix(), 1e-3));
  EXPECT_GT(world.last_grasp_force(), 0.0);
  world.Release();
  EXPECT_FALSE(world.holding());
  EXPECT_THROW(world.Grasp("no_such", "toy", X_LE, 1, 1), std::invalid_argument);
}

TEST(PhysicsWorld, DoorHingeHasItsLimitsAndFrictionAndTheCarcassIsStatic) {
  planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(-1.0, 0, 1.0));
  test::AddUrdfObject(&task, "cabinet", "cabinet.urdf", Eigen::Vector3d(1.0, 0, 0), true);
  task.scene.back().joints["door_hinge"] = 0.5;
  PhysicsWorld world(task);
  ASSERT_EQ(world.object_joint_names(), std::vector<std::string>{"cabinet/door_hinge"});
  EXPECT_NEAR(*world.ObjectJoint("cabinet/door_hinge"), 0.5, 1e-9);
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(world.Step());
  // Gravity does not turn a vertical hinge; friction keeps it where it is.
  EXPECT_NEAR(*world.ObjectJoint("cabinet/door_hinge"), 0.5, 1e-6);
  EXPECT_TRUE(MatricesNear(world.ObjectLinkPose("cabinet").translation(), Eigen::Vector3d(1.0, 0, 0), 1e-12));
  // The handle's pose follows the door's joint value through the planner's kinematics.
  planner::KinematicsData data = planner::MakeKinematicsData(*task.scene.back().model);
  Eigen::VectorXd q(1);
  q << 0.5;
  planner::CalcForwardKinematics(*task.scene.back().model, task.scene.back().X_WO, q, &data);
  EXPECT_TRUE(MatricesNear(world.ObjectLinkPose("cabinet", "door_handle").matrix(),
                           data.X_WL[*task.scene.back().model->FindLink("door_handle")].matrix(), 1e-6));
}

TEST(PhysicsWorld, ObjectsRestOnTheFloorByContact) {
  planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(-1.0, 0, 1.0));
  test::AddUrdfObject(&task, "toy", "toy.urdf", Eigen::Vector3d(0.3, 0.0, 0.05), true);
  PhysicsWorld world(task);
  for (int k = 0; k < 1500; ++k) ASSERT_TRUE(world.Step());
  // Dropped from 2 cm above the floor, the 6 cm block comes to rest with its centre at 3 cm.
  EXPECT_NEAR(world.ObjectLinkPose("toy").translation().z(), 0.03, 1e-3);
  EXPECT_NEAR(world.ObjectLinkPose("toy").translation().x(), 0.3, 5e-3);
}

// The robot's largest contact is named by its robot link and what it touched: "<link> on floor" for
// a one-link object, "<link> on cabinet/<link>" for a link of an articulated one. Nothing before the
// first touch.
TEST(PhysicsWorld, TheLargestRobotContactNamesBothSides) {
  for (const bool over_cabinet : {false, true}) {
    SCOPED_TRACE(over_cabinet ? "over the cabinet" : "over the floor");
    planner::Task task = test::RobotOverFloorTask(Eigen::Vector3d(0, 0, over_cabinet ? 1.5 : 0.6));
    if (over_cabinet) test::AddUrdfObject(&task, "cabinet", "cabinet.urdf", Eigen::Vector3d::Zero(), true);
    PhysicsWorld world(task);
    std::string pair;
    int k = 0;
    for (; k < 2000 && pair.empty(); ++k) {
      EXPECT_EQ(world.last_robot_contact_force() > 0.0, !world.last_robot_contact_pair().empty());
      ASSERT_TRUE(world.Step());
      pair = world.last_robot_contact_pair();
    }
    ASSERT_FALSE(pair.empty()) << "no contact in " << k << " steps";
    // The robot starts ~0.18 m clear of the floor or the cabinet's top: the contact is the fall's.
    EXPECT_GT(k, 100) << pair;
    EXPECT_GT(world.last_robot_contact_force(), 0.0);
    const std::string other = over_cabinet ? " on cabinet/" : " on floor";
    const std::size_t at = pair.find(other);
    ASSERT_NE(at, std::string::npos) << pair;
    const std::string link = pair.substr(0, at);
    EXPECT_TRUE(task.robot.model->FindLink(link).has_value()) << pair;
    if (over_cabinet) {
      const std::string object_link = pair.substr(at + other.size());
      EXPECT_TRUE(object_link == "cabinet" || object_link == "door") << pair;
    } else {
      EXPECT_EQ(at + other.size(), pair.size()) << pair;
    }
  }
}

}  // namespace
}  // namespace uamp::sim
