// Properties of VKC construction: kinematic inversion round trip, attach, limits mirrored.

#include "uamp/model/vkc.h"

#include <gtest/gtest.h>

#include <random>

#include "random_models.h"
#include "test_robots.h"
#include "test_util.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/math.h"

namespace uamp::planner {
namespace {

using test::RandomConfiguration;
using test::RandomPose;
using test::RandomTree;
using test::MiniRobot;
using test::MiniRobotChain;
using uamp::test::MatricesNear;

Eigen::Isometry3d RandomBasePose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Keep |pitch| < 1.3 so the intrinsic Euler base stays in its limits.
  Eigen::Isometry3d X = PoseFromBaseConfiguration(
      (Eigen::VectorXd(6) << u(rng), u(rng), 1 + u(rng), M_PI * u(rng), 1.3 * u(rng),
       M_PI * u(rng))
          .finished());
  return X;
}

TEST(Vkc, RobotOnlyChainHasBaseArmAndGripper) {
  const ChainRobot spec = MiniRobotChain();
  const Vkc vkc = Vkc::Build(spec, spec.model->HomePositions(), {});
  EXPECT_EQ(vkc.num_positions(), 6 + 3);
  const std::vector<std::string> expected = {"base_x",     "base_y",   "base_z", "base_roll",
                                             "base_pitch", "base_yaw", "arm_1",  "arm_2",
                                             "gripper"};
  EXPECT_EQ(vkc.model().PositionNames(), expected);
  EXPECT_EQ(vkc.base_variables().size(), 6u);
  EXPECT_EQ(vkc.robot_variables().size(), 3u);
  // The passive gimbal is locked: fixed in the chain.
  EXPECT_EQ(vkc.model().joint(*vkc.model().FindJoint("gen1_tilt")).type, JointType::kFixed);
}

TEST(Vkc, RobotLinkPosesMatchTheRobotsOwnKinematics) {
  std::mt19937 rng(21);
  const ChainRobot spec = MiniRobotChain();
  const Model& robot = *spec.model;
  KinematicsData robot_data = MakeKinematicsData(robot);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration(rng, robot);
    const Vkc vkc = Vkc::Build(spec, q, {});
    KinematicsData data = MakeKinematicsData(vkc.model());
    const Eigen::Isometry3d X_W_base = RandomBasePose(rng);
    const Eigen::VectorXd x = vkc.ToConfiguration(X_W_base, q, {});
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
    CalcForwardKinematics(robot, X_W_base, q, &robot_data);
    for (int l = 0; l < robot.num_links(); ++l) {
      const int v = *vkc.model().FindLink(robot.link(l).name);
      ASSERT_TRUE(MatricesNear(data.X_WL[v].matrix(), robot_data.X_WL[l].matrix(), 1e-9))
          << "trial " << trial << " link " << robot.link(l).name;
    }
  }
}

TEST(Vkc, BaseConfigurationRoundTrip) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 10000; ++trial) {
    const Eigen::Isometry3d X = RandomPose(rng, 3.0);
    const Eigen::Matrix<double, 6, 1> x = BaseConfigurationFromPose(X);
    ASSERT_TRUE(MatricesNear(PoseFromBaseConfiguration(x).matrix(), X.matrix(), 1e-9));
  }
  // Unwrapping keeps roll and yaw nearest to the previous configuration.
  Eigen::Matrix<double, 6, 1> near;
  near << 0, 0, 0, 3.1, 0, -3.1;
  const Eigen::Isometry3d X = PoseFromBaseConfiguration(
      (Eigen::VectorXd(6) << 0, 0, 0, -3.1, 0.2, 3.1).finished());
  const Eigen::Matrix<double, 6, 1> x = BaseConfigurationFromPose(X, near);
  EXPECT_NEAR(x[3], -3.1 + 2 * M_PI, 1e-9);
  EXPECT_NEAR(x[5], 3.1 - 2 * M_PI, 1e-9);
}

