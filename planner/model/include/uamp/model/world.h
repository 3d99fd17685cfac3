#pragma once

/// @file
/// The world state a sequence of steps acts on: the robot (base pose and joint values), every scene
/// object (pose, joint values, parent), and the stack of held objects. Each step starts from the
/// state the previous one left.
///
/// Object poses form a tree: an object's root sits at X_P_root in its parent frame P, which is the
/// world or a link of another object (a toy placed in a drawer moves with the drawer). A held
/// object is parented to the world and its pose is kept in step with the robot.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uamp/model/kinematics.h"
#include "uamp/model/model.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {

struct ObjectState {
  std::string name;
  std::shared_ptr<const Model> model;  ///< Primitives are one-link models.
  Eigen::VectorXd q;                   ///< Joint values, the model's q order.
  int parent_object = -1;              ///< -1: the world.
  int parent_link = -1;                ///< Link of the parent object (when parent_object ≥ 0).
  Eigen::Isometry3d X_P_root = Eigen::Isometry3d::Identity();  ///< Root in the parent frame.
  bool movable = false;  ///< Can be picked up (free objects) or operated (articulated ones).
};

/// One held object: its grasped link L is fixed to the tip frame T at X_TL.
struct HeldObject {
  int object = -1;
  int grasped_link = -1;
  Eigen::Isometry3d X_TL = Eigen::Isometry3d::Identity();
  std::string attach_to;  ///< VKC link it hangs from; empty = end-effector or previous held link.
};

struct WorldState {
  Eigen::Isometry3d X_W_base = Eigen::Isometry3d::Identity();  ///< Vehicle body frame in world.
  /// The base's roll, pitch and yaw [rad] as last planned. X_W_base fixes them only up to whole
  /// turns; CurrentConfiguration unwraps the base angles nearest to these, so a task's base
  /// angles run on continuously from segment to segment and step to step (a step never starts a
  /// whole turn away from where the previous one ended). ApplyConfiguration keeps them.
  Eigen::Vector3d base_angles = Eigen::Vector3d::Zero();
  /// The virtual base's limits: where the base may go in this task (TaskBaseLimits, workspace.h).
  BaseLimits base_limits = BaseLimits::Default();
  Eigen::VectorXd robot_q;                                      ///< Robot model's q order.
  std::vector<ObjectState> objects;
  std::vector<HeldObject> held;  ///< A stack: the last one is at the chain's tip.

  /// Index of the object called `name`, or -1.
  int FindObject(const std::string& name) const;
  bool IsHeld(int object) const;
};

/// World pose of an object's root, following its parents.
Eigen::Isometry3d ObjectRootPose(const WorldState& world, int object);

/// World poses of every link of an object into `data` (made for the object's model).
void CalcObjectLinkPoses(const WorldState& world, int object, KinematicsData* data);

/// Options for the chain of one step.
struct ChainOptions {
  /// Joints of the last held object that the step may move (they are inverted); empty: none.
  std::vector<std::string> movable_object_joints;
  /// Close the chain at the last held object's base (it must stay where it is).
  bool closed_chain = false;
  Eigen::Matrix<double, 6, 1> chain_weights = Eigen::Matrix<double, 6, 1>::Ones();
  /// The virtual base's limits; unset: the world's (WorldState::base_limits).
  std::optional<BaseLimits> base_limits;
  /// Robot joints whose range shrinks to their current value (Vkc::Build's frozen_joints).
  std::vector<std::string> frozen_robot_joints;
};

/// The VKC of the world's robot and held objects. While something is held the gripper's range is
/// its current value (Vkc::Build's hold_gripper).
Vkc BuildVkc(const WorldState& world, const ChainRobot& robot, const ChainOptions& options = {});

/// The VKC configuration of the world's current state.
Eigen::VectorXd CurrentConfiguration(const WorldState& world, const Vkc& vkc);

/// Writes a VKC configuration back: base pose, robot and held-object joint values, and the held
/// objects' root poses (from the chain's forward kinematics).
void ApplyConfiguration(const Vkc& vkc, const Eigen::Ref<const Eigen::VectorXd>& x,
                        WorldState* world);

/// Grasps link `link` of `object` where it is now: pushes it on the held stack with X_TL measured
/// from the current poses, and re-parents it to the world (keeping its pose). Throws
/// std::invalid_argument if the object is already held.
void Grasp(const ChainRobot& robot, int object, int link, WorldState* world,
           const std::string& attach_to = "");

/// Releases the top of the held stack and re-parents it to the world (`parent_object` = -1) or to
/// link `parent_link` of `parent_object`, keeping its world pose. Throws std::invalid_argument if
/// nothing is held, or the new parent is the object itself or one of its descendants.
void Release(int parent_object, int parent_link, WorldState* world);

}  // namespace uamp::planner
