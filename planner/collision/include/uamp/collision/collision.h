#pragma once

/// @file
/// The collision world of one planning step, on FCL 0.7.
///
/// A world holds one *moving* model (the VKC: its link poses change with every query) and any
/// number of *static* bodies (scene objects at their current joint values, or primitives), which
/// change only between planning steps. It is built once and is then immutable: share it freely
/// between threads, each thread with its own CollisionWorkspace.
///
/// Geometry. Every collision Shape of a link takes part. Yes/no collision: boxes, spheres,
/// capsules and cylinders are FCL primitives, meshes exact triangle meshes (BVHModel<OBBRSS>).
/// Signed distance (penetration depth, witness points, normals) works on convex pieces: the
/// primitives themselves, except cylinders, which become a circumscribed prism of
/// `CollisionWorldOptions::cylinder_sides` sides (FCL 0.7's cylinder pairs are unreliable), and
/// for meshes the hulls of their `Geometry::convex_pieces` (Qhull), or of the whole mesh when the
/// importer gave none. Hulls contain their mesh piece, so signed distances to meshes are never
/// larger than the true ones. Exact meshes are surfaces: a body wholly inside a closed mesh
/// without touching a triangle is not a yes/no collision.
///
/// How distances are computed (collision_narrow.cpp has the reasons): a sphere is a point and a
/// capsule a segment grown by a radius, so sd = sd(cores) − r_A − r_B exactly. Point/segment
/// pairs and point–box have closed forms; other separated cores take FCL's GJK distance, whose
/// witness points are then polished (exactly, for points, segments and boxes); overlapping cores
/// take the separating-axis theorem, exact for polytopes. FCL's EPA is never used: it aborts the
/// process (a failed assertion in Debian's libfcl) on nearly touching polytopes. Box–box yes/no
/// tests are the separating-axis test itself, as in FCL. Distances are exact to rounding for
/// primitive pairs; gradients from them match central differences to ~1e-9.
///
/// Speed (bench/planner/collision_benchmark.cpp, bench/RESULTS.md): bounding spheres per link and
/// per shape, AABBs of static shapes, oriented boxes, then the exact test; shape poses are
/// computed only for pairs that survive. Static-static pairs are never looked at.
///
/// Names. Every link in a world has a *qualified name*: a moving link's own name in the moving
/// Model (VKC object links are already "<object>/<link>", e.g. "cabinet/door_handle"); a static
/// link "<body>/<link>" (a static body's link with an empty name is just "<body>"). So a scene
/// object's links are named alike whether it is static or held in the VKC: the cabinet's root
/// link "cabinet" is "cabinet/cabinet", its door "cabinet/door". Allowed pairs
/// are given as glob patterns over qualified names ('*' any run of characters, '/' included;
/// '?' one character): {"gen*_rotor", "gen*_gimbal"}, {"*finger*", "cabinet/door_handle"},
/// {"cabinet/door_handle", "cabinet/*"}.
///
/// Allowed-collision matrix. These pairs are never checked:
///  - static against static;
///  - moving links in the same rigid body: joined by a chain of fixed joints (and, when
///    `passive_joints_rigid`, passive joints, which are locked while planning);
///  - adjacent moving links: a link and its nearest ancestor with geometry (links without
///    geometry in between, such as gimbals or ee_link, are skipped: MoveIt's rule);
///  - moving links whose geometry overlaps at the reference configuration (as MoveIt's setup
///    assistant does), when `allow_overlaps_at_reference`;
///  - the explicitly allowed pairs (moving-moving and moving-static), by name pattern.
/// CollisionWorld::WhyAllowed tells which rule skipped a pair.
///
/// Safety margin. InCollision counts any non-allowed pair closer than `safety_margin` as a
/// collision. MinDistance and SignedDistances report true (signed) distances; the margin is the
/// caller's business there.
///
/// Failures. Every FCL call is wrapped. A failed or implausible yes/no test counts as a collision;
/// a failed signed distance falls back to a bound that is never larger than the true distance
/// (status kFallback). Queries never throw.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uamp/model/kinematics.h"
#include "uamp/model/model.h"

