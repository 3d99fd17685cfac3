#pragma once

/// @file
/// The virtual kinematic chain (VKC): floating base, robot and held objects joined into one tree
/// rooted at a `world` link, whose movable joints are the decision variables of a planning step.
///
/// Construction (see shared notes vkc.md):
///  1. Virtual base: prismatic x, y, z then revolute about x, y, z ("base_roll", "base_pitch",
///     "base_yaw"), ending at the robot's root link. The three angles are *intrinsic* x-y-z Euler
///     angles, R_WB = Rx(roll) Ry(pitch) Rz(yaw) — singular at pitch ±π/2, which the default
///     pitch limit keeps out of reach. (Task documents use URDF's fixed-axis rpy instead;
///     BaseConfigurationFromPose converts.)
///  2. Robot: its tree; arm and gripper joints movable, every other joint (the passive gimbals)
///     locked: made fixed at its current value.
///  3. Attach: a fixed "virtual joint" from the tip link T (end-effector, or the previous held
///     object's link) to the grasped link L of the object, with X_TL measured at grasp time.
///  4. Kinematic inversion: the object's tree is re-rooted at L. A joint J (parent P, child C)
///     traversed from C to P becomes a joint from C to P with
///        X_PJ' = X_JC⁻¹,  axis' = axis,  q' = −q,  X_JC' = X_PJ⁻¹,  limits [−hi, −lo],
///     which reproduces X_CP(q') = X_PC(q)⁻¹ exactly, at every configuration (so the object may be
///     inverted while not at zero). No link frame moves, so visual, collision and inertial origins
///     are untouched; side branches keep their joints and hang off the same links.
///  5. Closed chain: for an articulated object whose base must stay put, the residual
///     h = W ⊙ PoseError(X_WB(x), X_WB_fixed) of its root link B (kinematics.h) is the constraint.
///
/// VKC link names: robot links keep their names; object links are "<object>/<link>"; the
/// virtual base links are "world", "base_x_link", "base_y_link", "base_z_link", "base_roll_link",
/// "base_pitch_link". Joints: "base_x" … "base_yaw", robot joint names, "<object>/<joint>", and
/// the attach joints "attach/<object>".

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uamp/model/kinematics.h"
#include "uamp/model/model.h"

namespace uamp::planner {

inline constexpr std::array<const char*, 6> kVirtualBaseJointNames = {
    "base_x", "base_y", "base_z", "base_roll", "base_pitch", "base_yaw"};

/// The robot as the VKC needs it: the model and which of its joints the planner may move.
struct ChainRobot {
  std::shared_ptr<const Model> model;
  std::string end_effector_link;        ///< e.g. "ee_link".
  std::string gripper_joint;            ///< e.g. "gripper"; may be empty.
  std::vector<std::string> arm_joints;  ///< Movable arm joints (besides the gripper).
};

/// Limits of the six virtual base joints [m, rad], in kVirtualBaseJointNames order.
struct BaseLimits {
  Eigen::Matrix<double, 6, 1> lower;
  Eigen::Matrix<double, 6, 1> upper;
  /// ±10 m translation; roll and yaw ±2π (so the vehicle can flip and turn without hitting a
  /// bound); pitch ±1.4 rad (80°), clear of the Euler singularity at ±π/2. A task's chains use
  /// TaskBaseLimits (workspace.h) instead: the task's workspace and angle ranges centred on its
  /// start.
  static BaseLimits Default();
};

/// One object held at the chain's tip.
struct Attachment {
  std::string object_name;
  std::shared_ptr<const Model> model;  ///< The object's own tree (root = its base B).
  int grasped_link = -1;               ///< L, a link index in `model`.
  /// VKC link the object hangs from; empty = the robot's end-effector link.
  std::string attach_to;
  Eigen::Isometry3d X_TL = Eigen::Isometry3d::Identity();  ///< L in the tip frame T.
  Eigen::VectorXd q;  ///< The object's current joint values (its own q order).
  /// Object joints the chain may move. Joints on the path from L to B are inverted; a movable
  /// joint off that path is rejected. Every other joint is locked at its current value.
  std::vector<std::string> movable_joints;
  /// When set, the object's base B must stay at X_WB_fixed (articulated objects).
  std::optional<Eigen::Isometry3d> X_WB_fixed;
  /// Per-axis weights of the closed-chain residual [x y z, rx ry rz] (1 = constrained).
  Eigen::Matrix<double, 6, 1> chain_weights = Eigen::Matrix<double, 6, 1>::Ones();
};

/// Where a VKC configuration variable comes from.
struct VkcVariable {
  enum class Source { kBase, kRobot, kObject };
  Source source = Source::kBase;
  int attachment = -1;  ///< Index in the attachment list (kObject).
  int source_joint = -1;  ///< Joint index in the robot's or the object's model (kRobot, kObject).
  /// Index in the source's configuration vector: 0..5 for the base, else the joint's q_index in
  /// the robot's or the object's model.
  int source_q = -1;
  /// x = sign · q_source (−1 for inverted object joints); base variables: 1.
  double sign = 1.0;
};

/// Where a VKC link comes from.
struct VkcLink {
  enum class Source { kVirtual, kRobot, kObject };
  Source source = Source::kVirtual;
  int attachment = -1;   ///< kObject.
  int source_link = -1;  ///< Link index in the robot's or the object's model.
};

/// The closed-chain constraint of the last articulated attachment.
struct ClosedChain {
  int link = -1;  ///< VKC link index of the object's base B.
  Eigen::Isometry3d X_WB_fixed = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();
};

/// A built chain. Immutable; share freely between threads (each thread its own KinematicsData).
class Vkc {
 public:
  /// Builds the chain for the robot at joint values `robot_q` (the robot model's q order, used
  /// for the locked joints) holding `attachments` (a stack: each hangs from the previous one's
  /// link, or from `attach_to`). With `hold_gripper` the gripper stays a chain variable but its
  /// limits shrink to its current value (it keeps its grip while the chain moves); so do the
  /// limits of every robot joint named in `frozen_joints` (the decoupled baseline moves the base
  /// with the arm frozen). Throws
  /// std::invalid_argument for unknown names, a movable
  /// object joint off the inverted path, or a closed chain on an attachment that is not last.
  static Vkc Build(const ChainRobot& robot, const Eigen::Ref<const Eigen::VectorXd>& robot_q,
                   const std::vector<Attachment>& attachments,
                   const BaseLimits& base_limits = BaseLimits::Default(),
                   bool hold_gripper = false,
                   const std::vector<std::string>& frozen_joints = {});

