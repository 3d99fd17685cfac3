// Collision and distance queries. Each query culls with bounding spheres and AABBs (links, then
// shapes, then convex pieces), then with oriented boxes (yes/no), and only then calls FCL, so a
// full-state check costs a few FCL calls at most. Every FCL call is wrapped: a failure is
// counted and answered conservatively.

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "collision_internal.h"
#include "uamp/model/demand.h"

namespace uamp::planner {

using detail::CollisionWorkspaceData;
using detail::CollisionWorldData;

namespace {
// GJK tolerance (FCL's default). Only separated polytope cores reach GJK, where it terminates
// exactly; witness points are polished afterwards (collision_narrow.cpp).
constexpr double kGjkTolerance = 1e-6;
constexpr double kCoincident = 1e-10;
}  // namespace

namespace detail {

void InitRequests(CollisionWorkspaceData* ws) {
  ws->collision_request = fcl::CollisionRequestd(1, false);
  ws->clearance_request = fcl::DistanceRequestd(false, false, 0.0, 0.0, 1e-6, fcl::GST_LIBCCD);
  ws->separation_request =
      fcl::DistanceRequestd(true, false, 0.0, 0.0, kGjkTolerance, fcl::GST_LIBCCD);
}

void InitWorkspace(const std::shared_ptr<const CollisionWorldData>& world,
                   CollisionWorkspaceData* ws) {
  ws->world = world;
  InitRequests(ws);
  const std::size_t shapes = world->moving_shapes.size();
  ws->shape_stamp.assign(shapes, 0);
  ws->centre_stamp.assign(shapes, 0);
  ws->X_WG.assign(shapes, Eigen::Isometry3d::Identity());
  ws->box_center_W.assign(shapes, Eigen::Vector3d::Zero());
  ws->shape_center_W.assign(shapes, Eigen::Vector3d::Zero());
  ws->link_center_W.assign(world->moving_links.size(), Eigen::Vector3d::Zero());
  const int n = world->moving->num_positions();
  ws->J_a.setZero(6, n);
  ws->J_b.setZero(6, n);
  ws->candidates.reserve(64);
  ws->vertices_a.reserve(64);
  ws->vertices_b.reserve(64);
  ws->order.reserve(64);
}

}  // namespace detail

namespace {

using detail::MovingShape;
using detail::PieceCandidate;
using detail::ShapeGeometry;
using detail::StaticShape;

// Squared distance from a point to an AABB.
inline double SquaredDistanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                                   const Eigen::Vector3d& hi) {
  double s = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::max(0.0, std::max(lo[k] - p[k], p[k] - hi[k]));
    s += e * e;
  }
  return s;
}

inline double Square(double x) { return x * x; }

// Signed distance from a point to an AABB (negative inside). A sphere of radius r about p has
// signed distance SignedDistanceToBox(p) − r to the box, a lower bound for anything inside both.
inline double SignedDistanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                                  const Eigen::Vector3d& hi) {
  double outside = 0.0, inside = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double e = std::max(lo[k] - p[k], p[k] - hi[k]);
    if (e > 0.0) outside += e * e;
    inside = std::max(inside, e);
  }
  return outside > 0.0 ? std::sqrt(outside) : inside;
}

CollisionWorkspaceData& CheckedWorkspace(const CollisionWorld& world,
                                         const std::vector<Eigen::Isometry3d>& X_WL,
                                         CollisionWorkspace* workspace) {
  UAMP_DEMAND(workspace != nullptr, "collision query without a workspace");
  CollisionWorkspaceData& ws = workspace->data();
  UAMP_DEMAND(ws.world.get() == &world.data(), "collision workspace made from another world");
  UAMP_DEMAND(static_cast<int>(X_WL.size()) == world.moving_model().num_links(),
              "link poses do not match the moving model");
  ++ws.stats.queries;
  ++ws.stamp;
  return ws;
}

