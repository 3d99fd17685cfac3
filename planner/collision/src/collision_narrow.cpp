// Narrow phase: closed forms for the pairs that have one (points and segments against points,
// segments and boxes; spheres and capsules are those cores grown by a radius), FCL for the rest.
//
// Why not FCL's signed distance: for overlapping shapes it runs libccd's EPA, which trips
// assertions that Debian's libfcl keeps (aborting the process) — on curved shapes at tight
// tolerances, and on nearly touching polytopes (a box resting on a box hull) even at the default
// tolerance, about once in 5000 such cases. It also converges slowly on curved shapes and its GJK
// witness points are off for parallel features. So:
//  - spheres and capsules are cores (a point, a segment) grown by a radius: for convex cores
//    sd(A, B) = sd(core_A, core_B) − r_A − r_B exactly;
//  - core pairs with a closed form (point/segment against point/segment, point against box) never
//    reach FCL;
//  - the others go to FCL's unsigned GJK distance (no EPA), whose witness points are polished by
//    alternating projections or an exhaustive feature search for points, segments and boxes;
//  - overlapping cores get their penetration depth from the separating-axis theorem over face
//    normals and edge-direction cross products, exact for polytopes.

#include <algorithm>
#include <cmath>
#include <limits>

#include "collision_internal.h"
#include "uamp/model/demand.h"

namespace uamp::planner::detail {
namespace {

using Core = ShapeGeometry::Core;

constexpr double kCoincident = 1e-10;

bool IsRound(Core core) { return core == Core::kPoint || core == Core::kSegment; }

// Closest points c1 on [p1, q1] and c2 on [p2, q2] (Ericson, Real-Time Collision Detection 5.1.9).
void ClosestPointsOfSegments(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                             const Eigen::Vector3d& p2, const Eigen::Vector3d& q2,
                             Eigen::Vector3d* c1, Eigen::Vector3d* c2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-24;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) {
    // Both points.
  } else if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kTiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *c1 = p1 + s * d1;
  *c2 = p2 + t * d2;
}

void AxisEnds(const ShapeGeometry& g, const Eigen::Isometry3d& X, Eigen::Vector3d* p,
              Eigen::Vector3d* q) {
  const Eigen::Vector3d half = g.half_length * X.linear().col(2);
  *p = X.translation() - half;
  *q = X.translation() + half;
}

// Any unit vector perpendicular to v (v ≠ 0).
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& v) {
  const Eigen::Vector3d other =
      std::abs(v.x()) < 0.9 * v.norm() ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return v.cross(other).normalized();
}

// Round against round: closest points of the axes, grown by the radii.
DistanceStatus RoundRound(const ShapeGeometry& a, const Eigen::Isometry3d& X_WA,
                          const ShapeGeometry& b, const Eigen::Isometry3d& X_WB,
                          DistancePair* out) {
  Eigen::Vector3d pa, qa, pb, qb, ca, cb;
  AxisEnds(a, X_WA, &pa, &qa);
  AxisEnds(b, X_WB, &pb, &qb);
  ClosestPointsOfSegments(pa, qa, pb, qb, &ca, &cb);
  const Eigen::Vector3d delta = ca - cb;
  const double gap = delta.norm();
  DistanceStatus status = DistanceStatus::kOk;
  Eigen::Vector3d n;
  if (gap > kCoincident) {
    n = delta / gap;
  } else {
    // The axes meet: any direction perpendicular to both separates them equally well.
    status = DistanceStatus::kApproximateNormal;
    const Eigen::Vector3d da = qa - pa, db = qb - pb;
    const Eigen::Vector3d cross = da.cross(db);
    if (cross.norm() > kCoincident) {
      n = cross.normalized();
    } else if (da.norm() > kCoincident) {
      n = Perpendicular(da);
    } else if (db.norm() > kCoincident) {
      n = Perpendicular(db);
    } else {
      n = Eigen::Vector3d::UnitZ();
    }
    if (n.dot(X_WA.translation() - X_WB.translation()) < 0.0) n = -n;
  }
  out->distance = gap - a.radius - b.radius;
  out->n_W = n;
  out->p_WA = ca - a.radius * n;
  out->p_WB = cb + b.radius * n;
  out->status = status;
  return status;
}

