// Narrow phase: closed forms for the pairs that have one (points and segments against points,
// segments and boxes; spheres and capsules are those cores grown by a radius), FCL for the rest.
//
// Why not FCL everywhere: FCL 0.7's signed distance runs libccd's EPA, which on curved shapes
// (spheres, capsules) converges slowly and, at tight tolerances, trips assertions that Debian's
// build keeps, aborting the process. Treating spheres and capsules as polytope cores grown by a
// radius is exact — sd(A, B) = sd(core_A, core_B) − r_A − r_B for any convex cores — and leaves FCL
// only polytope pairs, at its default tolerance, where no assertion fired in our stress tests.

#include <algorithm>
#include <cmath>

#include "collision_internal.h"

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

}  // namespace

DistanceStatus PieceSignedDistance(const ShapeGeometry& a, int piece_a,
                                   const Eigen::Isometry3d& X_WA, const ShapeGeometry& b,
                                   int piece_b, const Eigen::Isometry3d& X_WB,
                                   const Eigen::Vector3d& centre_a,
                                   const Eigen::Vector3d& centre_b, double lower_bound,
                                   CollisionWorkspaceData* ws, DistancePair* out) {
  if (IsRound(a.core) && IsRound(b.core)) return RoundRound(a, X_WA, b, X_WB, out);
  if (a.core == Core::kPoint && b.core == Core::kBox) {
    PointAgainstBox(a, X_WA, b, X_WB, false, out);
    return DistanceStatus::kOk;
  }
  if (a.core == Core::kBox && b.core == Core::kPoint) {
    PointAgainstBox(b, X_WB, a, X_WA, true, out);
    return DistanceStatus::kOk;
  }
  // Polytope cores through FCL (libccd GJK, EPA when they overlap).
  ++ws->stats.narrowphase_calls;
  double core_distance = 0.0;
  Eigen::Vector3d p1, p2;
  try {
    ws->distance_result.clear();
    fcl::distance(a.pieces[piece_a].get(), X_WA, b.pieces[piece_b].get(), X_WB,
                  ws->signed_request, ws->distance_result);
    core_distance = ws->distance_result.min_distance;
    p1 = ws->distance_result.nearest_points[0];
    p2 = ws->distance_result.nearest_points[1];
  } catch (...) {
    ++ws->stats.fcl_failures;
    return DistanceStatus::kFallback;
  }
  const double core_bound = lower_bound + a.radius + b.radius;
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
    for (int iteration = 0; iteration < 64; ++iteration) {
      q2 = ProjectOnCore(b, X_WB, q1);
      const Eigen::Vector3d next = ProjectOnCore(a, X_WA, q2);
      const double step = (next - q1).squaredNorm();
      q1 = next;
      if (step < 1e-26) break;
    }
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

bool ObbSeparated(const Eigen::Isometry3d& X_WA, const Eigen::Vector3d& half_a,
                  const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_b, double margin) {
  // Separating-axis test (Gottschalk et al.), B expressed in A's frame; A grown by the margin.
  // The small epsilon keeps near-parallel edge axes from reporting a false separation.
  const Eigen::Vector3d a = half_a.array() + margin;
  const Eigen::Vector3d& b = half_b;
  const Eigen::Matrix3d R = X_WA.linear().transpose() * X_WB.linear();
  const Eigen::Vector3d t = X_WA.linear().transpose() * (X_WB.translation() - X_WA.translation());
  Eigen::Matrix3d Q;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) Q(i, j) = std::abs(R(i, j)) + 1e-9;
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > a[i] + b[0] * Q(i, 0) + b[1] * Q(i, 1) + b[2] * Q(i, 2)) return true;
  }
  for (int j = 0; j < 3; ++j) {
    const double tj = t[0] * R(0, j) + t[1] * R(1, j) + t[2] * R(2, j);
    if (std::abs(tj) > a[0] * Q(0, j) + a[1] * Q(1, j) + a[2] * Q(2, j) + b[j]) return true;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = a[i1] * Q(i2, j) + a[i2] * Q(i1, j);
      const double rb = b[j1] * Q(i, j2) + b[j2] * Q(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb) return true;
    }
  }
  return false;
}

}  // namespace uamp::planner::detail