// The inversion round trip: the object's links seen through the inverted chain sit exactly where
// the object's own tree puts them, for random trees, grasped links and configurations.
TEST(Vkc, InversionRoundTripOnRandomTrees) {
  std::mt19937 rng(99);
  const ChainRobot spec = MiniRobotChain();
  int inverted_total = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    auto object = std::make_shared<Model>(
        RandomTree(rng, 3 + trial % 9, {.with_mimic = false, .prefix = "o"}));
    const Eigen::VectorXd q_object = RandomConfiguration(rng, *object);
    const Eigen::VectorXd q_robot = RandomConfiguration(rng, *spec.model);
    const Eigen::Isometry3d X_W_base = RandomBasePose(rng);
    const Eigen::Isometry3d X_WB = RandomPose(rng, 2.0);
    const int grasped = std::uniform_int_distribution<int>(0, object->num_links() - 1)(rng);

    KinematicsData object_data = MakeKinematicsData(*object);
    CalcForwardKinematics(*object, X_WB, q_object, &object_data);

    const Vkc bare = Vkc::Build(spec, q_robot, {});
    KinematicsData bare_data = MakeKinematicsData(bare.model());
    CalcForwardKinematics(bare.model(), Eigen::Isometry3d::Identity(),
                          bare.ToConfiguration(X_W_base, q_robot, {}), &bare_data);
    const Eigen::Isometry3d& X_WT = bare_data.X_WL[bare.end_effector_link()];

    Attachment a;
    a.object_name = "obj";
    a.model = object;
    a.grasped_link = grasped;
    a.X_TL = X_WT.inverse() * object_data.X_WL[grasped];
    a.q = q_object;
    for (int j : object->PathToAncestor(grasped, object->root_link())) {
      if (object->joint(j).type != JointType::kFixed) {
        a.movable_joints.push_back(object->joint(j).name);
      }
    }
    inverted_total += static_cast<int>(a.movable_joints.size());
    a.X_WB_fixed = X_WB;
    const Vkc vkc = Vkc::Build(spec, q_robot, {a});
    ASSERT_EQ(vkc.num_positions(), 9 + static_cast<int>(a.movable_joints.size()));

    KinematicsData data = MakeKinematicsData(vkc.model());
    const Eigen::VectorXd x = vkc.ToConfiguration(X_W_base, q_robot, {q_object});
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
    for (int l = 0; l < object->num_links(); ++l) {
      ASSERT_TRUE(MatricesNear(data.X_WL[vkc.ObjectLink(0, l)].matrix(),
                               object_data.X_WL[l].matrix(), 1e-9))
          << "trial " << trial << " link " << l << " grasped " << grasped;
    }
    // The chain closes: the base's residual is zero.
    ASSERT_TRUE(vkc.closed_chain().has_value());
    Eigen::MatrixXd none(0, 0);
    const auto h = CalcPoseResidual(vkc.model(), data, vkc.closed_chain()->link, X_WB,
                                    vkc.closed_chain()->weights, none);
    ASSERT_LT(h.norm(), 1e-9) << "trial " << trial;

    // Moving the chain's variables and mapping back gives object joint values whose own
    // kinematics, rooted where the chain puts the base, agrees link by link.
    Eigen::VectorXd x2 = x;
    for (int i : vkc.object_variables()) x2[i] += 0.3 * std::uniform_real_distribution<>(-1, 1)(rng);
    std::vector<Eigen::VectorXd> q_back{q_object};
    vkc.FromConfiguration(x2, nullptr, &q_back);
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x2, &data);
    CalcForwardKinematics(*object, data.X_WL[vkc.ObjectLink(0, object->root_link())], q_back[0],
                          &object_data);
    for (int l = 0; l < object->num_links(); ++l) {
      ASSERT_TRUE(MatricesNear(data.X_WL[vkc.ObjectLink(0, l)].matrix(),
                               object_data.X_WL[l].matrix(), 1e-9))
          << "trial " << trial << " link " << l << " after moving";
    }
  }
  EXPECT_GT(inverted_total, 1000) << "the random trees should exercise many inverted joints";
}

TEST(Vkc, InvertedLimitsAreMirrored) {
  auto object = std::make_shared<Model>("door");
  object->AddLink(Link{.name = "frame"});
  object->AddLink(Link{.name = "door"});
  object->AddLink(Link{.name = "handle"});
  Joint hinge;
  hinge.name = "hinge";
  hinge.type = JointType::kRevolute;
  hinge.parent_link = 0;
  hinge.child_link = 1;
  hinge.axis_J = Eigen::Vector3d::UnitZ();
  hinge.limits = {-0.1, 1.7, 1.0, 1.0};
  object->AddJoint(hinge);
  Joint lever = hinge;
  lever.name = "lever";
  lever.parent_link = 1;
  lever.child_link = 2;
  lever.X_PJ.translation() << 0.4, 0.0, 0.9;
  lever.axis_J = Eigen::Vector3d::UnitX();
  lever.limits = {0.0, 0.8, 1.0, 1.0};
  object->AddJoint(lever);
  object->Finalize();
  const ChainRobot spec = MiniRobotChain();
  Attachment a{.object_name = "door", .model = object, .grasped_link = 2};
  a.q = Eigen::Vector2d(0.5, 0.2);
  a.movable_joints = {"hinge", "lever"};
  const Vkc vkc = Vkc::Build(spec, spec.model->HomePositions(), {a});
  const Model& m = vkc.model();
  const Joint& h = m.joint(*m.FindJoint("door/hinge"));
  EXPECT_DOUBLE_EQ(h.limits.lower, -1.7);
  EXPECT_DOUBLE_EQ(h.limits.upper, 0.1);
  // The inverted lever now hangs from the handle: parent is door/handle.
  const Joint& l = m.joint(*m.FindJoint("door/lever"));
  EXPECT_EQ(m.link(l.parent_link).name, "door/handle");
  EXPECT_EQ(m.link(l.child_link).name, "door/door");
  // x = −q for inverted joints.
  const Eigen::VectorXd x =
      vkc.ToConfiguration(Eigen::Isometry3d::Identity(), spec.model->HomePositions(), {a.q});
  EXPECT_DOUBLE_EQ(x[m.joint(*m.FindJoint("door/hinge")).q_index], -0.5);
  EXPECT_EQ(vkc.tip_link(), *m.FindLink("door/handle"));
}

TEST(Vkc, RejectsAMovableJointOffTheInvertedPath) {
  std::mt19937 rng(1);
  auto object = std::make_shared<Model>("two");
  object->AddLink(Link{.name = "body"});
  object->AddLink(Link{.name = "door"});
  object->AddLink(Link{.name = "drawer"});
  Joint j;
  j.name = "hinge";
  j.type = JointType::kRevolute;
  j.parent_link = 0;
  j.child_link = 1;
  j.axis_J = Eigen::Vector3d::UnitZ();
  j.limits = {0, 1, 1, 1};
  object->AddJoint(j);
  j.name = "slider";
  j.type = JointType::kPrismatic;
  j.child_link = 2;
  object->AddJoint(j);
  object->Finalize();
  Attachment a{.object_name = "chest", .model = object, .grasped_link = 1};
  a.q = Eigen::Vector2d::Zero();
  a.movable_joints = {"slider"};
  try {
    Vkc::Build(MiniRobotChain(), MiniRobotChain().model->HomePositions(), {a});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'slider' is not between the grasped link"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace uamp::planner
