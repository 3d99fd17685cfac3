// Property tests of forward kinematics, point Jacobians and the pose residual on random trees.

#include "uamp/model/kinematics.h"

#include <gtest/gtest.h>

#include <random>

#include "random_models.h"
#include "test_util.h"
#include "uamp/model/math.h"

namespace uamp::planner {
namespace {

using test::RandomPose;
using test::RandomTree;

TEST(Kinematics, PointJacobianMatchesCentralDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double step = 1e-6;
  // Central differences: truncation O(step²)·|third derivative| plus rounding ~1e-16/step.
  const double tolerance = 1e-7;
  for (int trial = 0; trial < 1000; ++trial) {
    const Model model = RandomTree(rng, 3 + trial % 10);
    KinematicsData data = MakeKinematicsData(model);
    const int n = model.num_positions();
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q[i] = 2.0 * u(rng);
    const Eigen::Isometry3d X_WR = RandomPose(rng, 1.0);
    const int link = std::uniform_int_distribution<int>(0, model.num_links() - 1)(rng);
    const Eigen::Vector3d p_LP(u(rng), u(rng), u(rng));
    CalcForwardKinematics(model, X_WR, q, &data);
    Eigen::MatrixXd J(6, n);
    CalcPointJacobian(model, data, link, p_LP, J);
    Eigen::MatrixXd J_fd(6, n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += step;
      qm[i] -= step;
      CalcForwardKinematics(model, X_WR, qp, &data);
      const Eigen::Isometry3d Xp = data.X_WL[link];
      CalcForwardKinematics(model, X_WR, qm, &data);
      const Eigen::Isometry3d Xm = data.X_WL[link];
      J_fd.block<3, 1>(0, i) = (Xp * p_LP - Xm * p_LP) / (2 * step);
      J_fd.block<3, 1>(3, i) = LogSO3(Xp.linear() * Xm.linear().transpose()) / (2 * step);
    }
    ASSERT_TRUE(uamp::test::MatricesNear(J, J_fd, tolerance)) << "trial " << trial;
  }
}

TEST(Kinematics, PoseResidualJacobianMatchesCentralDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double step = 1e-6;
  const double tolerance = 1e-6;
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1.0, 2.0, 0.5, 1.0, 3.0, 0.25;
  for (int trial = 0; trial < 1000; ++trial) {
    const Model model = RandomTree(rng, 4 + trial % 8);
    KinematicsData data = MakeKinematicsData(model);
    const int n = model.num_positions();
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q[i] = 2.0 * u(rng);
    const int link = model.num_links() - 1;
    const Eigen::Isometry3d X_target = RandomPose(rng, 1.0);
    CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), q, &data);
    Eigen::MatrixXd dh(6, n);
    CalcPoseResidual(model, data, link, X_target, weights, dh);
    const Eigen::Vector3d e = LogSO3(X_target.linear().transpose() * data.X_WL[link].linear());
    if (e.norm() > M_PI - 0.05) continue;  // log is not differentiable at π.
    Eigen::MatrixXd dh_fd(6, n);
    Eigen::MatrixXd none(0, 0);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += step;
      qm[i] -= step;
      CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), qp, &data);
      const auto hp = CalcPoseResidual(model, data, link, X_target, weights, none);
      CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), qm, &data);
      const auto hm = CalcPoseResidual(model, data, link, X_target, weights, none);
      dh_fd.col(i) = (hp - hm) / (2 * step);
    }
    ASSERT_TRUE(uamp::test::MatricesNear(dh, dh_fd, tolerance)) << "trial " << trial;
  }
}

// Forward kinematics along one link's path gives that link's pose, the path joints' axes and
// origins, and the pose residual with its Jacobian exactly as the full forward kinematics.
// Forward kinematics skips factors that are exactly the identity (X_PJ, X_JC, a fixed joint's
// motion, a rotation's zero translation): every link pose must still be X_WR times the product of
// JointTransform along its path, for every joint type, with and without identity offsets.
TEST(Kinematics, ForwardKinematicsIsTheProductOfJointTransforms) {
  std::mt19937 rng(17);
  int identity_factors = 0;
  for (int trial = 0; trial < 400; ++trial) {
    test::RandomTreeOptions options;
    options.identity_parent_offsets = trial % 2 == 0;
    const Model model = RandomTree(rng, 3 + trial % 12, options);
    const Eigen::VectorXd q = test::RandomConfiguration(rng, model);
    const Eigen::Isometry3d X_WR = RandomPose(rng, 1.0);
    KinematicsData data = MakeKinematicsData(model);
    CalcForwardKinematics(model, X_WR, q, &data);
    for (int link = 0; link < model.num_links(); ++link) {
      Eigen::Isometry3d X_WL = X_WR;
      for (int j : PathJoints(model, link)) {
        const Joint& joint = model.joints()[j];
        identity_factors += joint.X_PJ.isApprox(Eigen::Isometry3d::Identity(), 0.0) +
                            joint.X_JC.isApprox(Eigen::Isometry3d::Identity(), 0.0);
        X_WL = X_WL * JointTransform(joint, data.joint_value[j]);
      }
      ASSERT_TRUE(uamp::test::MatricesNear(data.X_WL[link].matrix(), X_WL.matrix(), 1e-12))
          << "trial " << trial << ", link " << link;
    }
  }
  EXPECT_GT(identity_factors, 1000);  // the skipped factors are exercised
}

