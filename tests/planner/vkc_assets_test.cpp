// Inversion round trip on real articulated assets: every object link's world pose computed through
// the inverted chain equals the one from the object's own tree.

#include <gtest/gtest.h>

#include <random>

#include "random_models.h"
#include "test_robots.h"
#include "test_util.h"
#include "uamp/model/kinematics.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {
namespace {

using test::RandomConfiguration;
using test::RandomPose;

// For every link with a movable joint between it and the root: grasp it at random object
// configurations, invert every joint on the path, compare all link poses (≤ 1e-9), and check
// the closed chain's residual is zero. Returns the number of (link, configuration) cases.
int CheckInversionRoundTrip(const std::shared_ptr<const Model>& object, int trials,
                            int* max_inverted) {
  std::mt19937 rng(1234);
  const ChainRobot robot = test::MiniRobotChain();
  int cases = 0;
  *max_inverted = 0;
  for (int grasped = 0; grasped < object->num_links(); ++grasped) {
    std::vector<std::string> movable;
    for (int j : object->PathToAncestor(grasped, object->root_link())) {
      const Joint& joint = object->joint(j);
      if (joint.type != JointType::kFixed && !joint.mimic) movable.push_back(joint.name);
    }
    if (movable.empty()) continue;
    *max_inverted = std::max(*max_inverted, static_cast<int>(movable.size()));
    for (int trial = 0; trial < trials; ++trial) {
      const Eigen::VectorXd q_object = RandomConfiguration(rng, *object);
      const Eigen::VectorXd q_robot = RandomConfiguration(rng, *robot.model);
      const Eigen::Isometry3d X_WB = RandomPose(rng, 2.0);
      const Eigen::Isometry3d X_W_base = RandomPose(rng, 1.0);
      KinematicsData object_data = MakeKinematicsData(*object);
      CalcForwardKinematics(*object, X_WB, q_object, &object_data);
      const Vkc bare = Vkc::Build(robot, q_robot, {});
      KinematicsData bare_data = MakeKinematicsData(bare.model());
      CalcForwardKinematics(bare.model(), Eigen::Isometry3d::Identity(),
                            bare.ToConfiguration(X_W_base, q_robot, {}), &bare_data);
      Attachment a;
      a.object_name = "object";
      a.model = object;
      a.grasped_link = grasped;
      a.X_TL = bare_data.X_WL[bare.end_effector_link()].inverse() * object_data.X_WL[grasped];
      a.q = q_object;
      a.movable_joints = movable;
      a.X_WB_fixed = X_WB;
      const Vkc vkc = Vkc::Build(robot, q_robot, {a});
      KinematicsData data = MakeKinematicsData(vkc.model());
      CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(),
                            vkc.ToConfiguration(X_W_base, q_robot, {q_object}), &data);
      for (int l = 0; l < object->num_links(); ++l) {
        EXPECT_TRUE(uamp::test::MatricesNear(data.X_WL[vkc.ObjectLink(0, l)].matrix(),
                                             object_data.X_WL[l].matrix(), 1e-9))
            << object->name() << " grasped " << object->link(grasped).name << " link "
            << object->link(l).name;
      }
      Eigen::MatrixXd none(0, 0);
      const auto h = CalcPoseResidual(vkc.model(), data, vkc.closed_chain()->link, X_WB,
                                      vkc.closed_chain()->weights, none);
      EXPECT_LT(h.norm(), 1e-9);
      ++cases;
    }
  }
  return cases;
}

std::shared_ptr<const Model> LoadAsset(const std::string& name) {
  UrdfImportOptions options;
  options.load_meshes = false;  // kinematics only
  return LoadUrdfFile(uamp::test::SharedAssetsDir() + "/partnet-mobility/" + name +
                          "/mobility.urdf",
                      options)
      .model;
}

TEST(VkcAssets, DoorInvertsThroughHingeAndHandle) {
  const auto door = LoadAsset("door_8966");
  int max_inverted = 0;
  const int cases = CheckInversionRoundTrip(door, 1000, &max_inverted);
  EXPECT_GE(cases, 1000);
  EXPECT_EQ(max_inverted, 2) << "grasping the handle inverts the hinge and the handle joint";
}

TEST(VkcAssets, PartNetCabinetDrawersInvert) {
  const auto cabinet = LoadAsset("cabinet_48479");
  int max_inverted = 0;
  const int cases = CheckInversionRoundTrip(cabinet, 1000, &max_inverted);
  EXPECT_GE(cases, 1000);
  EXPECT_EQ(max_inverted, 1);
}

}  // namespace
}  // namespace uamp::planner