// Hand-written rigid-transform arithmetic on Isometry3d's column-major 4×4 storage: Eigen's
// expressions on blocks of a 4×4 matrix do not inline here, and these run for every query.
inline Eigen::Vector3d Apply(const Eigen::Isometry3d& X, const Eigen::Vector3d& p) {
  const double* a = X.data();
  return {a[0] * p[0] + a[4] * p[1] + a[8] * p[2] + a[12],
          a[1] * p[0] + a[5] * p[1] + a[9] * p[2] + a[13],
          a[2] * p[0] + a[6] * p[1] + a[10] * p[2] + a[14]};
}

inline void Compose(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, Eigen::Isometry3d* C) {
  const double* a = A.data();
  const double* b = B.data();
  double* c = C->data();
  for (int j = 0; j < 4; ++j) {
    const double w = j == 3 ? 1.0 : 0.0;
    for (int i = 0; i < 3; ++i) {
      c[4 * j + i] =
          a[i] * b[4 * j] + a[4 + i] * b[4 * j + 1] + a[8 + i] * b[4 * j + 2] + a[12 + i] * w;
    }
    c[4 * j + 3] = w;
  }
}

// Link bounding-sphere centres in the world; false when a pose is not finite.
bool UpdateLinkCentres(const CollisionWorldData& d, const std::vector<Eigen::Isometry3d>& X_WL,
                       CollisionWorkspaceData* ws) {
  // Every one of a pose's 12 entries enters its centre through a product, and NaN·0 = ∞·0 = NaN:
  // a non-finite entry anywhere makes the centre, and so the sum, non-finite.
  double sum = 0.0;
  for (std::size_t s = 0; s < d.moving_links.size(); ++s) {
    const Eigen::Vector3d c =
        Apply(X_WL[d.moving_links[s].link], d.moving_links[s].sphere_L.center);
    ws->link_center_W[s] = c;
    sum += c.x() + c.y() + c.z();
  }
  if (std::isfinite(sum)) return true;
  ++ws->stats.nonfinite_poses;
  return false;
}

// A moving shape's bounding-sphere centre in the world, computed once per query.
inline const Eigen::Vector3d& ShapeCentre(const CollisionWorldData& d,
                                          const std::vector<Eigen::Isometry3d>& X_WL, int shape,
                                          CollisionWorkspaceData* ws) {
  if (ws->centre_stamp[shape] != ws->stamp) {
    const MovingShape& ms = d.moving_shapes[shape];
    ws->shape_center_W[shape] = Apply(X_WL[ms.link], ms.sphere_L.center);
    ws->centre_stamp[shape] = ws->stamp;
  }
  return ws->shape_center_W[shape];
}

// A moving shape's geometry pose X_WG and oriented-box centre, computed once per query.
inline void EnsurePose(const CollisionWorldData& d, const std::vector<Eigen::Isometry3d>& X_WL,
                       int shape, CollisionWorkspaceData* ws) {
  if (ws->shape_stamp[shape] == ws->stamp) return;
  const MovingShape& ms = d.moving_shapes[shape];
  Compose(X_WL[ms.link], ms.X_LG, &ws->X_WG[shape]);
  ws->box_center_W[shape] = Apply(ws->X_WG[shape], ms.geometry->box_center_G);
  ws->shape_stamp[shape] = ws->stamp;
}

// One shape pair whose bounding spheres are within reach: the oriented-box test, then the exact
// test. For two boxes the oriented-box test at margin 0 is exact (the separating-axis theorem on
// the boxes themselves, as FCL's box–box test), so only boxes that are apart but within the
// margin need FCL's distance.
inline bool ShapesCollide(const ShapeGeometry& a, const Eigen::Isometry3d& X_WA,
                          const Eigen::Vector3d& box_centre_a, const Eigen::Vector3d& half_a,
                          const ShapeGeometry& b, const Eigen::Isometry3d& X_WB,
                          const Eigen::Vector3d& box_centre_b, const Eigen::Vector3d& half_b,
                          double margin, CollisionWorkspaceData* ws) {
  ++ws->stats.box_tests;
  if (detail::ObbSeparated(X_WA.linear(), box_centre_a, half_a, X_WB.linear(), box_centre_b, half_b,
                           margin)) {
    return false;
  }
  if (a.type == GeometryType::kBox && b.type == GeometryType::kBox) {
    if (margin <= 0.0) return true;
    if (!detail::ObbSeparated(X_WA.linear(), box_centre_a, half_a, X_WB.linear(), box_centre_b,
                              half_b, 0.0)) {
      return true;
    }
  }
  return detail::NarrowInCollision(a, X_WA, b, X_WB, margin, ws);
}