// Signed distance of a world point to a box at X_WB, the nearest point on its surface and the
// outward unit normal there (from the box towards the point).
double PointBox(const Eigen::Vector3d& p_W, const Eigen::Vector3d& half,
                const Eigen::Isometry3d& X_WB, Eigen::Vector3d* c_W, Eigen::Vector3d* n_W) {
  const Eigen::Vector3d p = X_WB.linear().transpose() * (p_W - X_WB.translation());
  const Eigen::Vector3d q = p.cwiseAbs() - half;
  Eigen::Vector3d c, n;
  double sd;
  if (q.maxCoeff() > 0.0) {
    c = p.cwiseMax(-half).cwiseMin(half);
    const Eigen::Vector3d delta = p - c;
    sd = delta.norm();
    n = delta / sd;
  } else {
    // Inside: the nearest face.
    int k = 0;
    q.maxCoeff(&k);
    c = p;
    c[k] = p[k] >= 0.0 ? half[k] : -half[k];
    n = Eigen::Vector3d::Zero();
    n[k] = p[k] >= 0.0 ? 1.0 : -1.0;
    sd = q[k];
  }
  *c_W = X_WB * c;
  *n_W = X_WB.linear() * n;
  return sd;
}

// A sphere (point core) against a box; `flip` when the box is A.
void PointAgainstBox(const ShapeGeometry& point, const Eigen::Isometry3d& X_WP,
                     const ShapeGeometry& box, const Eigen::Isometry3d& X_WB, bool flip,
                     DistancePair* out) {
  Eigen::Vector3d c, n;
  const double sd = PointBox(X_WP.translation(), box.box_half, X_WB, &c, &n);
  const Eigen::Vector3d on_sphere = X_WP.translation() - point.radius * n;
  out->distance = sd - point.radius;
  out->status = DistanceStatus::kOk;
  if (!flip) {
    out->n_W = n;
    out->p_WA = on_sphere;
    out->p_WB = c;
  } else {
    out->n_W = -n;
    out->p_WA = c;
    out->p_WB = on_sphere;
  }
}

// Do FCL's witness points reproduce its distance?
bool WitnessesAgree(double distance, const Eigen::Vector3d& p_A, const Eigen::Vector3d& p_B) {
  return std::abs((p_A - p_B).norm() - std::abs(distance)) <= 1e-9 + 1e-6 * std::abs(distance);
}

bool Projectable(Core core) { return core != Core::kConvex; }

// The point of a point, segment or box core nearest to x.
Eigen::Vector3d ProjectOnCore(const ShapeGeometry& g, const Eigen::Isometry3d& X,
                              const Eigen::Vector3d& x) {
  switch (g.core) {
    case Core::kPoint:
      return X.translation();
    case Core::kSegment: {
      Eigen::Vector3d p, q, c1, c2;
      AxisEnds(g, X, &p, &q);
      ClosestPointsOfSegments(x, x, p, q, &c1, &c2);
      return c2;
    }
    case Core::kBox: {
      const Eigen::Vector3d local = X.linear().transpose() * (x - X.translation());
      return X * Eigen::Vector3d(local.cwiseMax(-g.box_half).cwiseMin(g.box_half));
    }
    case Core::kConvex:
      break;
  }
  return x;
}

// The corners and edges of a point, segment or box core.
int Corners(const ShapeGeometry& g, const Eigen::Isometry3d& X, Eigen::Vector3d corners[8]) {
  if (g.core == Core::kBox) {
    for (int i = 0; i < 8; ++i) {
      corners[i] = X * Eigen::Vector3d((i & 1) ? g.box_half.x() : -g.box_half.x(),
                                       (i & 2) ? g.box_half.y() : -g.box_half.y(),
                                       (i & 4) ? g.box_half.z() : -g.box_half.z());
    }
    return 8;
  }
  AxisEnds(g, X, &corners[0], &corners[1]);
  return g.core == Core::kSegment ? 2 : 1;
}

