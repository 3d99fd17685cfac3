#include "uamp/model/math.h"

#include <algorithm>
#include <cmath>

namespace uamp::planner {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  const double sin_pitch = std::clamp(-R(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sin_pitch);
  if (std::abs(sin_pitch) > 1.0 - 1e-12) {
    // Gimbal lock: only roll ± yaw is defined; put it all into yaw.
    const double yaw = std::atan2(-R(0, 1), R(1, 1));
    return {0.0, pitch, yaw};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d W = Skew(omega);
  if (theta < 1e-8) {
    return Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
  }
  const double a = std::sin(theta) / theta;
  const double b = (1.0 - std::cos(theta)) / (theta * theta);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d v = Vee(R - R.transpose());  // = 2 sin θ · axis
  const double cos_theta = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  // atan2 keeps full precision at every angle, unlike acos near 0 and π.
  const double theta = std::atan2(0.5 * v.norm(), cos_theta);
  if (theta < 1e-6) {
    // θ / (2 sin θ) ≈ ½ (1 + θ²/6).
    return 0.5 * (1.0 + theta * theta / 6.0) * v;
  }
  if (theta < M_PI - 1e-3) {
    return theta / (2.0 * std::sin(theta)) * v;
  }
  // Near π the antisymmetric part vanishes: R + Rᵀ = 2 cos θ I + 2 (1 − cos θ) a aᵀ gives the
  // axis from the column of largest norm; its sign comes from v.
  const Eigen::Matrix3d A =
      (0.5 * (R + R.transpose()) - cos_theta * Eigen::Matrix3d::Identity()) / (1.0 - cos_theta);
  int k = 0;
  A.diagonal().maxCoeff(&k);
  Eigen::Vector3d axis = A.col(k).normalized();
  if (axis.dot(v) < 0.0) axis = -axis;
  return theta * axis;
}

Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d W = Skew(omega);
  if (theta < 1e-5) {
    return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 12.0;
  }
  const double half = 0.5 * theta;
  const double coefficient = (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
  return Eigen::Matrix3d::Identity() - 0.5 * W + coefficient * W * W;
}

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotationFromRpy(rpy);
  X.translation() = xyz;
  return X;
}

Eigen::Matrix<double, 6, 1> PoseError(const Eigen::Isometry3d& X_actual,
                                      const Eigen::Isometry3d& X_target) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = X_actual.translation() - X_target.translation();
  e.tail<3>() = LogSO3(X_target.linear().transpose() * X_actual.linear());
  return e;
}

}  // namespace uamp::planner