TEST(Kinematics, ForwardKinematicsAlongAPathMatchesTheFullTree) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1.0, 2.0, 0.5, 1.0, 3.0, 0.25;
  int checked_paths_shorter_than_tree = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Model model = RandomTree(rng, 3 + trial % 10);
    KinematicsData full = MakeKinematicsData(model);
    KinematicsData along = MakeKinematicsData(model);
    const int n = model.num_positions();
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q[i] = 2.0 * u(rng);
    const Eigen::Isometry3d X_WR = RandomPose(rng, 1.0);
    const int link = std::uniform_int_distribution<int>(0, model.num_links() - 1)(rng);
    const std::vector<int> path = PathJoints(model, link);
    if (static_cast<int>(path.size()) < model.num_joints()) ++checked_paths_shorter_than_tree;
    CalcForwardKinematics(model, X_WR, q, &full);
    CalcForwardKinematicsAlong(model, X_WR, q, path, &along);
    // The path ends at the link and starts at the root.
    if (!path.empty()) {
      ASSERT_EQ(model.joints()[path.back()].child_link, link);
      ASSERT_EQ(model.joints()[path.front()].parent_link, model.root_link());
    } else {
      ASSERT_EQ(link, model.root_link());
    }
    ASSERT_TRUE(full.X_WL[link].isApprox(along.X_WL[link], 1e-14)) << "trial " << trial;
    for (int j : path) {
      ASSERT_TRUE(full.axis_W[j].isApprox(along.axis_W[j], 1e-14)) << "trial " << trial;
      ASSERT_LT((full.p_WJ[j] - along.p_WJ[j]).norm(), 1e-14) << "trial " << trial;
      ASSERT_EQ(full.joint_value[j], along.joint_value[j]);
    }
    const Eigen::Isometry3d X_target = RandomPose(rng, 1.0);
    Eigen::MatrixXd dh_full(6, n), dh_along(6, n);
    const auto h_full = CalcPoseResidual(model, full, link, X_target, weights, dh_full);
    const auto h_along = CalcPoseResidual(model, along, link, X_target, weights, dh_along);
    ASSERT_TRUE(uamp::test::MatricesNear(h_full, h_along, 1e-13)) << "trial " << trial;
    ASSERT_TRUE(uamp::test::MatricesNear(dh_full, dh_along, 1e-13)) << "trial " << trial;
  }
  EXPECT_GT(checked_paths_shorter_than_tree, 500);  // the test sees real partial paths
}

TEST(Math, LogExpRoundTripIncludingNearPi) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10000; ++trial) {
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    axis.normalize();
    const double angle = (trial % 10 == 0) ? M_PI - 1e-7 * (trial % 7) : M_PI * std::abs(u(rng));
    const Eigen::Matrix3d R = ExpSO3(angle * axis);
    ASSERT_TRUE(uamp::test::MatricesNear(ExpSO3(LogSO3(R)), R, 1e-9)) << "angle " << angle;
  }
}

TEST(Math, RpyRoundTrip) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10000; ++trial) {
    const Eigen::Vector3d rpy(M_PI * u(rng), 0.49 * M_PI * u(rng), M_PI * u(rng));
    ASSERT_TRUE(uamp::test::MatricesNear(RpyFromRotation(RotationFromRpy(rpy)), rpy, 1e-9));
  }
}

TEST(Model, RejectsCyclesDuplicatesAndSecondParents) {
  Model model("bad");
  model.AddLink(Link{.name = "a"});
  model.AddLink(Link{.name = "b"});
  EXPECT_THROW(model.AddLink(Link{.name = "a"}), std::invalid_argument);
  Joint j;
  j.name = "ab";
  j.parent_link = 0;
  j.child_link = 1;
  model.AddJoint(j);
  j.name = "ba";
  j.parent_link = 1;
  j.child_link = 0;
  try {
    model.AddJoint(j);
    FAIL() << "a cycle was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("loop"), std::string::npos) << e.what();
  }
  model.AddLink(Link{.name = "c"});
  j.name = "ab2";
  j.parent_link = 2;
  j.child_link = 1;
  EXPECT_THROW(model.AddJoint(j), std::invalid_argument);
}

}  // namespace
}  // namespace uamp::planner
