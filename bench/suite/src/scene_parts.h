#pragma once

/// @file
/// Scene-building helpers shared by the suite's randomised variants (benchmark.cpp) and the task
/// generator (generator.cpp): a seeded draw of uniform numbers, planar moves, box objects. Internal
/// to the bench_suite library. Frames: W the world (z up); metres and radians.

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>

#include "uamp/model/task.h"

namespace uamp::planner::suite_detail {

/// Uniform numbers from one seed (std::mt19937): the same seed gives the same sequence.
class Draw {
 public:
  explicit Draw(std::uint32_t seed) : rng_(seed) {}
  double Symmetric(double range) { return Uniform(-range, range); }
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  }

 private:
  std::mt19937 rng_;
};

inline Eigen::Isometry3d Yaw(double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

// Translation, then yaw about the vertical through `pivot`.
inline Eigen::Isometry3d PlanarMove(const Eigen::Vector3d& translation, double yaw,
                                    const Eigen::Vector3d& pivot) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = pivot + translation;
  X = X * Yaw(yaw);
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  back.translation() = -pivot;
  return X * back;
}

inline bool IsGround(const SceneObject& object) {
  return object.kind == ObjectKind::kBox && object.box_size.head<2>().minCoeff() > 2.0;
}

inline SceneObject BoxObject(const std::string& name, const Eigen::Vector3d& size,
                             const Eigen::Vector3d& center) {
  SceneObject object;
  object.name = name;
  object.kind = ObjectKind::kBox;
  object.box_size = size;
  object.X_WO.translation() = center;
  return object;
}

inline std::string Fixed(double value, int digits = 3) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace uamp::planner::suite_detail