bool LinkStaticInCollision(const CollisionWorldData& d, const std::vector<Eigen::Isometry3d>& X_WL,
                           int slot, int static_link, double margin, CollisionWorkspaceData* ws) {
  const detail::MovingLink& ml = d.moving_links[slot];
  const detail::StaticLinkInfo& info = d.static_links[static_link];
  const bool single = ml.shape_end - ml.shape_begin == 1;
  for (int s = info.shape_begin; s < info.shape_end; ++s) {
    const StaticShape& ss = d.static_shapes[s];
    // The link's sphere against this shape's box first: most shapes of a link are far.
    if (SquaredDistanceToBox(ws->link_center_W[slot], ss.aabb_min, ss.aabb_max) >
        Square(ml.sphere_L.radius + margin)) {
      continue;
    }
    for (int m = ml.shape_begin; m < ml.shape_end; ++m) {
      const MovingShape& ms = d.moving_shapes[m];
      // (A link with one shape has that shape's sphere: tested just above.)
      if (!single && SquaredDistanceToBox(ShapeCentre(d, X_WL, m, ws), ss.aabb_min, ss.aabb_max) >
                         Square(ms.sphere_L.radius + margin)) {
        continue;
      }
      EnsurePose(d, X_WL, m, ws);
      if (ShapesCollide(*ms.geometry, ws->X_WG[m], ws->box_center_W[m], ms.box_half, *ss.geometry,
                        ss.X_WG, ss.X_WO.translation(), ss.box_half, margin, ws)) {
        return true;
      }
    }
  }
  return false;
}

bool LinkLinkInCollision(const CollisionWorldData& d, const std::vector<Eigen::Isometry3d>& X_WL,
                         int slot_a, int slot_b, double margin, CollisionWorkspaceData* ws) {
  const detail::MovingLink& la = d.moving_links[slot_a];
  const detail::MovingLink& lb = d.moving_links[slot_b];
  for (int a = la.shape_begin; a < la.shape_end; ++a) {
    const MovingShape& ma = d.moving_shapes[a];
    const Eigen::Vector3d& ca = ShapeCentre(d, X_WL, a, ws);
    for (int b = lb.shape_begin; b < lb.shape_end; ++b) {
      const MovingShape& mb = d.moving_shapes[b];
      if ((ca - ShapeCentre(d, X_WL, b, ws)).squaredNorm() >
          Square(ma.sphere_L.radius + mb.sphere_L.radius + margin)) {
        continue;
      }
      EnsurePose(d, X_WL, a, ws);
      EnsurePose(d, X_WL, b, ws);
      if (ShapesCollide(*ma.geometry, ws->X_WG[a], ws->box_center_W[a], ma.box_half, *mb.geometry,
                        ws->X_WG[b], ws->box_center_W[b], mb.box_half, margin, ws)) {
        return true;
      }
    }
  }
  return false;
}

// ---- Distance queries -------------------------------------------------------------------------

