#include "uamp/model/geometry_box.h"

namespace uamp::planner {

Eigen::AlignedBox3d GeometryBox_G(const Geometry& g) {
  Eigen::AlignedBox3d box;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  switch (g.type) {
    case GeometryType::kBox:
      half = 0.5 * g.box_size;
      break;
    case GeometryType::kCylinder:
      half = Eigen::Vector3d(g.radius, g.radius, 0.5 * g.length);
      break;
    case GeometryType::kSphere:
      half = Eigen::Vector3d::Constant(g.radius);
      break;
    case GeometryType::kCapsule:
      half = Eigen::Vector3d(g.radius, g.radius, 0.5 * g.length + g.radius);
      break;
    case GeometryType::kMesh:
      if (g.mesh) {
        for (const Eigen::Vector3d& v : g.mesh->vertices) box.extend(v);
      }
      return box;
  }
  box.extend(-half);
  box.extend(half);
  return box;
}

Eigen::AlignedBox3d TransformedBox(const Eigen::AlignedBox3d& box_A,
                                   const Eigen::Isometry3d& X_BA) {
  Eigen::AlignedBox3d box_B;
  if (box_A.isEmpty()) return box_B;
  for (int c = 0; c < 8; ++c) {
    box_B.extend(X_BA * box_A.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  }
  return box_B;
}

}  // namespace uamp::planner
