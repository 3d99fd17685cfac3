#include "uamp/collision/checker.h"

#include <algorithm>
#include <cstdio>

namespace uamp::planner {

std::vector<AllowedPair> RobotAllowedPairs(const ChainRobot& robot) {
  std::vector<AllowedPair> pairs;
  if (robot.gripper_joint.empty() || !robot.model) return pairs;
  const Model& m = *robot.model;
  const auto gripper = m.FindJoint(robot.gripper_joint);
  if (!gripper) return pairs;
  std::vector<std::string> fingers;
  for (const Joint& j : m.joints()) {
    const bool driven = j.name == robot.gripper_joint ||
                        (j.mimic && j.mimic->source_joint == *gripper);
    if (driven && !m.link(j.child_link).collisions.empty()) {
      fingers.push_back(m.link(j.child_link).name);
    }
  }
  for (std::size_t a = 0; a < fingers.size(); ++a) {
    for (std::size_t b = a + 1; b < fingers.size(); ++b) pairs.push_back({fingers[a], fingers[b]});
  }
  return pairs;
}

struct ConfigurationChecker::Workspace {
  Workspace(const Model& model, const CollisionWorld& world)
      : kinematics(MakeKinematicsData(model)), collision(world) {}
  KinematicsData kinematics;
  CollisionWorkspace collision;
};

ConfigurationChecker::ConfigurationChecker(std::shared_ptr<const Vkc> vkc, CollisionWorld world,
                                           double chain_tolerance)
    : vkc_(std::move(vkc)),
      world_(std::move(world)),
      chain_tolerance_(chain_tolerance),
      lower_(vkc_->model().PositionLowerLimits()),
      upper_(vkc_->model().PositionUpperLimits()) {}

ConfigurationChecker::~ConfigurationChecker() = default;

std::unique_ptr<ConfigurationChecker::Workspace> ConfigurationChecker::Acquire() const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pool_.empty()) {
      std::unique_ptr<Workspace> w = std::move(pool_.back());
      pool_.pop_back();
      return w;
    }
  }
  return std::make_unique<Workspace>(vkc_->model(), world_);
}

void ConfigurationChecker::Release(std::unique_ptr<Workspace> w) const {
  std::lock_guard<std::mutex> lock(mutex_);
  pool_.push_back(std::move(w));
}

void ConfigurationChecker::RecordCollision(const CollidingPair& pair) const {
  std::lock_guard<std::mutex> lock(mutex_);
  ++collisions_[{pair.link_a, pair.b.body, pair.b.link}];
}

bool ConfigurationChecker::IsValid(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  ++checks_;
  if (x.size() != vkc_->num_positions() || !x.allFinite()) return false;
  if ((x.array() < lower_.array()).any() || (x.array() > upper_.array()).any()) return false;
  try {
    std::unique_ptr<Workspace> w = Acquire();
    CalcForwardKinematics(vkc_->model(), Eigen::Isometry3d::Identity(), x, &w->kinematics);
    bool valid = true;
    if (const auto& chain = vkc_->closed_chain()) {
      Eigen::MatrixXd none(0, 0);
      const auto h = CalcPoseResidual(vkc_->model(), w->kinematics, chain->link,
                                      chain->X_WB_fixed, chain->weights, none);
      valid = h.cwiseAbs().maxCoeff() <= chain_tolerance_;
    }
    CollidingPair pair;
    if (valid && InCollision(world_, w->kinematics.X_WL, &w->collision, &pair)) {
      valid = false;
      RecordCollision(pair);
    }
    Release(std::move(w));
    return valid;
  } catch (...) {
    // OMPL aborts if a validity checker throws: an unexpected failure is an invalid state.
    return false;
  }
}

bool ConfigurationChecker::IsCollisionFree(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != vkc_->num_positions() || !x.allFinite()) return false;
  try {
    std::unique_ptr<Workspace> w = Acquire();
    CalcForwardKinematics(vkc_->model(), Eigen::Isometry3d::Identity(), x, &w->kinematics);
    const bool free = !InCollision(world_, w->kinematics.X_WL, &w->collision);
    Release(std::move(w));
    return free;
  } catch (...) {
    return false;
  }
}

double ConfigurationChecker::Clearance(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != vkc_->num_positions() || !x.allFinite()) {
    return -std::numeric_limits<double>::infinity();
  }
  try {
    std::unique_ptr<Workspace> w = Acquire();
    CalcForwardKinematics(vkc_->model(), Eigen::Isometry3d::Identity(), x, &w->kinematics);
    const double d = MinDistance(world_, w->kinematics.X_WL, &w->collision);
    Release(std::move(w));
    return d;
  } catch (...) {
    return -std::numeric_limits<double>::infinity();
  }
}

double ConfigurationChecker::ChainError(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const auto& chain = vkc_->closed_chain();
  if (!chain) return 0.0;
  std::unique_ptr<Workspace> w = Acquire();
  CalcForwardKinematics(vkc_->model(), Eigen::Isometry3d::Identity(), x, &w->kinematics);
  Eigen::MatrixXd none(0, 0);
  const auto h = CalcPoseResidual(vkc_->model(), w->kinematics, chain->link, chain->X_WB_fixed,
                                  chain->weights, none);
  Release(std::move(w));
  return h.cwiseAbs().maxCoeff();
}

std::string ConfigurationChecker::Explain(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != vkc_->num_positions()) return "configuration has the wrong size";
  if (!x.allFinite()) return "configuration is not finite";
  const Model& model = vkc_->model();
  char buffer[256];
  for (int i = 0; i < x.size(); ++i) {
    if (x[i] < lower_[i] || x[i] > upper_[i]) {
      std::snprintf(buffer, sizeof(buffer), "joint '%s' = %.4g is outside its limits [%.4g, %.4g]",
                    model.joint(model.position_joint(i)).name.c_str(), x[i], lower_[i],
                    upper_[i]);
      return buffer;
    }
  }
  const double chain_error = ChainError(x);
  if (chain_error > chain_tolerance_) {
    std::snprintf(buffer, sizeof(buffer),
                  "the closed chain is open by %.3g (tolerance %.3g): the held object's base "
                  "would move",
                  chain_error, chain_tolerance_);
    return buffer;
  }
  std::unique_ptr<Workspace> w = Acquire();
  CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), x, &w->kinematics);
  CollidingPair pair;
  const bool colliding = InCollision(world_, w->kinematics.X_WL, &w->collision, &pair);
  Release(std::move(w));
  if (colliding) return "collision: " + DescribePair(world_, pair.link_a, pair.b);
  return "";
}

std::vector<std::string> ConfigurationChecker::MostFrequentCollisions(int count) const {
  std::vector<std::pair<std::int64_t, std::string>> sorted;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [pair, n] : collisions_) {
      sorted.emplace_back(n, DescribePair(world_, pair[0], CollisionLinkId{pair[1], pair[2]}));
    }
  }
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<std::string> out;
  for (int i = 0; i < count && i < static_cast<int>(sorted.size()); ++i) {
    out.push_back(sorted[i].second + " (" + std::to_string(sorted[i].first) + "x)");
  }
  return out;
}

void ConfigurationChecker::ResetStatistics() {
  std::lock_guard<std::mutex> lock(mutex_);
  collisions_.clear();
  checks_ = 0;
}

}  // namespace uamp::planner