// Collects every piece pair whose bounding-volume lower bound is below *cap. With `shrink`, *cap
// also drops to the smallest upper bound seen (the distance between two interior points), so that
// a minimum search skips pairs that cannot be the closest.
void GatherCandidates(const CollisionWorldData& d, const std::vector<Eigen::Isometry3d>& X_WL,
                      double* cap, bool shrink, CollisionWorkspaceData* ws) {
  ws->candidates.clear();
  int group = 0;
  auto add = [&](double bound, int moving_a, int piece_a, int other, int piece_b, bool self,
                 const Eigen::Vector3d& inside_a, const Eigen::Vector3d& inside_b) {
    ws->candidates.push_back({bound, group, moving_a, piece_a, other, piece_b, self});
    EnsurePose(d, X_WL, moving_a, ws);
    if (self) EnsurePose(d, X_WL, other, ws);
    // (A hair above the bound, so that a pair attaining it exactly is kept.)
    if (shrink) *cap = std::min(*cap, (inside_a - inside_b).norm() + 1e-9);
  };
  const detail::StaticCandidates& c = d.candidates;
  for (int slot = 0; slot < static_cast<int>(d.moving_links.size()); ++slot) {
    const detail::MovingLink& ml = d.moving_links[slot];
    const Eigen::Vector3d& centre = ws->link_center_W[slot];
    const Eigen::Isometry3d& X = X_WL[ml.link];
    for (int k = c.begin[slot]; k < c.begin[slot + 1]; ++k) {
      const detail::StaticLinkInfo& info = d.static_links[c.static_link[k]];
      const double link_bound =
          SignedDistanceToBox(centre, info.aabb_min, info.aabb_max) - ml.sphere_L.radius;
      if (link_bound >= *cap) continue;
      const std::size_t before = ws->candidates.size();
      for (int s = info.shape_begin; s < info.shape_end; ++s) {
        const StaticShape& ss = d.static_shapes[s];
        for (int m = ml.shape_begin; m < ml.shape_end; ++m) {
          const MovingShape& ms = d.moving_shapes[m];
          const double shape_bound =
              SignedDistanceToBox(ShapeCentre(d, X_WL, m, ws), ss.aabb_min, ss.aabb_max) -
              ms.sphere_L.radius;
          if (shape_bound >= *cap) continue;
          // Oriented boxes farther apart than the cap along some axis: so are the shapes. (Not
          // while the cap is still shrinking: it is loose then, and the test rarely pays.)
          if (!shrink && std::isfinite(*cap)) {
            EnsurePose(d, X_WL, m, ws);
            ++ws->stats.box_tests;
            if (detail::ObbSeparated(ws->X_WG[m].linear(), ws->box_center_W[m], ms.box_half,
                                     ss.X_WO.linear(), ss.X_WO.translation(), ss.box_half,
                                     std::max(*cap, 0.0))) {
              continue;
            }
          }
          for (int pa = 0; pa < static_cast<int>(ms.piece_spheres_L.size()); ++pa) {
            const Eigen::Vector3d ca = Apply(X, ms.piece_spheres_L[pa].center);
            for (int pb = 0; pb < static_cast<int>(ss.piece_spheres_W.size()); ++pb) {
              const detail::BoundingSphere& sb = ss.piece_spheres_W[pb];
              const double bound = std::max(
                  shape_bound, (ca - sb.center).norm() - ms.piece_spheres_L[pa].radius - sb.radius);
              if (bound >= *cap) continue;
              add(bound, m, pa, s, pb, false, Apply(X, ms.piece_interior_L[pa]),
                  ss.piece_interior_W[pb]);
            }
          }
        }
      }
      if (ws->candidates.size() > before) ++group;
    }
  }
  for (const detail::SelfPair& pair : d.self_pairs) {
    const detail::MovingLink& la = d.moving_links[pair.slot_a];
    const detail::MovingLink& lb = d.moving_links[pair.slot_b];
    const double link_bound =
        (ws->link_center_W[pair.slot_a] - ws->link_center_W[pair.slot_b]).norm() -
        la.sphere_L.radius - lb.sphere_L.radius;
    if (link_bound >= *cap) continue;
    const Eigen::Isometry3d& XA = X_WL[la.link];
    const Eigen::Isometry3d& XB = X_WL[lb.link];
    const std::size_t before = ws->candidates.size();
    for (int a = la.shape_begin; a < la.shape_end; ++a) {
      const MovingShape& ma = d.moving_shapes[a];
      for (int b = lb.shape_begin; b < lb.shape_end; ++b) {
        const MovingShape& mb = d.moving_shapes[b];
        const double shape_bound =
            (ShapeCentre(d, X_WL, a, ws) - ShapeCentre(d, X_WL, b, ws)).norm() -
            ma.sphere_L.radius - mb.sphere_L.radius;
        if (shape_bound >= *cap) continue;
        if (!shrink && std::isfinite(*cap)) {
          EnsurePose(d, X_WL, a, ws);
          EnsurePose(d, X_WL, b, ws);
          ++ws->stats.box_tests;
          if (detail::ObbSeparated(ws->X_WG[a].linear(), ws->box_center_W[a], ma.box_half,
                                   ws->X_WG[b].linear(), ws->box_center_W[b], mb.box_half,
                                   std::max(*cap, 0.0))) {
            continue;
          }
        }
        for (int pa = 0; pa < static_cast<int>(ma.piece_spheres_L.size()); ++pa) {
          const Eigen::Vector3d ca = Apply(XA, ma.piece_spheres_L[pa].center);
          for (int pb = 0; pb < static_cast<int>(mb.piece_spheres_L.size()); ++pb) {
            const Eigen::Vector3d cb = Apply(XB, mb.piece_spheres_L[pb].center);
            const double bound =
                std::max(shape_bound, (ca - cb).norm() - ma.piece_spheres_L[pa].radius -
                                          mb.piece_spheres_L[pb].radius);
            if (bound >= *cap) continue;
            add(bound, a, pa, b, pb, true, Apply(XA, ma.piece_interior_L[pa]),
                Apply(XB, mb.piece_interior_L[pb]));
          }
        }
      }
    }
    if (ws->candidates.size() > before) ++group;
  }
}

