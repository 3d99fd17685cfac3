#pragma once

// Random attitudes, feasible wrenches and the test platform shared by the allocation tests
// (tests/control/allocation_test.cpp and the NLopt cross-check in tests/crosscheck/).

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <random>

#include "test_platform.h"
#include "uamp/control/allocation.h"

namespace uamp::control {

inline constexpr double kWrenchTolerance = 1e-6;  // Relative, as the issue asks.

inline double RelativeError(const Vector6d& achieved, const Vector6d& requested) {
  return (achieved - requested).norm() / std::max(requested.norm(), 1.0);
}

inline Eigen::Matrix3d Attitude(std::mt19937& rng, double tilt) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  const double yaw = u(rng);
  const double axis_angle = u(rng);
  const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.0);
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, axis))
      .toRotationMatrix();
}

inline Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// Is the arm-frame force f allowed by the gimbal limits and outside every cone (solver's angles)?
inline bool Admissible(const ControlAllocator& allocator, int i, const Eigen::Vector3d& f) {
  const Generator& g = allocator.platform().generator(i);
  const double T = f.norm();
  if (T > g.max_thrust || T < g.min_thrust) return false;
  const double beta = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  if (beta < g.twist.lower || beta > g.twist.upper) return false;
  if (!g.tilt.unbounded()) {
    const double alpha = std::atan2(-f.y(), f.z());
    bool inside = false;
    for (int k = -1; k <= 1; ++k) {
      const double a = alpha + 2 * M_PI * k;
      inside |= a >= g.tilt.lower && a <= g.tilt.upper;
    }
    if (!inside) return false;
  }
  for (const ControlAllocator::Cone& cone : allocator.cones(i)) {
    if (std::acos(std::clamp(cone.axis_A.dot(f) / T, -1.0, 1.0)) < cone.half_angle + 1e-3) {
      return false;
    }
  }
  return true;
}

// A wrench that is feasible by construction: every generator's force is admissible (limits and
// downwash cones with the solver's margin). Forces are spread around the hover direction of R_WB.
inline Vector6d FeasibleWrench(std::mt19937& rng, const ControlAllocator& allocator,
                               const Eigen::Matrix3d& R_WB) {
  const PlatformModel& platform = allocator.platform();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d up_B = R_WB.transpose() * Eigen::Vector3d::UnitZ();
  Eigen::Matrix<double, 12, 1> F;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = platform.generator(i);
    for (int attempt = 0;; ++attempt) {
      // Direction within ~50° of the world's up, magnitude 0.3–7 N.
      const Eigen::Vector3d direction_B = (up_B + 0.8 * u(rng) * RandomUnit(rng)).normalized();
      const Eigen::Vector3d f = g.R_BA.transpose() * direction_B * (0.3 + 6.7 * u(rng));
      if (Admissible(allocator, i, f)) {
        F.segment<3>(3 * i) = f;
        break;
      }
      if (attempt > 100000) {
        ADD_FAILURE() << "no admissible force found";
        break;
      }
    }
  }
  return allocator.allocation_matrix() * F;
}

inline PlatformModel TestPlatform(const test::TestUamOptions& o = {}) {
  return PlatformModel::FromModel(test::MakeTestUamModel(o));
}

inline const std::array<double, 4> kTilts = {0.0, M_PI / 4, 80.0 * M_PI / 180.0, M_PI};
inline const char* const kTiltNames[] = {"upright", "45°", "80°", "inverted"};

}  // namespace uamp::control