// Edges as corner index pairs: the 12 of a box (corners differing in one bit), or the segment.
int Edges(const ShapeGeometry& g, int edges[12][2]) {
  if (g.core == Core::kBox) {
    int k = 0;
    for (int i = 0; i < 8; ++i) {
      for (int bit : {1, 2, 4}) {
        if (!(i & bit)) {
          edges[k][0] = i;
          edges[k][1] = i | bit;
          ++k;
        }
      }
    }
    return 12;
  }
  edges[0][0] = 0;
  edges[0][1] = g.core == Core::kSegment ? 1 : 0;
  return 1;
}

// Closest points of two separated point/segment/box cores, exactly: between separated convex
// polytopes the distance is attained at a corner (against the whole other core) or between two
// edges, so the smallest over those is it.
void ClosestFeatures(const ShapeGeometry& a, const Eigen::Isometry3d& X_WA, const ShapeGeometry& b,
                     const Eigen::Isometry3d& X_WB, Eigen::Vector3d* p_A, Eigen::Vector3d* p_B) {
  Eigen::Vector3d ca[8], cb[8];
  const int na = Corners(a, X_WA, ca), nb = Corners(b, X_WB, cb);
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    const double d2 = (x - y).squaredNorm();
    if (d2 < best) {
      best = d2;
      *p_A = x;
      *p_B = y;
    }
  };
  for (int i = 0; i < na; ++i) consider(ca[i], ProjectOnCore(b, X_WB, ca[i]));
  for (int j = 0; j < nb; ++j) consider(ProjectOnCore(a, X_WA, cb[j]), cb[j]);
  int ea[12][2], eb[12][2];
  const int ma = Edges(a, ea), mb = Edges(b, eb);
  for (int i = 0; i < ma; ++i) {
    for (int j = 0; j < mb; ++j) {
      Eigen::Vector3d x, y;
      ClosestPointsOfSegments(ca[ea[i][0]], ca[ea[i][1]], cb[eb[j][0]], cb[eb[j][1]], &x, &y);
      consider(x, y);
    }
  }
}