// Signed distance of one piece pair, with a bounding-sphere fallback when FCL fails.
void EvaluatePiece(const CollisionWorldData& d, const std::vector<Eigen::Isometry3d>& X_WL,
                   const PieceCandidate& c, CollisionWorkspaceData* ws, DistancePair* out) {
  const MovingShape& ma = d.moving_shapes[c.moving_shape_a];
  const int link_a = ma.link;
  out->link_a = link_a;
  out->shape_a = ma.shape_index;
  out->piece_a = c.piece_a;
  out->piece_b = c.piece_b;
  const Eigen::Isometry3d& X_WA = ws->X_WG[c.moving_shape_a];
  const Eigen::Vector3d centre_a = Apply(X_WL[link_a], ma.piece_spheres_L[c.piece_a].center);
  const double radius_a = ma.piece_spheres_L[c.piece_a].radius;
  const ShapeGeometry* geometry_b = nullptr;
  const Eigen::Isometry3d* X_WB = nullptr;
  Eigen::Vector3d centre_b;
  double radius_b = 0.0;
  if (c.self) {
    const MovingShape& mb = d.moving_shapes[c.other_shape];
    const int link_b = mb.link;
    out->b = CollisionLinkId{CollisionLinkId::kMovingBody, link_b};
    out->shape_b = mb.shape_index;
    geometry_b = mb.geometry.get();
    X_WB = &ws->X_WG[c.other_shape];
    centre_b = Apply(X_WL[link_b], mb.piece_spheres_L[c.piece_b].center);
    radius_b = mb.piece_spheres_L[c.piece_b].radius;
  } else {
    const StaticShape& sb = d.static_shapes[c.other_shape];
    const detail::StaticLinkInfo& info = d.static_links[sb.static_link];
    out->b = CollisionLinkId{info.body, info.link};
    out->shape_b = sb.shape_index;
    geometry_b = sb.geometry.get();
    X_WB = &sb.X_WG;
    centre_b = sb.piece_spheres_W[c.piece_b].center;
    radius_b = sb.piece_spheres_W[c.piece_b].radius;
  }
  const double sphere_bound = (centre_a - centre_b).norm() - radius_a - radius_b;
  if (detail::PieceSignedDistance(*ma.geometry, c.piece_a, X_WA, *geometry_b, c.piece_b, *X_WB,
                                  centre_a, centre_b, std::max(c.lower_bound, sphere_bound), ws,
                                  out) != DistanceStatus::kFallback) {
    return;
  }
  // FCL failed: the bounding-sphere bound never exceeds the true distance.
  const Eigen::Vector3d axis = centre_a - centre_b;
  const double length = axis.norm();
  const Eigen::Vector3d n =
      length > kCoincident ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitZ();
  out->distance = sphere_bound;
  out->n_W = n;
  out->p_WA = centre_a - radius_a * n;
  out->p_WB = centre_b + radius_b * n;
  out->status = DistanceStatus::kFallback;
}

