#pragma once

/// @file
/// Validity of VKC configurations for one planning step: joint limits, collision with the safety
/// margin (collision.h) and, for closed chains, the chain residual. Thread-safe: OMPL calls it from
/// several threads at once; each call borrows a per-thread workspace from a pool. Never throws.

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "uamp/collision/collision.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {

/// Pairs of robot links that touch by design and are never checked: the links moved by the gripper
/// joint and by the joints that mimic it (the fingers close onto each other).
std::vector<AllowedPair> RobotAllowedPairs(const ChainRobot& robot);

class ConfigurationChecker {
 public:
  /// `world`'s moving model must be `vkc`'s model. `chain_tolerance` [m, rad]: the largest
  /// closed-chain residual component a valid configuration may have (ignored for open chains).
  ConfigurationChecker(std::shared_ptr<const Vkc> vkc, CollisionWorld world,
                       double chain_tolerance = 1e-4);
  ~ConfigurationChecker();
  ConfigurationChecker(const ConfigurationChecker&) = delete;
  ConfigurationChecker& operator=(const ConfigurationChecker&) = delete;

  const Vkc& vkc() const { return *vkc_; }
  const CollisionWorld& world() const { return world_; }

  /// Inside the limits, finite, chain closed (within tolerance) and collision-free with margin.
  bool IsValid(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Collision-free with margin and finite (limits and chain not checked).
  bool IsCollisionFree(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Smallest signed distance over checked pairs [m] (−∞ for a non-finite x).
  double Clearance(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Max-abs weighted closed-chain residual [m or rad]; 0 for open chains.
  double ChainError(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// A sentence that says why x is invalid ("" when it is valid), e.g.
  /// "joint 'arm_2' = 2.10 is outside its limits [-1.90, 1.90]" or
  /// "collision: arm_link_3 — pillar".
  std::string Explain(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  /// The pairs that made IsValid fail most often since construction (or ResetStatistics), most
  /// frequent first, as "a — b (N×)".
  std::vector<std::string> MostFrequentCollisions(int count) const;
  void ResetStatistics();
  std::int64_t num_checks() const { return checks_.load(); }

 private:
  struct Workspace;
  std::unique_ptr<Workspace> Acquire() const;
  void Release(std::unique_ptr<Workspace> w) const;
  void RecordCollision(const CollidingPair& pair) const;

  std::shared_ptr<const Vkc> vkc_;
  CollisionWorld world_;
  double chain_tolerance_;
  Eigen::VectorXd lower_, upper_;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<Workspace>> pool_;
  // (moving link, other body, other link) -> count
  mutable std::map<std::array<int, 3>, std::int64_t> collisions_;
  mutable std::atomic<std::int64_t> checks_{0};
};

}  // namespace uamp::planner
