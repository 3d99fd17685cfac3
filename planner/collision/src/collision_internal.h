#pragma once

// Private data of the collision world (collision.h): FCL geometry, bounding volumes, the
// allowed-collision matrix in the form the queries use, and the per-thread workspace.

#include <fcl/fcl.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "uamp/collision/collision.h"

namespace uamp::planner::detail {

struct BoundingSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// A convex core as the separating-axis test needs it, in the geometry frame G: its vertices, its
// distinct face normals and its distinct edge directions (each up to sign).
struct Polytope {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3d> directions;
  // The vertices' bounding box along G's axes: centre and half extents.
  Eigen::Vector3d box_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  // Every vertex index once, the extreme vertices along the axes and diagonals of G first: the
  // order in which the separating-axis test projects them, so that its partial extents are wide
  // after a few vertices.
  std::vector<int> scan_order;
  // The support along each normal, max over the vertices of v·normal (the face's plane offset).
  std::vector<double> normal_support;
};

// The FCL geometry of one Shape's Geometry, in the geometry frame G. Immutable; shared between
// worlds (and threads) through the geometry cache.
struct ShapeGeometry {
  GeometryType type = GeometryType::kBox;
  // For signed distance every shape is a convex core grown by a radius: a sphere is a point, a
  // capsule a segment (along z, half length `half_length`), both grown by `radius`; a box is
  // itself; cylinders and meshes are convex polytopes. Core pairs with a closed form (point and
  // segment against point, segment or box... see collision_narrow.cpp) never reach FCL; the
  // others go to FCL's GJK/EPA as polytopes, where it is exact and does not trip its assertions.
  enum class Core { kPoint, kSegment, kBox, kConvex };
  Core core = Core::kBox;
  double radius = 0.0;
  double half_length = 0.0;
  // Yes/no collision at margin 0: primitives, or the exact mesh (BVHModel<OBBRSS>).
  std::shared_ptr<const fcl::CollisionGeometryd> collision;
  // Unsigned distance for a positive margin: as `collision`, but a cylinder is its prism.
  std::shared_ptr<const fcl::CollisionGeometryd> clearance;
  // Convex cores for signed distance (one for a primitive): a zero-radius sphere or capsule for
  // points and segments, else the box or the convex piece itself.
  std::vector<std::shared_ptr<const fcl::CollisionGeometryd>> pieces;
  std::vector<Polytope> polytopes;  // The same cores, for penetration depth.
  std::vector<BoundingSphere> piece_spheres_G;
  // A point inside each piece (its vertex mean): two such points bound a pair's distance above.
  std::vector<Eigen::Vector3d> piece_interior_G;
  // An OBB of the geometry: centre and half extents along G's axes.
  Eigen::Vector3d box_center_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  BoundingSphere sphere_G;
};

// Builds (or reuses from the process-wide cache, for meshes) the FCL geometry of `geometry`.
// Throws std::invalid_argument with `what` in the message for a degenerate geometry.
std::shared_ptr<const ShapeGeometry> MakeShapeGeometry(const Geometry& geometry, int cylinder_sides,
                                                       const std::string& what);

// Convex hull of a point set as a triangle mesh with outward-facing triangles (Qhull). A flat or
// collinear set is thickened by `thickness` [m] first. Throws std::invalid_argument when there
// are fewer than 4 points or Qhull fails.
TriangleMesh ConvexHull(const std::vector<Eigen::Vector3d>& points, double thickness = 1e-4);

// The polytope of a convex triangle mesh (normals and edge directions deduplicated).
Polytope PolytopeOfHull(const TriangleMesh& hull);

// Glob match: '*' any run (including '/'), '?' one character.
bool GlobMatch(const std::string& pattern, const std::string& text);

// A shape on a moving link.
struct MovingShape {
  int link = -1;         // Index of the owning link in the moving Model.
  int shape_index = -1;  // Index in Link::collisions.
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  BoundingSphere sphere_L;
  std::vector<BoundingSphere> piece_spheres_L;
  std::vector<Eigen::Vector3d> piece_interior_L;
  std::shared_ptr<const ShapeGeometry> geometry;
};

// A moving link with collision geometry ("slot").
struct MovingLink {
  int link = -1;  // Index in the moving Model.
  BoundingSphere sphere_L;
  int shape_begin = 0;  // Range in CollisionWorldData::moving_shapes.
  int shape_end = 0;
};

// A shape of a static link, everything in world coordinates.
struct StaticShape {
  int static_link = -1;  // Index in CollisionWorldData::static_links.
  int shape_index = -1;  // Index in StaticLink::collisions.
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  Eigen::Vector3d aabb_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d aabb_max = Eigen::Vector3d::Zero();
  BoundingSphere sphere_W;
  std::vector<BoundingSphere> piece_spheres_W;
  std::vector<Eigen::Vector3d> piece_interior_W;
  std::shared_ptr<const ShapeGeometry> geometry;
};

struct StaticLinkInfo {
  int body = -1;
  int link = -1;  // Index in StaticBody::links.
  std::string qualified_name;
  Eigen::Vector3d aabb_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d aabb_max = Eigen::Vector3d::Zero();
  int shape_begin = 0;  // Range in CollisionWorldData::static_shapes.
  int shape_end = 0;
};

// Static links a moving slot is checked against, with their AABBs laid out for a linear scan.
struct StaticCandidates {
  std::vector<int> begin;  // Per slot: range [begin[s], begin[s + 1]) in the arrays below.
  std::vector<int> static_link;
  std::vector<double> min_x, min_y, min_z, max_x, max_y, max_z;
};

struct SelfPair {
  int slot_a = -1;  // slot_a < slot_b, so link_a < link_b.
  int slot_b = -1;
};

struct CollisionWorldData {
  std::shared_ptr<const Model> moving;
  std::vector<StaticBody> statics;
  CollisionWorldOptions options;