namespace uamp::planner {

namespace detail {
struct CollisionWorldData;
struct CollisionWorkspaceData;
}  // namespace detail

/// One link of a static body: its pose in the world and its collision shapes (X_LG in L).
struct StaticLink {
  std::string name;
  Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
  std::vector<Shape> collisions;
};

/// A body that does not move during a planning step.
struct StaticBody {
  std::string name;
  std::vector<StaticLink> links;
};

/// A scene object given as a Model with every link's pose X_WL (size num_links, e.g.
/// KinematicsData::X_WL). Links without collision shapes are left out. Throws
/// std::invalid_argument when the sizes do not match.
StaticBody MakeStaticBody(std::string name, const Model& model,
                          const std::vector<Eigen::Isometry3d>& X_WL);

/// A scene object given as a (finalized) Model with its root at X_WR and joint values q (size
/// num_positions). Throws std::invalid_argument when q has the wrong size.
StaticBody MakeStaticBody(std::string name, const Model& model, const Eigen::Isometry3d& X_WR,
                          const Eigen::Ref<const Eigen::VectorXd>& q);

/// A single geometry with frame G at X_WG; its one link has an empty name, so its qualified name
/// is `name`.
StaticBody MakeStaticBody(std::string name, const Geometry& geometry,
                          const Eigen::Isometry3d& X_WG);

/// Two glob patterns over qualified link names (see the file comment); order does not matter.
struct AllowedPair {
  std::string first;
  std::string second;
};

struct CollisionWorldOptions {
  /// [m] InCollision reports any checked pair closer than this. ≥ 0.
  double safety_margin = 0.0;
  /// Pairs never checked, by name pattern. A pattern that matches no link of the world is an
  /// error (it is almost always a typo).
  std::vector<AllowedPair> allowed_pairs;
  /// Treat passive joints (Joint::passive) like fixed ones when finding rigid bodies.
  bool passive_joints_rigid = true;
  /// Allow moving-moving pairs that overlap (distance ≤ 0) at `reference_positions`.
  bool allow_overlaps_at_reference = true;
  /// Configuration of the moving model for the overlap rule; empty = Model::HomePositions().
  Eigen::VectorXd reference_positions;
  /// Check moving links against each other (self-collision) at all.
  bool self_collision = true;
  /// Sides of the prism that stands in for a cylinder in signed distance (≥ 6). The prism is
  /// circumscribed: its distances are at most radius·(1/cos(π/sides) − 1) smaller than the
  /// cylinder's (1.9 % of the radius at 16).
  int cylinder_sides = 16;
};

/// Refers to one link of a world: a link of the moving model (body == kMovingBody, link = its
/// index in the moving Model) or link `link` of static body `body` (indices into the StaticBody
/// list and its `links`).
struct CollisionLinkId {
  static constexpr int kMovingBody = -1;
  int body = kMovingBody;
  int link = -1;
  bool is_moving() const { return body == kMovingBody; }
  friend bool operator==(const CollisionLinkId&, const CollisionLinkId&) = default;
};

/// Why a pair is skipped (CollisionWorld::WhyAllowed).
enum class AllowedReason {
  kStaticPair,          ///< Both links static.
  kSameLink,            ///< A link against itself.
  kSameRigidBody,       ///< Joined by fixed (or locked passive) joints only.
  kAdjacent,            ///< A link and its nearest ancestor with geometry.
  kOverlapAtReference,  ///< Overlapping at the reference configuration.
  kExplicit,            ///< Matched an AllowedPair.
  kNoGeometry,          ///< One of the links has no collision shape.
  kSelfCollisionOff,    ///< Moving-moving pair while CollisionWorldOptions::self_collision is off.
};
const char* AllowedReasonName(AllowedReason reason);

enum class DistanceStatus {
  kOk,  ///< FCL's signed distance, witness points and a normal from them.
  /// The distance is valid, but the normal is an estimate: the witness points (nearly) coincide
  /// (touching, or crossing capsule axes) or FCL's witness points disagree with its distance
  /// (parallel features of convex pieces). The estimate comes from the witness points' direction,
  /// a box's face normal, or the bounding-sphere centres; p_WA − p_WB = distance · n_W still holds.
  kApproximateNormal,
  /// FCL failed (threw, or returned an implausible result) on this pair: the distance is a lower
  /// bound from bounding spheres, the normal and witness points lie on the line between their
  /// centres.
  kFallback,
};

/// The signed distance between a moving link A and another link B (static, or moving for
/// self-collision), between one convex piece of each.
///   distance = n_Wᵀ (p_WA − p_WB), |p_WA − p_WB| = |distance|,
/// negative when penetrating (−depth). n_W is the unit normal pointing from B to A: moving A
/// along n_W increases the distance. p_WA is A's witness point (in penetration: A's point deepest
/// inside B), p_WB B's, both in world coordinates [m].
struct DistancePair {
  int link_a = -1;  ///< Moving link index of A.
  CollisionLinkId b;
  int shape_a = -1;  ///< Index into A's Link::collisions.
  int shape_b = -1;  ///< Index into B's collisions (Link::collisions or StaticLink::collisions).
  int piece_a = 0;   ///< Convex piece of a mesh shape (0 for primitives).
  int piece_b = 0;
  double distance = std::numeric_limits<double>::infinity();  ///< [m]
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();
  DistanceStatus status = DistanceStatus::kOk;
};

/// How SignedDistances groups its output.
enum class DistancePairing {
  kClosestPerLinkPair,  ///< One entry per (link A, link B): the closest of their piece pairs.
  kEveryPiecePair,      ///< One entry per (piece of A, piece of B).
};

/// The immutable collision world of one planning step. Cheap to copy (shared immutable data).
/// Thread-safe: any number of threads may query one world, each with its own workspace.
class CollisionWorld {
 public:
  /// Builds the world: converts every shape to FCL geometry (meshes hulled when they carry no
  /// convex pieces), resolves the allowed-collision matrix and precomputes bounding volumes.
  /// `moving` must be finalized. Throws std::invalid_argument for a negative margin, fewer than 6
  /// cylinder sides, a reference configuration of the wrong size, duplicate qualified names, an
  /// allowed-pair pattern that matches no link, or a degenerate shape (non-positive size, a mesh
  /// without triangles); the message names the link and shape.
  CollisionWorld(std::shared_ptr<const Model> moving, std::vector<StaticBody> statics,
                 CollisionWorldOptions options = {});

