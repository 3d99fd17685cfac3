// Attach, detach and re-parent leave every world pose unchanged; held stacks follow the chain.

#include "uamp/model/world.h"

#include <gtest/gtest.h>

#include <random>

#include "random_models.h"
#include "test_util.h"

namespace uamp::planner {
namespace {

using test::RandomConfiguration;
using test::RandomPose;
using test::RandomTree;
using uamp::test::MatricesNear;

std::shared_ptr<Model> ArmRobot() {
  auto model = std::make_shared<Model>("arm");
  model->AddLink(Link{.name = "base_link"});
  model->AddLink(Link{.name = "arm_link_1"});
  model->AddLink(Link{.name = "ee_link"});
  Joint j;
  j.name = "arm_1";
  j.type = JointType::kRevolute;
  j.parent_link = 0;
  j.child_link = 1;
  j.X_PJ.translation() << 0, 0, -0.05;
  j.axis_J = Eigen::Vector3d::UnitY();
  j.limits = {-2, 2, 1, 1};
  model->AddJoint(j);
  j.name = "ee_fixed";
  j.type = JointType::kFixed;
  j.parent_link = 1;
  j.child_link = 2;
  j.X_PJ.translation() << 0.2, 0, 0;
  model->AddJoint(j);
  model->Finalize();
  return model;
}

// Every object's link poses, in a flat list.
std::vector<Eigen::Isometry3d> AllLinkPoses(const WorldState& world) {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < static_cast<int>(world.objects.size()); ++i) {
    KinematicsData data = MakeKinematicsData(*world.objects[i].model);
    CalcObjectLinkPoses(world, i, &data);
    poses.insert(poses.end(), data.X_WL.begin(), data.X_WL.end());
  }
  return poses;
}

void ExpectSamePoses(const std::vector<Eigen::Isometry3d>& a,
                     const std::vector<Eigen::Isometry3d>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(MatricesNear(a[i].matrix(), b[i].matrix(), 1e-9)) << what << " link " << i;
  }
}

TEST(World, GraspMoveReleaseIntoContainerKeepsPoses) {
  std::mt19937 rng(5);
  const ChainRobot robot{ArmRobot(), "ee_link", "", {"arm_1"}};
  for (int trial = 0; trial < 1000; ++trial) {
    WorldState world;
    world.X_W_base = RandomPose(rng, 1.0);
    world.robot_q = RandomConfiguration(rng, *robot.model);
    for (int i = 0; i < 3; ++i) {
      ObjectState o;
      o.name = "o" + std::to_string(i);
      o.model = std::make_shared<Model>(
          RandomTree(rng, 2 + (trial + i) % 5, {.with_mimic = false, .prefix = o.name + "_"}));
      o.q = RandomConfiguration(rng, *o.model);
      o.X_P_root = RandomPose(rng, 2.0);
      world.objects.push_back(o);
    }
    // Object 2 starts inside object 1 (a container link).
    world.objects[2].parent_object = 1;
    world.objects[2].parent_link = world.objects[1].model->num_links() - 1;

    const std::vector<Eigen::Isometry3d> before = AllLinkPoses(world);
    const int link = world.objects[2].model->num_links() - 1;
    Grasp(robot, 2, link, &world);
    ExpectSamePoses(AllLinkPoses(world), before, "after grasp");
    ASSERT_TRUE(world.IsHeld(2));
    EXPECT_THROW(Grasp(robot, 2, 0, &world), std::invalid_argument);

    // Through the chain the held object is where the world says.
    const Vkc vkc = BuildVkc(world, robot);
    KinematicsData data = MakeKinematicsData(vkc.model());
    Eigen::VectorXd x = CurrentConfiguration(world, vkc);
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
    KinematicsData object_data = MakeKinematicsData(*world.objects[2].model);
    CalcObjectLinkPoses(world, 2, &object_data);
    for (int l = 0; l < world.objects[2].model->num_links(); ++l) {
      ASSERT_TRUE(MatricesNear(data.X_WL[vkc.ObjectLink(0, l)].matrix(),
                               object_data.X_WL[l].matrix(), 1e-9));
    }

    // Fly somewhere else: the held object follows; the others stay.
    x[0] += 0.5;
    x[vkc.robot_variables()[0]] += 0.2;
    ApplyConfiguration(vkc, x, &world);
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
    const std::vector<Eigen::Isometry3d> moved = AllLinkPoses(world);
    CalcObjectLinkPoses(world, 2, &object_data);
    ASSERT_TRUE(MatricesNear(object_data.X_WL[link].matrix(),
                             data.X_WL[vkc.ObjectLink(0, link)].matrix(), 1e-9));

    // Release into object 0's last link: nothing moves; then moving object 0 carries it along.
    const int container_link = world.objects[0].model->num_links() - 1;
    Release(0, container_link, &world);
    ASSERT_FALSE(world.IsHeld(2));
    ExpectSamePoses(AllLinkPoses(world), moved, "after release");
    KinematicsData container = MakeKinematicsData(*world.objects[0].model);
    CalcObjectLinkPoses(world, 0, &container);
    const Eigen::Isometry3d X_C_obj =
        container.X_WL[container_link].inverse() * ObjectRootPose(world, 2);
    world.objects[0].X_P_root = RandomPose(rng, 2.0);
    CalcObjectLinkPoses(world, 0, &container);
    ASSERT_TRUE(MatricesNear((container.X_WL[container_link].inverse() * ObjectRootPose(world, 2))
                                 .matrix(),
                             X_C_obj.matrix(), 1e-9));
    EXPECT_THROW(Release(-1, -1, &world), std::invalid_argument);
  }
}

TEST(World, StackOfHeldObjects) {
  std::mt19937 rng(8);
  const ChainRobot robot{ArmRobot(), "ee_link", "", {"arm_1"}};
  WorldState world;
  world.robot_q = robot.model->HomePositions();
  for (int i = 0; i < 2; ++i) {
    ObjectState o;
    o.name = i == 0 ? "tool" : "bulb";
    o.model = std::make_shared<Model>(
        RandomTree(rng, 3, {.with_mimic = false, .prefix = o.name + "_"}));
    o.q = RandomConfiguration(rng, *o.model);
    o.X_P_root = RandomPose(rng, 1.0);
    world.objects.push_back(o);
  }
  const std::vector<Eigen::Isometry3d> before = AllLinkPoses(world);
  Grasp(robot, 0, 0, &world);
  Grasp(robot, 1, 2, &world, "tool/tool_2");
  ExpectSamePoses(AllLinkPoses(world), before, "after two grasps");
  const Vkc vkc = BuildVkc(world, robot);
  EXPECT_EQ(vkc.tip_link(), *vkc.model().FindLink("bulb/bulb_2"));
  // The bulb hangs from the tool's link.
  const Model& m = vkc.model();
  const Joint& attach = m.joint(*m.FindJoint("attach/bulb"));
  EXPECT_EQ(m.link(attach.parent_link).name, "tool/tool_2");
  Eigen::VectorXd x = CurrentConfiguration(world, vkc);
  x[2] += 1.0;
  ApplyConfiguration(vkc, x, &world);
  const std::vector<Eigen::Isometry3d> after = AllLinkPoses(world);
  for (std::size_t i = 0; i < after.size(); ++i) {
    ASSERT_TRUE(MatricesNear(after[i].translation(),
                             before[i].translation() + Eigen::Vector3d(0, 0, 1.0), 1e-9));
  }
  Release(-1, -1, &world);
  EXPECT_EQ(world.held.size(), 1u);
}

}  // namespace
}  // namespace uamp::planner