  const Model& model() const { return *model_; }
  std::shared_ptr<const Model> shared_model() const { return model_; }
  int num_positions() const { return model_->num_positions(); }
  const std::vector<VkcVariable>& variables() const { return variables_; }
  const std::vector<VkcLink>& links() const { return links_; }
  /// VKC link index of the robot's end-effector link.
  int end_effector_link() const { return end_effector_link_; }
  /// VKC link index of the robot's root (the vehicle's body frame).
  int base_link() const { return base_link_; }
  /// VKC link index of the chain's tip: the last attachment's grasped link, else the end-effector.
  int tip_link() const { return tip_link_; }
  const std::optional<ClosedChain>& closed_chain() const { return closed_chain_; }
  /// VKC link index of a held object's link (by the object's own link index).
  int ObjectLink(int attachment, int object_link) const;
  /// VKC configuration-variable indices that belong to the robot arm and gripper, to the base, and
  /// to held objects.
  const std::vector<int>& base_variables() const { return base_variables_; }
  const std::vector<int>& robot_variables() const { return robot_variables_; }
  const std::vector<int>& object_variables() const { return object_variables_; }

  /// The VKC configuration of a world state: base pose, robot joint values (robot q order) and
  /// every attachment's object joint values (each in its own q order). The base's roll and yaw
  /// are unwrapped nearest to `base_angles_near` [roll, pitch, yaw] (BaseConfigurationFromPose).
  Eigen::VectorXd ToConfiguration(
      const Eigen::Isometry3d& X_W_base, const Eigen::Ref<const Eigen::VectorXd>& robot_q,
      const std::vector<Eigen::VectorXd>& object_q,
      const Eigen::Vector3d& base_angles_near = Eigen::Vector3d::Zero()) const;
  /// Writes the robot's and the objects' joint values that `x` sets (others are left as they are).
  void FromConfiguration(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd* robot_q,
                         std::vector<Eigen::VectorXd>* object_q) const;

 private:
  std::shared_ptr<Model> model_;
  std::vector<VkcVariable> variables_;
  std::vector<VkcLink> links_;
  std::vector<std::vector<int>> object_link_index_;  // [attachment][object link] -> VKC link
  int end_effector_link_ = -1;
  int base_link_ = -1;
  int tip_link_ = -1;
  std::optional<ClosedChain> closed_chain_;
  std::vector<int> base_variables_, robot_variables_, object_variables_;
};

/// Virtual-base configuration [x y z roll pitch yaw] (intrinsic x-y-z Euler angles) of a pose.
/// Roll and yaw are unwrapped to be nearest to `near` (a previous configuration), so a path
/// never jumps by 2π. Pitch is in [−π/2, π/2].
Eigen::Matrix<double, 6, 1> BaseConfigurationFromPose(
    const Eigen::Isometry3d& X_WB,
    const Eigen::Matrix<double, 6, 1>& near = Eigen::Matrix<double, 6, 1>::Zero());

/// The pose of a virtual-base configuration: Trans(x, y, z) · Rx(roll) · Ry(pitch) · Rz(yaw).
Eigen::Isometry3d PoseFromBaseConfiguration(const Eigen::Ref<const Eigen::VectorXd>& base);

}  // namespace uamp::planner