// A lower bound on the signed distance of a piece pair of a shape with several convex pieces (an
// imported mesh), from the pieces' boxes: a piece lies in its box, so along any axis u the pieces
// are at least |Δc·u| − r_A(u) − r_B(u) apart (r the boxes' projected half widths) and, when
// they overlap, penetrate by at most the boxes' overlap there — a penetration depth is at most the
// overlap along every direction. The bound over the six face axes. Bounding spheres bound nothing
// among pieces that overlap (hulls of a concave part, and the robot inside them): these boxes
// leave the GJK or separating-axis evaluation to the pieces that can be the closest. −∞ for
// single-piece pairs, where the shape-level box test already ran.
double PieceBoxBound(const CollisionWorldData& d, const PieceCandidate& c,
                     const CollisionWorkspaceData& ws) {
  const MovingShape& ma = d.moving_shapes[c.moving_shape_a];
  const ShapeGeometry& a = *ma.geometry;
  const ShapeGeometry* b = nullptr;
  const Eigen::Isometry3d* X_WB = nullptr;
  if (c.self) {
    b = d.moving_shapes[c.other_shape].geometry.get();
    X_WB = &ws.X_WG[c.other_shape];
  } else {
    b = d.static_shapes[c.other_shape].geometry.get();
    X_WB = &d.static_shapes[c.other_shape].X_WG;
  }
  if (a.polytopes.size() <= 1 && b->polytopes.size() <= 1) {
    return -std::numeric_limits<double>::infinity();
  }
  const Eigen::Isometry3d& X_WA = ws.X_WG[c.moving_shape_a];
  const detail::Polytope& pa = a.polytopes[c.piece_a];
  const detail::Polytope& pb = b->polytopes[c.piece_b];
  const Eigen::Matrix3d R_A = X_WA.linear();
  const Eigen::Matrix3d R_B = X_WB->linear();
  const Eigen::Vector3d delta = Apply(*X_WB, pb.box_center) - Apply(X_WA, pa.box_center);
  double bound = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d u = k < 3 ? Eigen::Vector3d(R_A.col(k)) : Eigen::Vector3d(R_B.col(k - 3));
    const Eigen::Vector3d ua = R_A.transpose() * u;
    const Eigen::Vector3d ub = R_B.transpose() * u;
    const double reach = pa.box_half.dot(ua.cwiseAbs()) + pb.box_half.dot(ub.cwiseAbs());
    bound = std::max(bound, std::abs(delta.dot(u)) - reach);
  }
  // (Less a hair for rounding: the bound must never exceed the distance evaluated.)
  return bound - a.radius - b->radius - 1e-9;
}

bool PairLess(const DistancePair& x, const DistancePair& y) {
  return std::tie(x.link_a, x.b.body, x.b.link, x.shape_a, x.shape_b, x.piece_a, x.piece_b) <
         std::tie(y.link_a, y.b.body, y.b.link, y.shape_a, y.shape_b, y.piece_a, y.piece_b);
}

}  // namespace