  const Model& moving_model() const;
  const std::vector<StaticBody>& static_bodies() const;
  const CollisionWorldOptions& options() const;
  double safety_margin() const;

  /// Qualified name of a link (see the file comment).
  std::string QualifiedName(const CollisionLinkId& id) const;
  /// The link with this qualified name, if any.
  std::optional<CollisionLinkId> FindLink(const std::string& qualified_name) const;
  /// Why the pair (a, b) is never checked, or nothing when it is checked.
  std::optional<AllowedReason> WhyAllowed(const CollisionLinkId& a, const CollisionLinkId& b) const;
  /// The same by qualified names; throws std::invalid_argument for an unknown name.
  std::optional<AllowedReason> WhyAllowed(const std::string& a, const std::string& b) const;

  /// Number of link pairs checked per query (moving-static and moving-moving).
  int num_checked_pairs() const;
  /// Things worth knowing that are not errors (e.g. a mesh shape whose file did not load and that
  /// is therefore left out).
  const std::vector<std::string>& warnings() const;

  const detail::CollisionWorldData& data() const { return *data_; }

 private:
  friend class CollisionWorkspace;
  std::shared_ptr<const detail::CollisionWorldData> data_;
};

/// Counters of one workspace (since construction or the last ResetStats).
struct CollisionStats {
  std::int64_t queries = 0;
  std::int64_t box_tests = 0;          ///< Oriented-box (separating-axis) prefilter tests.
  std::int64_t narrowphase_calls = 0;  ///< FCL collide/distance calls.
  std::int64_t fcl_failures = 0;       ///< FCL calls that threw or returned garbage.
  std::int64_t nonfinite_poses = 0;    ///< Queries given a non-finite link pose.
};

/// Per-thread scratch space of a world: cached shape poses, FCL requests and results. Create one
/// per thread; it keeps the world's data alive. Not thread-safe itself.
class CollisionWorkspace {
 public:
  explicit CollisionWorkspace(const CollisionWorld& world);
  ~CollisionWorkspace();
  CollisionWorkspace(CollisionWorkspace&&) noexcept;
  CollisionWorkspace& operator=(CollisionWorkspace&&) noexcept;
  CollisionWorkspace(const CollisionWorkspace&) = delete;
  CollisionWorkspace& operator=(const CollisionWorkspace&) = delete;

