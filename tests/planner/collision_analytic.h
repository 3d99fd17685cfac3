#pragma once

// Closed-form signed distances of primitive pairs, to check the collision world against.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace uamp::test {

/// Signed distance from a point (in the box frame) to a box of half extents `half`.
inline double PointBoxSignedDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

/// Closest point to p on the segment [a, b].
inline Eigen::Vector3d ClosestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

/// Distance between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision Detection 5.1.9).
inline double SegmentSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                                     const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-15 && e <= 1e-15) return r.norm();
  if (a <= 1e-15) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-15) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-15 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

/// End points of a capsule's (or cylinder's) axis segment at pose X (axis = local z).
inline void AxisSegment(const Eigen::Isometry3d& X, double length, Eigen::Vector3d* a,
                        Eigen::Vector3d* b) {
  *a = X * Eigen::Vector3d(0, 0, -0.5 * length);
  *b = X * Eigen::Vector3d(0, 0, 0.5 * length);
}

/// Signed distance from a world point to a capsule at X.
inline double PointCapsuleSignedDistance(const Eigen::Vector3d& p, const Eigen::Isometry3d& X,
                                         double radius, double length) {
  Eigen::Vector3d a, b;
  AxisSegment(X, length, &a, &b);
  return (p - ClosestOnSegment(p, a, b)).norm() - radius;
}

/// Signed distance from a point (cylinder frame) to a cylinder along z.
inline double PointCylinderSignedDistance(const Eigen::Vector3d& p, double radius, double length) {
  const Eigen::Vector2d q(std::hypot(p.x(), p.y()) - radius, std::abs(p.z()) - 0.5 * length);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

}  // namespace uamp::test