  std::vector<MovingLink> moving_links;
  std::vector<int> slot_of_link;  // Moving link index → slot, or -1 (no geometry).
  std::vector<MovingShape> moving_shapes;

  std::vector<StaticLinkInfo> static_links;
  std::vector<int> static_link_offset;  // Body → index of its first link in static_links.
  std::vector<StaticShape> static_shapes;

  StaticCandidates candidates;
  std::vector<SelfPair> self_pairs;

  // Allowed-collision matrix for WhyAllowed: reason + 1 (0 = checked), by moving link index pair
  // (num_links²) and by (moving link, static link) (num_links × static links).
  std::vector<std::uint8_t> moving_reason;
  std::vector<std::uint8_t> static_reason;

  std::unordered_map<std::string, CollisionLinkId> by_name;
  std::vector<std::string> warnings;
  int num_checked_pairs = 0;
};

// One piece pair to evaluate in a distance query.
struct PieceCandidate {
  double lower_bound = 0.0;
  int group = 0;  // Link pair index within the query (for per-link-pair reduction).
  int moving_shape_a = -1;
  int piece_a = 0;
  int other_shape = -1;  // Static shape index, or moving shape index when `self`.
  int piece_b = 0;
  bool self = false;
};

struct CollisionWorkspaceData {
  std::shared_ptr<const CollisionWorldData> world;
  CollisionStats stats;

  // Per-query caches of moving shapes, valid when shape_stamp == stamp.
  std::uint64_t stamp = 0;
  std::vector<std::uint64_t> shape_stamp;   // X_WG and box_center_W.
  std::vector<std::uint64_t> centre_stamp;  // shape_center_W.
  std::vector<Eigen::Isometry3d> X_WG;      // By moving shape.
  std::vector<Eigen::Vector3d> box_center_W;
  std::vector<Eigen::Vector3d> shape_center_W;
  std::vector<Eigen::Vector3d> link_center_W;  // By slot.

  fcl::CollisionRequestd collision_request;
  fcl::CollisionResultd collision_result;
  fcl::DistanceRequestd clearance_request;
  fcl::DistanceRequestd separation_request;  // Unsigned, with witness points.
  fcl::DistanceResultd distance_result;

  std::vector<Eigen::Vector3d> vertices_a, vertices_b;  // Separating-axis scratch.
  std::vector<Eigen::Vector3d> directions_b;
  std::vector<PieceCandidate> candidates;
  std::vector<int> order;
  std::vector<double> group_best;
  std::vector<int> group_best_index;
  std::vector<DistancePair> scratch_pairs;
  Eigen::MatrixXd J_a;
  Eigen::MatrixXd J_b;
};

// Narrow phase on two geometries at poses X_WA, X_WB (geometry frames): is their distance below
// `margin` (or are they touching, for margin 0)? A failure counts as a collision.
bool NarrowInCollision(const ShapeGeometry& a, const Eigen::Isometry3d& X_WA,
                       const ShapeGeometry& b, const Eigen::Isometry3d& X_WB, double margin,
                       CollisionWorkspaceData* ws);

// Signed distance between convex piece `piece_a` of `a` at X_WA and `piece_b` of `b` at X_WB
// (geometry frames): closed form where there is one, else FCL. Fills distance, witness points
// and normal (DistancePair's conventions) and returns kOk or kApproximateNormal; returns
// kFallback (and fills nothing) when FCL failed, leaving the fallback to the caller.
// `centre_a`, `centre_b` are the pieces' bounding-sphere centres (for a direction when the
// witness points coincide).
DistanceStatus PieceSignedDistance(const ShapeGeometry& a, int piece_a,
                                   const Eigen::Isometry3d& X_WA, const ShapeGeometry& b,
                                   int piece_b, const Eigen::Isometry3d& X_WB,
                                   const Eigen::Vector3d& centre_a, const Eigen::Vector3d& centre_b,
                                   double lower_bound, CollisionWorkspaceData* ws,
                                   DistancePair* out);

// True when the oriented box A (axes R_WA, centre c_WA, half extents grown by `margin`) and the
// oriented box B are separated.
bool ObbSeparated(const Eigen::Matrix3d& R_WA, const Eigen::Vector3d& c_WA,
                  const Eigen::Vector3d& half_a, const Eigen::Matrix3d& R_WB,
                  const Eigen::Vector3d& c_WB, const Eigen::Vector3d& half_b, double margin);

// Sets the FCL requests of a workspace.
void InitRequests(CollisionWorkspaceData* ws);

void InitWorkspace(const std::shared_ptr<const CollisionWorldData>& world,
                   CollisionWorkspaceData* ws);

}  // namespace uamp::planner::detail