// Penetration of two overlapping convex cores by the separating-axis theorem: the smallest
// overlap over the face normals of both and the cross products of their edge directions is the
// penetration depth δ, exactly, and its axis the direction n (from B to A) to push A out. Returns
// −δ (a small positive number when the cores turn out to be apart) and witness points p_A on A,
// p_B on B with p_A − p_B = −δ·n: A's deepest vertex (or edge, or the middle of the touching
// faces) and its image across the overlap.
double SatPenetration(const Polytope& A, const Eigen::Isometry3d& X_WA, const Polytope& B,
                      const Eigen::Isometry3d& X_WB, CollisionWorkspaceData* ws,
                      Eigen::Vector3d* n_W, Eigen::Vector3d* p_A, Eigen::Vector3d* p_B) {
  std::vector<Eigen::Vector3d>& va = ws->vertices_a;
  std::vector<Eigen::Vector3d>& vb = ws->vertices_b;
  va.resize(A.vertices.size());
  vb.resize(B.vertices.size());
  for (std::size_t i = 0; i < va.size(); ++i) va[i] = X_WA * A.vertices[i];
  for (std::size_t i = 0; i < vb.size(); ++i) vb[i] = X_WB * B.vertices[i];
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_axis = Eigen::Vector3d::UnitZ();
  // The overlaps along an axis, up = b_hi − a_lo and down = a_hi − b_lo, only grow as more
  // vertices are projected: the two sets are scanned side by side, and once both partial overlaps
  // reach the best depth so far the axis cannot lower it and is left (most axes of two large
  // hulls are, after a few vertices). The axes that can are projected in full, so the result is
  // that of the full scan of every axis.
  // Along a polytope's own face normal its support is known in advance (the face's plane offset,
  // moved with the polytope): a lower bound on a_hi or b_hi from the start, less a margin far above
  // the rounding of either computation, so that a face that leaves the other polytope deep on its
  // inner side is left after a few vertices instead of a scan for the face's own vertices.
  constexpr double kSupportMargin = 1e-9;
  constexpr double inf = std::numeric_limits<double>::infinity();
  const std::size_t na = va.size(), nb = vb.size();
  UAMP_DEMAND(A.scan_order.size() == na && B.scan_order.size() == nb, "polytope scan order");
  UAMP_DEMAND(
      A.normal_support.size() == A.normals.size() && B.normal_support.size() == B.normals.size(),
      "polytope normal supports");
  auto test = [&](const Eigen::Vector3d& axis, double a_hi_bound, double b_hi_bound) {
    double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo;
    double b_lo = a_lo, b_hi = a_hi;
    for (std::size_t i = 0; i < std::max(na, nb); ++i) {
      if (i < na) {
        const double s = va[A.scan_order[i]].dot(axis);
        a_lo = std::min(a_lo, s);
        a_hi = std::max(a_hi, s);
      }
      if (i < nb) {
        const double s = vb[B.scan_order[i]].dot(axis);
        b_lo = std::min(b_lo, s);
        b_hi = std::max(b_hi, s);
      }
      if (std::max(b_hi, b_hi_bound) - a_lo >= best && std::max(a_hi, a_hi_bound) - b_lo >= best) {
        return;
      }
    }
    const double up = b_hi - a_lo;    // Push A along +axis.
    const double down = a_hi - b_lo;  // Push A along −axis.
    if (std::min(up, down) < best) {
      best = std::min(up, down);
      best_axis = up <= down ? axis : Eigen::Vector3d(-axis);
    }
  };
  for (std::size_t f = 0; f < A.normals.size(); ++f) {
    const Eigen::Vector3d axis = X_WA.linear() * A.normals[f];
    test(axis, A.normal_support[f] + X_WA.translation().dot(axis) - kSupportMargin, -inf);
  }
  for (std::size_t f = 0; f < B.normals.size(); ++f) {
    const Eigen::Vector3d axis = X_WB.linear() * B.normals[f];
    test(axis, -inf, B.normal_support[f] + X_WB.translation().dot(axis) - kSupportMargin);
  }
  // B's edge directions in the world, once (not once per edge of A).
  std::vector<Eigen::Vector3d>& db_W = ws->directions_b;
  db_W.resize(B.directions.size());
  for (std::size_t i = 0; i < db_W.size(); ++i) db_W[i] = X_WB.linear() * B.directions[i];
  for (const Eigen::Vector3d& da : A.directions) {
    const Eigen::Vector3d da_W = X_WA.linear() * da;
    for (const Eigen::Vector3d& db : db_W) {
      const Eigen::Vector3d cross = da_W.cross(db);
      const double length = cross.norm();
      if (length > 1e-9) test(cross / length, -inf, -inf);
    }
  }
  const Eigen::Vector3d& n = best_axis;
  const double depth = best;
  // The extreme sets: A's vertices deepest along −n, B's along +n.
  double a_min = std::numeric_limits<double>::infinity(), b_max = -a_min;
  for (const Eigen::Vector3d& p : va) a_min = std::min(a_min, p.dot(n));
  for (const Eigen::Vector3d& p : vb) b_max = std::max(b_max, p.dot(n));
  constexpr double kTie = 1e-9;
  Eigen::Vector3d first_a[2], first_b[2];
  int count_a = 0, count_b = 0;
  for (const Eigen::Vector3d& p : va) {
    if (p.dot(n) <= a_min + kTie) {
      if (count_a < 2) first_a[count_a] = p;
      ++count_a;
    }
  }
  for (const Eigen::Vector3d& p : vb) {
    if (p.dot(n) >= b_max - kTie) {
      if (count_b < 2) first_b[count_b] = p;
      ++count_b;
    }
  }
  Eigen::Vector3d pa;
  if (count_a == 1) {
    pa = first_a[0];  // A's vertex in B's face (or edge).
  } else if (count_b == 1) {
    pa = first_b[0] - depth * n;  // B's vertex in A's face.
  } else if (count_a == 2 && count_b == 2) {
    Eigen::Vector3d x, y;  // Edge against edge.
    ClosestPointsOfSegments(first_a[0], first_a[1], first_b[0], first_b[1], &x, &y);
    pa = x;
  } else {
    // Faces (or a face and an edge) against each other: the middle of the overlap of their
    // extents in the contact plane (exact for rectangles), on A's supporting plane.
    const Eigen::Vector3d seed = count_a >= 2 ? Eigen::Vector3d(first_a[1] - first_a[0])
                                              : Eigen::Vector3d(first_b[1] - first_b[0]);
    Eigen::Vector3d u = seed - seed.dot(n) * n;
    u = u.norm() > 1e-12 ? Eigen::Vector3d(u.normalized()) : Perpendicular(n);
    const Eigen::Vector3d v = n.cross(u);
    double lo[2][2], hi[2][2];  // [set][axis]
    for (int k = 0; k < 2; ++k) lo[0][k] = lo[1][k] = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 2; ++k) hi[0][k] = hi[1][k] = -std::numeric_limits<double>::infinity();
    auto widen = [&](int set, const Eigen::Vector3d& p) {
      const double c[2] = {p.dot(u), p.dot(v)};
      for (int k = 0; k < 2; ++k) {
        lo[set][k] = std::min(lo[set][k], c[k]);
        hi[set][k] = std::max(hi[set][k], c[k]);
      }
    };
    for (const Eigen::Vector3d& p : va) {
      if (p.dot(n) <= a_min + kTie) widen(0, p);
    }
    for (const Eigen::Vector3d& p : vb) {
      if (p.dot(n) >= b_max - kTie) widen(1, p);
    }
    // An edge against a face (a line contact): the middle of the part of the edge over the
    // face, so that the witness lies on the edge.
    auto clipped_middle = [&](const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, int face) {
      double t_lo = 0.0, t_hi = 1.0;
      const Eigen::Vector3d axes[2] = {u, v};
      for (int k = 0; k < 2; ++k) {
        const double c0 = x0.dot(axes[k]), dc = (x1 - x0).dot(axes[k]);
        if (std::abs(dc) < 1e-15) continue;
        double t0 = (lo[face][k] - c0) / dc, t1 = (hi[face][k] - c0) / dc;
        if (t0 > t1) std::swap(t0, t1);
        t_lo = std::max(t_lo, t0);
        t_hi = std::min(t_hi, t1);
      }
      const double t = t_lo <= t_hi ? 0.5 * (t_lo + t_hi) : 0.5;
      return Eigen::Vector3d(x0 + t * (x1 - x0));
    };
    if (count_b == 2) {
      pa = clipped_middle(first_b[0], first_b[1], 0) - depth * n;
    } else if (count_a == 2) {
      pa = clipped_middle(first_a[0], first_a[1], 1);
    } else {
      double middle[2];
      for (int k = 0; k < 2; ++k) {
        const double l = std::max(lo[0][k], lo[1][k]), h = std::min(hi[0][k], hi[1][k]);
        middle[k] = l <= h ? 0.5 * (l + h) : 0.5 * (lo[0][k] + hi[0][k]);
      }
      pa = a_min * n + middle[0] * u + middle[1] * v;
    }
  }
  *n_W = n;
  *p_A = pa;
  *p_B = pa + depth * n;
  return -depth;
}

}  // namespace