CollisionWorkspace::CollisionWorkspace(const CollisionWorld& world)
    : data_(std::make_unique<CollisionWorkspaceData>()) {
  detail::InitWorkspace(world.data_, data_.get());
}
CollisionWorkspace::~CollisionWorkspace() = default;
CollisionWorkspace::CollisionWorkspace(CollisionWorkspace&&) noexcept = default;
CollisionWorkspace& CollisionWorkspace::operator=(CollisionWorkspace&&) noexcept = default;
const CollisionStats& CollisionWorkspace::stats() const { return data_->stats; }
void CollisionWorkspace::ResetStats() { data_->stats = CollisionStats{}; }

bool InCollision(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& X_WL,
                 CollisionWorkspace* workspace, CollidingPair* first) {
  CollisionWorkspaceData& ws = CheckedWorkspace(world, X_WL, workspace);
  const CollisionWorldData& d = world.data();
  if (!UpdateLinkCentres(d, X_WL, &ws)) {
    if (first) *first = CollidingPair{};
    return true;
  }
  const double margin = d.options.safety_margin;
  const detail::StaticCandidates& c = d.candidates;
  const int num_slots = static_cast<int>(d.moving_links.size());
  for (int slot = 0; slot < num_slots; ++slot) {
    const Eigen::Vector3d& p = ws.link_center_W[slot];
    const double reach = Square(d.moving_links[slot].sphere_L.radius + margin);
    for (int k = c.begin[slot]; k < c.begin[slot + 1]; ++k) {
      const double ex = std::max(0.0, std::max(c.min_x[k] - p.x(), p.x() - c.max_x[k]));
      const double ey = std::max(0.0, std::max(c.min_y[k] - p.y(), p.y() - c.max_y[k]));
      const double ez = std::max(0.0, std::max(c.min_z[k] - p.z(), p.z() - c.max_z[k]));
      if (ex * ex + ey * ey + ez * ez > reach) continue;
      if (LinkStaticInCollision(d, X_WL, slot, c.static_link[k], margin, &ws)) {
        if (first) {
          const detail::StaticLinkInfo& info = d.static_links[c.static_link[k]];
          *first = CollidingPair{d.moving_links[slot].link, CollisionLinkId{info.body, info.link}};
        }
        return true;
      }
    }
  }
  for (const detail::SelfPair& pair : d.self_pairs) {
    const double reach = d.moving_links[pair.slot_a].sphere_L.radius +
                         d.moving_links[pair.slot_b].sphere_L.radius + margin;
    if ((ws.link_center_W[pair.slot_a] - ws.link_center_W[pair.slot_b]).squaredNorm() >
        reach * reach) {
      continue;
    }
    if (LinkLinkInCollision(d, X_WL, pair.slot_a, pair.slot_b, margin, &ws)) {
      if (first) {
        *first = CollidingPair{
            d.moving_links[pair.slot_a].link,
            CollisionLinkId{CollisionLinkId::kMovingBody, d.moving_links[pair.slot_b].link}};
      }
      return true;
    }
  }
  return false;
}

double MinDistance(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& X_WL,
                   CollisionWorkspace* workspace, double max_distance, DistancePair* closest) {
  CollisionWorkspaceData& ws = CheckedWorkspace(world, X_WL, workspace);
  const CollisionWorldData& d = world.data();
  if (!UpdateLinkCentres(d, X_WL, &ws)) return -std::numeric_limits<double>::infinity();
  // The cap shrinks to the best upper bound while gathering; then pairs are visited in order of
  // their lower bounds (a heap: usually only the first few are needed).
  double cap = max_distance;
  GatherCandidates(d, X_WL, &cap, /*shrink=*/true, &ws);
  ws.order.clear();
  for (std::size_t i = 0; i < ws.candidates.size(); ++i) {
    if (ws.candidates[i].lower_bound < cap) ws.order.push_back(static_cast<int>(i));
  }
  auto later = [&](int x, int y) {
    return ws.candidates[x].lower_bound > ws.candidates[y].lower_bound;
  };
  std::make_heap(ws.order.begin(), ws.order.end(), later);
  double best = max_distance;
  DistancePair pair;
  while (!ws.order.empty()) {
    std::pop_heap(ws.order.begin(), ws.order.end(), later);
    const PieceCandidate& c = ws.candidates[ws.order.back()];
    ws.order.pop_back();
    if (c.lower_bound >= best) break;  // No later pair can be closer.
    if (PieceBoxBound(d, c, ws) >= best) continue;
    EvaluatePiece(d, X_WL, c, &ws, &pair);
    if (pair.distance < best) {
      best = pair.distance;
      if (closest) *closest = pair;
    }
  }
  return best;
}

