#pragma once

/// @file
/// The project's own multibody model: a kinematic tree of links joined by joints, with inertia and
/// visual/collision geometry. URDF files are imported into it (urdf.h); the virtual kinematic chain
/// (vkc.h) is one of these trees too; the controller and the simulator read robots from it.
///
/// Frames: every link L has a frame; a joint J between parent link P and child link C has
///   X_PC(q) = X_PJ · M(q) · X_JC,
/// where M(q) is a rotation by q about `axis_J` (revolute, continuous) or a translation `axis_J`·q
/// (prismatic), and X_JC is the identity for joints read from URDF. A non-identity X_JC is what a
/// kinematically inverted joint carries (see vkc.h), so inversion never moves any link frame.
/// Units: SI, radians.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace uamp::planner {

/// A triangle mesh, vertices in the geometry's own frame with the scale already applied.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

enum class GeometryType { kBox, kCylinder, kSphere, kCapsule, kMesh };

/// A geometric primitive or a mesh, in its frame G. Cylinders and capsules run along G's z axis,
/// centred at G's origin.
struct Geometry {
  GeometryType type = GeometryType::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  ///< Full extents [m] (box).
  double radius = 0.0;                                 ///< [m] (cylinder, sphere, capsule).
  double length = 0.0;  ///< [m] (cylinder, capsule: length of the straight part).
  std::string mesh_file;                       ///< Resolved absolute path (mesh).
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  /// The loaded mesh (scale applied). Null when the file could not be loaded; the importer warned.
  std::shared_ptr<const TriangleMesh> mesh;
  /// Convex pieces of the mesh (one hull per mesh piece), for signed distance. May be empty.
  std::vector<std::shared_ptr<const TriangleMesh>> convex_pieces;
};

/// A geometry placed on a link: X_LG is the geometry frame G in the link frame L.
struct Shape {
  std::string name;
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  Geometry geometry;
};

/// Mass properties of a link. The inertia is about the centre of mass Cm, expressed in the link
/// frame's axes (a URDF inertial rotation is already applied).
struct Inertial {
  double mass = 0.0;                                    ///< [kg]
  Eigen::Vector3d p_LCm = Eigen::Vector3d::Zero();      ///< [m] centre of mass in L.
  Eigen::Matrix3d I_Cm_L = Eigen::Matrix3d::Zero();     ///< [kg·m²] about Cm, L's axes.
};

struct Link {
  std::string name;
  Inertial inertial;
  std::vector<Shape> visuals;
  std::vector<Shape> collisions;
  int parent_joint = -1;          ///< Index of the joint whose child this is; -1 for the root.
  std::vector<int> child_joints;  ///< Indices of the joints whose parent this is.
};

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

/// Returns "fixed", "revolute", "continuous" or "prismatic".
const char* JointTypeName(JointType type);

struct JointLimits {
  double lower = 0.0;     ///< [rad or m]; −∞ for continuous joints.
  double upper = 0.0;     ///< [rad or m]; +∞ for continuous joints.
  double velocity = 0.0;  ///< [rad/s or m/s]; 0 = not given.
  double effort = 0.0;    ///< [N·m or N]; 0 = not given.
};

/// q_this = multiplier · q_source + offset.
struct Mimic {
  int source_joint = -1;
  double multiplier = 1.0;
  double offset = 0.0;
};

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< Joint frame J in parent P.
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();       ///< Unit axis in J.
  Eigen::Isometry3d X_JC = Eigen::Isometry3d::Identity();  ///< Child C in the moved J.
  JointLimits limits;
  double damping = 0.0;   ///< [N·m·s/rad or N·s/m] (URDF dynamics), used by the simulator.
  double friction = 0.0;  ///< [N·m or N] (URDF dynamics), used by the simulator.
  /// Passive joints (the thrust generators' gimbals) are locked when planning and free in the
  /// simulator.
  bool passive = false;
  std::optional<Mimic> mimic;
  /// Index in the configuration vector q, or -1 for fixed and mimic joints. Set by Model::Finalize.
  int q_index = -1;
};

/// Pose of a joint's child relative to its parent for joint value q (the mimic rule is not applied
/// here: pass the joint's own value).
Eigen::Isometry3d JointTransform(const Joint& joint, double q);

/// A kinematic tree. Build it with AddLink/AddJoint, then call Finalize() once; after that it is
/// immutable and safe to share between threads.
class Model {
 public:
  explicit Model(std::string name = "") : name_(std::move(name)) {}

  /// Adds a link and returns its index. Throws std::invalid_argument on a duplicate name.
  int AddLink(Link link);
  /// Adds a joint between existing links and returns its index. Throws std::invalid_argument on a
  /// duplicate name, unknown link indices, a child that already has a parent, or a cycle.
  int AddJoint(Joint joint);
  /// Checks the tree (one root, every link reachable), orders the joints parents first, assigns
  /// q indices (in that order) and precomputes each link's supporting joints. Throws
  /// std::invalid_argument naming the problem.
  void Finalize();
  bool finalized() const { return finalized_; }

  const std::string& name() const { return name_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  Link& mutable_link(int index) { return links_.at(index); }
  Joint& mutable_joint(int index) { return joints_.at(index); }
  const Link& link(int index) const { return links_.at(index); }
  const Joint& joint(int index) const { return joints_.at(index); }
  int num_links() const { return static_cast<int>(links_.size()); }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int root_link() const { return root_link_; }

  /// Number of configuration variables (joints that are neither fixed nor mimic).
  int num_positions() const { return num_positions_; }
  /// Joint index of configuration variable i.
  int position_joint(int i) const { return position_joints_.at(i); }
  /// Names of the configuration variables, in q order.
  std::vector<std::string> PositionNames() const;
  Eigen::VectorXd PositionLowerLimits() const;
  Eigen::VectorXd PositionUpperLimits() const;
  /// 0 clamped into every joint's limits.
  Eigen::VectorXd HomePositions() const;

  std::optional<int> FindLink(const std::string& name) const;
  std::optional<int> FindJoint(const std::string& name) const;

  /// Joints in topological order (every joint after the joint of its parent link).
  const std::vector<int>& joint_order() const { return joint_order_; }
  /// The non-fixed joints on the path from the root to `link`, root first. Fixed joints excluded.
  const std::vector<int>& supporting_joints(int link) const { return supporting_.at(link); }
  /// Is `ancestor` on the path from the root to `link` (or `link` itself)?
  bool IsAncestorOrSelf(int ancestor, int link) const;
  /// Joints on the path from link `from` up to link `to`, where `to` must be an ancestor of `from`;
  /// ordered from `from` upwards. Includes fixed joints.
  std::vector<int> PathToAncestor(int from, int to) const;

  /// Sum of every link's mass [kg].
  double TotalMass() const;

 private:
  void RequireMutable() const;

  std::string name_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  bool finalized_ = false;
  int root_link_ = -1;
  int num_positions_ = 0;
  std::vector<int> position_joints_;
  std::vector<int> joint_order_;
  std::vector<std::vector<int>> supporting_;
  std::vector<int> depth_;
};

}  // namespace uamp::planner