  const CollisionStats& stats() const;
  void ResetStats();

  detail::CollisionWorkspaceData& data() { return *data_; }

 private:
  std::unique_ptr<detail::CollisionWorkspaceData> data_;
};

/// A pair found in collision by InCollision.
struct CollidingPair {
  int link_a = -1;
  CollisionLinkId b;
};

/// Is any checked pair closer than the world's safety margin, with the moving model's links at
/// X_WL (size moving_model().num_links(), e.g. KinematicsData::X_WL)? Stops at the first such pair
/// and writes it to `first` when given. A non-finite pose counts as a collision. Never throws.
/// Allocates nothing itself; FCL allocates inside the pairs it decides (meshes, cylinders,
/// capsule–box, boxes within a positive margin), none of which the bundled models have.
/// `workspace` must have been made from this world.
bool InCollision(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& X_WL,
                 CollisionWorkspace* workspace, CollidingPair* first = nullptr);

/// The smallest signed distance [m] over every checked pair (negative when penetrating), or
/// `max_distance` when no pair is closer than that. Writes the closest pair to `closest` when one
/// is closer than `max_distance`. A non-finite pose gives −∞. For OMPL's clearance(). Never
/// throws.
double MinDistance(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& X_WL,
                   CollisionWorkspace* workspace,
                   double max_distance = std::numeric_limits<double>::infinity(),
                   DistancePair* closest = nullptr);

/// Every checked pair whose signed distance is below `max_distance` [m], grouped by `pairing`,
/// ordered by (link_a, b, shapes, pieces). `out` is cleared first; its capacity is reused, so
/// repeated calls allocate nothing themselves once it has grown (FCL's GJK still allocates inside
/// the pairs it computes). Returns false (and leaves `out` empty) when a link pose is not finite.
/// Never throws.
[[nodiscard]] bool SignedDistances(const CollisionWorld& world,
                                   const std::vector<Eigen::Isometry3d>& X_WL, double max_distance,
                                   CollisionWorkspace* workspace, std::vector<DistancePair>* out,
                                   DistancePairing pairing = DistancePairing::kClosestPerLinkPair);

/// Gradient of a pair's signed distance with respect to the moving model's configuration:
///   ∂d/∂q = n_Wᵀ (J_v(A at p_WA) − J_v(B at p_WB)),
/// J_v the linear rows of CalcPointJacobianWorld (J_B = 0 for a static B). `kinematics` must hold
/// the forward kinematics of the configuration the pair was computed at. `gradient` has size
/// num_positions. Does not allocate (uses the workspace's scratch).
void CalcSignedDistanceGradient(const CollisionWorld& world, const KinematicsData& kinematics,
                                const DistancePair& pair, CollisionWorkspace* workspace,
                                Eigen::Ref<Eigen::VectorXd> gradient);

/// "arm_link_3 — cabinet/door" for messages.
std::string DescribePair(const CollisionWorld& world, int link_a, const CollisionLinkId& b);

}  // namespace uamp::planner