DistanceStatus PieceSignedDistance(const ShapeGeometry& a, int piece_a,
                                   const Eigen::Isometry3d& X_WA, const ShapeGeometry& b,
                                   int piece_b, const Eigen::Isometry3d& X_WB,
                                   const Eigen::Vector3d& centre_a, const Eigen::Vector3d& centre_b,
                                   double lower_bound, CollisionWorkspaceData* ws,
                                   DistancePair* out) {
  if (IsRound(a.core) && IsRound(b.core)) return RoundRound(a, X_WA, b, X_WB, out);
  if (a.core == Core::kPoint && b.core == Core::kBox) {
    PointAgainstBox(a, X_WA, b, X_WB, false, out);
    return DistanceStatus::kOk;
  }
  if (a.core == Core::kBox && b.core == Core::kPoint) {
    PointAgainstBox(b, X_WB, a, X_WA, true, out);
    return DistanceStatus::kOk;
  }
  // Polytope cores: FCL's GJK distance when separated, the separating-axis theorem otherwise.
  ++ws->stats.narrowphase_calls;
  double core_distance = 0.0;
  Eigen::Vector3d p1, p2;
  try {
    ws->distance_result.clear();
    fcl::distance(a.pieces[piece_a].get(), X_WA, b.pieces[piece_b].get(), X_WB,
                  ws->separation_request, ws->distance_result);
    core_distance = ws->distance_result.min_distance;
    p1 = ws->distance_result.nearest_points[0];
    p2 = ws->distance_result.nearest_points[1];
  } catch (...) {
    ++ws->stats.fcl_failures;
    return DistanceStatus::kFallback;
  }
  const double core_bound = lower_bound + a.radius + b.radius;
  if (std::isnan(core_distance)) {
    ++ws->stats.fcl_failures;
    return DistanceStatus::kFallback;
  }
  if (core_distance <= 0.0) {
    Eigen::Vector3d n;
    core_distance =
        SatPenetration(a.polytopes[piece_a], X_WA, b.polytopes[piece_b], X_WB, ws, &n, &p1, &p2);
    out->distance = core_distance - a.radius - b.radius;
    out->n_W = n;
    out->p_WA = p1 - a.radius * n;
    out->p_WB = p2 + b.radius * n;
    out->status = DistanceStatus::kOk;
    return DistanceStatus::kOk;
  }
  if (!std::isfinite(core_distance) || core_distance < core_bound - 1e-6 || !p1.allFinite() ||
      !p2.allFinite()) {
    ++ws->stats.fcl_failures;
    return DistanceStatus::kFallback;
  }
  bool consistent = WitnessesAgree(core_distance, p1, p2);
  if (core_distance > 0.0 && Projectable(a.core) && Projectable(b.core)) {
    // GJK's distance is exact but its witness points are not when features are parallel (a
    // level robot beside a wall): polish them by alternating projections, which converge to a
    // closest pair from FCL's nearly closest one.
    Eigen::Vector3d q1 = p1, q2 = p2;
    bool converged = false;
    for (int iteration = 0; iteration < 32 && !converged; ++iteration) {
      q2 = ProjectOnCore(b, X_WB, q1);
      const Eigen::Vector3d next = ProjectOnCore(a, X_WA, q2);
      converged = (next - q1).squaredNorm() < 1e-28;
      q1 = next;
    }
    // Nearly parallel features make projections crawl: then search the features exhaustively.
    if (!converged) ClosestFeatures(a, X_WA, b, X_WB, &q1, &q2);
    q2 = ProjectOnCore(b, X_WB, q1);
    const double gap = (q1 - q2).norm();
    if (gap <= core_distance + 1e-6) {
      core_distance = gap;
      p1 = q1;
      p2 = q2;
      consistent = true;
    }
  }
  const Eigen::Vector3d delta = p1 - p2;
  const double gap = delta.norm();
  Eigen::Vector3d n;
  DistanceStatus status = consistent ? DistanceStatus::kOk : DistanceStatus::kApproximateNormal;
  if (gap > kCoincident) {
    // d = nᵀ(p_A − p_B) with n from B to A: in penetration p_A lies beyond p_B along −n.
    n = (core_distance >= 0.0 ? 1.0 : -1.0) * delta / gap;
  } else if (b.core == Core::kBox) {
    // Touching cores: a box's face normal at the contact is the direction.
    Eigen::Vector3d c;
    PointBox(p1, b.box_half, X_WB, &c, &n);
  } else if (a.core == Core::kBox) {
    Eigen::Vector3d c;
    PointBox(p2, a.box_half, X_WA, &c, &n);
    n = -n;
  } else {
    status = DistanceStatus::kApproximateNormal;
    const Eigen::Vector3d axis = centre_a - centre_b;
    n = axis.norm() > kCoincident ? Eigen::Vector3d(axis.normalized()) : Eigen::Vector3d::UnitZ();
  }
  // Keep p_A − p_B = d·n exactly, also when FCL's witness points disagreed with its distance.
  if (!consistent) p2 = p1 - core_distance * n;
  out->distance = core_distance - a.radius - b.radius;
  out->n_W = n;
  out->p_WA = p1 - a.radius * n;
  out->p_WB = p2 + b.radius * n;
  out->status = status;
  return status;
}

