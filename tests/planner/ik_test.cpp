// Whole-chain IK converges to reachable targets, respects limits and fixed variables.

#include "uamp/model/ik.h"

#include <gtest/gtest.h>

#include <random>

#include "random_models.h"
#include "test_util.h"

namespace uamp::planner {
namespace {

using test::RandomConfiguration;
using test::RandomTree;

// A 6-DoF-plus chain: a floating-base-like prefix (3 prismatic, 3 revolute) then a random tree.
Model ReachableModel(std::mt19937& rng) {
  Model model("ik");
  const char* names[] = {"px", "py", "pz", "rx", "ry", "rz"};
  int parent = model.AddLink(Link{.name = "world"});
  for (int i = 0; i < 6; ++i) {
    const int child = model.AddLink(Link{.name = std::string("v") + names[i]});
    Joint j;
    j.name = names[i];
    j.type = i < 3 ? JointType::kPrismatic : JointType::kRevolute;
    j.axis_J = Eigen::Vector3d::Unit(i % 3);
    j.parent_link = parent;
    j.child_link = child;
    j.limits = {-3, 3, 1, 1};
    if (i == 4) j.limits = {-1.4, 1.4, 1, 1};
    model.AddJoint(j);
    parent = child;
  }
  const Model tail = RandomTree(rng, 5, {.with_mimic = false, .prefix = "t"});
  std::vector<int> map(tail.num_links());
  for (int l = 0; l < tail.num_links(); ++l) map[l] = model.AddLink(Link{.name = tail.link(l).name});
  Joint attach;
  attach.name = "attach";
  attach.parent_link = parent;
  attach.child_link = map[0];
  model.AddJoint(attach);
  for (const Joint& j : tail.joints()) {
    Joint copy = j;
    copy.parent_link = map[j.parent_link];
    copy.child_link = map[j.child_link];
    model.AddJoint(copy);
  }
  model.Finalize();
  return model;
}

TEST(Ik, ConvergesToReachablePoseTargetsWithinLimits) {
  std::mt19937 rng(17);
  int converged = 0;
  const int trials = 1000;
  for (int trial = 0; trial < trials; ++trial) {
    const Model model = ReachableModel(rng);
    IkWorkspace w(model);
    const Eigen::VectorXd x_true = RandomConfiguration(rng, model);
    CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), x_true, &w.kinematics);
    const int link = model.num_links() - 1;
    const PoseTarget target{link, w.kinematics.X_WL[link]};
    Eigen::VectorXd x = x_true + 0.3 * Eigen::VectorXd::Random(model.num_positions());
    const IkResult result = SolveIk(model, {target}, {}, {}, &x, &w);
    converged += result.converged;
    ASSERT_TRUE((x.array() >= model.PositionLowerLimits().array()).all());
    ASSERT_TRUE((x.array() <= model.PositionUpperLimits().array()).all());
    if (result.converged) {
      CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), x, &w.kinematics);
      ASSERT_TRUE(uamp::test::MatricesNear(w.kinematics.X_WL[link].matrix(),
                                           target.X_W_target.matrix(), 1e-6));
    }
  }
  // Full-pose targets for a chain with a free-flying prefix: nearly always solvable from nearby.
  EXPECT_GE(converged, trials * 95 / 100) << converged << " of " << trials;
}

TEST(Ik, FixedVariablesDoNotMove) {
  std::mt19937 rng(4);
  const Model model = ReachableModel(rng);
  IkWorkspace w(model);
  const Eigen::VectorXd x_true = RandomConfiguration(rng, model);
  CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), x_true, &w.kinematics);
  const int link = model.num_links() - 1;
  Eigen::Matrix<double, 6, 1> position_only;
  position_only << 1, 1, 1, 0, 0, 0;
  const PoseTarget target{link, w.kinematics.X_WL[link], position_only};
  std::vector<bool> fixed(model.num_positions(), false);
  fixed[0] = fixed[7] = true;
  Eigen::VectorXd x = x_true + 0.2 * Eigen::VectorXd::Random(model.num_positions());
  const Eigen::VectorXd start = x;
  const IkResult result = SolveIk(model, {target}, fixed, {}, &x, &w);
  EXPECT_TRUE(result.converged) << result.residual;
  EXPECT_EQ(x[0], start[0]);
  EXPECT_EQ(x[7], start[7]);
}

}  // namespace
}  // namespace uamp::planner