bool SignedDistances(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& X_WL,
                     double max_distance, CollisionWorkspace* workspace,
                     std::vector<DistancePair>* out, DistancePairing pairing) {
  UAMP_DEMAND(out != nullptr, "SignedDistances without an output vector");
  out->clear();
  CollisionWorkspaceData& ws = CheckedWorkspace(world, X_WL, workspace);
  const CollisionWorldData& d = world.data();
  if (!UpdateLinkCentres(d, X_WL, &ws)) return false;
  double cap = max_distance;
  GatherCandidates(d, X_WL, &cap, /*shrink=*/false, &ws);
  DistancePair pair;
  if (pairing == DistancePairing::kEveryPiecePair) {
    for (const PieceCandidate& c : ws.candidates) {
      EvaluatePiece(d, X_WL, c, &ws, &pair);
      if (pair.distance < max_distance) out->push_back(pair);
    }
  } else {
    // Within each link pair, visit pieces by increasing lower bound and stop once no piece can
    // beat the closest found.
    ws.order.resize(ws.candidates.size());
    for (std::size_t i = 0; i < ws.order.size(); ++i) ws.order[i] = static_cast<int>(i);
    std::sort(ws.order.begin(), ws.order.end(), [&](int x, int y) {
      const PieceCandidate& a = ws.candidates[x];
      const PieceCandidate& b = ws.candidates[y];
      return a.group != b.group ? a.group < b.group : a.lower_bound < b.lower_bound;
    });
    std::size_t i = 0;
    while (i < ws.order.size()) {
      const int group = ws.candidates[ws.order[i]].group;
      double best = max_distance;
      bool found = false;
      DistancePair best_pair;
      for (; i < ws.order.size() && ws.candidates[ws.order[i]].group == group; ++i) {
        const PieceCandidate& c = ws.candidates[ws.order[i]];
        if (c.lower_bound >= best) continue;
        if (PieceBoxBound(d, c, ws) >= best) continue;
        EvaluatePiece(d, X_WL, c, &ws, &pair);
        if (pair.distance < best) {
          best = pair.distance;
          best_pair = pair;
          found = true;
        }
      }
      if (found) out->push_back(best_pair);
    }
  }
  std::sort(out->begin(), out->end(), PairLess);
  return true;
}

void CalcSignedDistanceGradient(const CollisionWorld& world, const KinematicsData& kinematics,
                                const DistancePair& pair, CollisionWorkspace* workspace,
                                Eigen::Ref<Eigen::VectorXd> gradient) {
  UAMP_DEMAND(workspace != nullptr, "gradient without a workspace");
  CollisionWorkspaceData& ws = workspace->data();
  UAMP_DEMAND(ws.world.get() == &world.data(), "collision workspace made from another world");
  const Model& model = world.moving_model();
  UAMP_DEMAND(gradient.size() == model.num_positions(), "gradient has the wrong size");
  CalcPointJacobianWorld(model, kinematics, pair.link_a, pair.p_WA, ws.J_a);
  gradient.noalias() = ws.J_a.topRows<3>().transpose() * pair.n_W;
  if (pair.b.is_moving()) {
    CalcPointJacobianWorld(model, kinematics, pair.b.link, pair.p_WB, ws.J_b);
    gradient.noalias() -= ws.J_b.topRows<3>().transpose() * pair.n_W;
  }
}

}  // namespace uamp::planner