bool NarrowInCollision(const ShapeGeometry& a, const Eigen::Isometry3d& X_WA,
                       const ShapeGeometry& b, const Eigen::Isometry3d& X_WB, double margin,
                       CollisionWorkspaceData* ws) {
  if ((IsRound(a.core) && IsRound(b.core)) || (a.core == Core::kPoint && b.core == Core::kBox) ||
      (a.core == Core::kBox && b.core == Core::kPoint)) {
    DistancePair pair;
    PieceSignedDistance(a, 0, X_WA, b, 0, X_WB, X_WA.translation(), X_WB.translation(),
                        -std::numeric_limits<double>::infinity(), ws, &pair);
    return pair.distance < margin;
  }
  ++ws->stats.narrowphase_calls;
  try {
    if (margin <= 0.0) {
      ws->collision_result.clear();
      fcl::collide(a.collision.get(), X_WA, b.collision.get(), X_WB, ws->collision_request,
                   ws->collision_result);
      return ws->collision_result.isCollision();
    }
    // Unsigned distance between the cores (or exact meshes), minus the radii.
    ws->distance_result.clear();
    fcl::distance(a.clearance.get(), X_WA, b.clearance.get(), X_WB, ws->clearance_request,
                  ws->distance_result);
    const double d = ws->distance_result.min_distance;
    if (std::isnan(d)) {
      ++ws->stats.fcl_failures;
      return true;
    }
    return d - a.radius - b.radius < margin;
  } catch (...) {
    ++ws->stats.fcl_failures;
    return true;
  }
}

