#pragma once

/// @file
/// References for the controllers from the planner's timed trajectory (uamp/model/trajectory.h):
/// the VKC's virtual base joints [x y z roll pitch yaw] (R_WB = Rx(roll) Ry(pitch) Rz(yaw),
/// uamp/model/vkc.h) become the base pose, velocity and acceleration (VehicleReference), the arm joints
/// become q_r, q̇_r, q̈_r.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "uamp/control/vehicle_controller.h"
#include "uamp/control/platform.h"
#include "uamp/model/trajectory.h"

namespace uamp::control {

/// The base reference of virtual-base values q = [x y z roll pitch yaw] and their first and
/// second time derivatives: p = (x, y, z), R = Rx(roll) Ry(pitch) Rz(yaw), ω and ω̇ in the
/// reference body axes.
VehicleReference VehicleReferenceFromVirtualJoints(const Vector6d& q, const Vector6d& qd,
                                             const Vector6d& qdd);

/// Scratch memory of TrajectoryReference::Sample (one per loop).
struct TrajectoryReferenceWorkspace {
  Eigen::VectorXd q, qd, qdd;
};

class TrajectoryReference {
 public:
  /// Maps a trajectory whose variables are named (base_x … base_yaw and the platform's arm
  /// joints; other variables, e.g. the gripper or object joints, are ignored). Throws
  /// std::invalid_argument listing what is missing.
  TrajectoryReference(std::shared_ptr<const planner::Trajectory> trajectory,
                      const PlatformModel& platform);

  TrajectoryReferenceWorkspace MakeWorkspace() const;

  /// References at time t [s] (clamped to the trajectory's span). q_arm, v_arm, a_arm have
  /// num_arm_joints entries. Allocation-free.
  void Sample(double t, TrajectoryReferenceWorkspace* workspace, VehicleReference* base,
              Eigen::Ref<Eigen::VectorXd> q_arm, Eigen::Ref<Eigen::VectorXd> v_arm,
              Eigen::Ref<Eigen::VectorXd> a_arm) const;

  double duration() const { return trajectory_->duration(); }

 private:
  std::shared_ptr<const planner::Trajectory> trajectory_;
  std::array<int, 6> base_index_{};
  std::vector<int> arm_index_;
};

}  // namespace uamp::control