bool ObbSeparated(const Eigen::Matrix3d& R_WA, const Eigen::Vector3d& c_WA,
                  const Eigen::Vector3d& half_a, const Eigen::Matrix3d& R_WB,
                  const Eigen::Vector3d& c_WB, const Eigen::Vector3d& half_b, double margin) {
  // Separating-axis test (Gottschalk et al.) of A against B grown by a ball of radius `margin`,
  // B expressed in A's frame: along a unit axis the grown B reaches `margin` farther; the edge
  // axes A_i × B_j have length sin θ_ij = √(1 − R_ij²). The small epsilon keeps near-parallel
  // edge axes from reporting a false separation.
  const Eigen::Vector3d& a = half_a;
  const Eigen::Vector3d& b = half_b;
  const Eigen::Matrix3d R = R_WA.transpose() * R_WB;
  const Eigen::Vector3d t = R_WA.transpose() * (c_WB - c_WA);
  Eigen::Matrix3d Q;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) Q(i, j) = std::abs(R(i, j)) + 1e-9;
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > a[i] + b[0] * Q(i, 0) + b[1] * Q(i, 1) + b[2] * Q(i, 2) + margin) {
      return true;
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double tj = t[0] * R(0, j) + t[1] * R(1, j) + t[2] * R(2, j);
    if (std::abs(tj) > a[0] * Q(0, j) + a[1] * Q(1, j) + a[2] * Q(2, j) + b[j] + margin) {
      return true;
    }
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = a[i1] * Q(i2, j) + a[i2] * Q(i1, j);
      const double rb = b[j1] * Q(i, j2) + b[j2] * Q(i, j1);
      const double grow =
          margin > 0.0 ? margin * std::sqrt(std::max(0.0, 1.0 - R(i, j) * R(i, j))) : 0.0;
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb + grow) return true;
    }
  }
  return false;
}

}  // namespace uamp::planner::detail
