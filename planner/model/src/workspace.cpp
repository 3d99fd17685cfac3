#include "uamp/model/workspace.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uamp/model/kinematics.h"

namespace uamp::planner {
namespace {

// Radius of a sphere about the geometry's frame origin that contains it.
double BoundingRadius(const Geometry& g) {
  switch (g.type) {
    case GeometryType::kBox:
      return 0.5 * g.box_size.norm();
    case GeometryType::kCylinder:
      return std::hypot(g.radius, 0.5 * g.length);
    case GeometryType::kSphere:
      return g.radius;
    case GeometryType::kCapsule:
      return g.radius + 0.5 * g.length;
    case GeometryType::kMesh: {
      double r = 0.0;
      if (g.mesh) {
        for (const Eigen::Vector3d& v : g.mesh->vertices) r = std::max(r, v.norm());
      }
      return r;
    }
  }
  return 0.0;
}

struct BoxBuilder {
  Eigen::Vector3d min_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max_W = -min_W;
  void Add(const Eigen::Vector3d& p_W, double radius) {
    min_W = min_W.cwiseMin(p_W - Eigen::Vector3d::Constant(radius));
    max_W = max_W.cwiseMax(p_W + Eigen::Vector3d::Constant(radius));
  }
};

double CanonicalAngle(double angle) {
  // atan2's range is [−π, π]: −π and π are one attitude; keep π.
  return angle <= -M_PI ? angle + 2.0 * M_PI : angle;
}

}  // namespace

std::vector<WorkspacePoint> WorkspacePoints(const Task& task) {
  using Source = WorkspacePoint::Source;
  std::vector<WorkspacePoint> points;
  points.push_back({Source::kStart, -1, task.start.X_WB.translation()});
  for (std::size_t i = 0; i < task.scene.size(); ++i) {
    points.push_back({Source::kObject, static_cast<int>(i), task.scene[i].X_WO.translation()});
  }
  for (std::size_t i = 0; i < task.steps.size(); ++i) {
    const int index = static_cast<int>(i);
    if (const auto* go = std::get_if<GotoStep>(&task.steps[i])) {
      if (go->X_WB) points.push_back({Source::kGotoBase, index, go->X_WB->translation()});
      if (go->X_WE) points.push_back({Source::kGotoEndEffector, index, go->X_WE->translation()});
    } else if (const auto* place = std::get_if<PlaceStep>(&task.steps[i])) {
      points.push_back({Source::kPlaceTarget, index, place->X_WO.translation()});
    }
  }
  return points;
}

WorkspaceBox TaskWorkspace(const Task& task, const std::vector<ObjectState>& objects) {
  if (task.planner.workspace) return *task.planner.workspace;
  BoxBuilder box;
  for (const WorkspacePoint& point : WorkspacePoints(task)) box.Add(point.p_W, 0.0);
  for (const ObjectState& object : objects) {
    if (!object.model) continue;
    KinematicsData data = MakeKinematicsData(*object.model);
    // Scene objects start in the world (InstantiateScene): X_P_root is their world pose.
    CalcForwardKinematics(*object.model, object.X_P_root, object.q, &data);
    for (int l = 0; l < object.model->num_links(); ++l) {
      for (const Shape& shape : object.model->link(l).collisions) {
        const Eigen::Isometry3d X_WG = data.X_WL[l] * shape.X_LG;
        box.Add(X_WG.translation(), BoundingRadius(shape.geometry));
      }
    }
  }
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(kWorkspaceMargin);
  // Never beyond the bound of an explicit box: a start or an object 1e300 m away stays outside
  // the base's limits (an invalid start) instead of making them meaningless.
  const Eigen::Vector3d bound = Eigen::Vector3d::Constant(kMaxWorkspaceCoordinate);
  const Eigen::Vector3d min_W = (box.min_W - margin).cwiseMax(-bound).cwiseMin(bound - margin);
  const Eigen::Vector3d max_W = (box.max_W + margin).cwiseMin(bound).cwiseMax(min_W + margin);
  return WorkspaceBox{min_W, max_W};
}

BaseLimits TaskBaseLimits(const WorkspaceBox& box, const Eigen::Vector3d& start_angles) {
  BaseLimits limits = BaseLimits::Default();
  limits.lower.head<3>() = box.min_W;
  limits.upper.head<3>() = box.max_W;
  for (int i : {3, 5}) {
    limits.lower[i] = start_angles[i - 3] - 2.0 * M_PI;
    limits.upper[i] = start_angles[i - 3] + 2.0 * M_PI;
  }
  return limits;
}

Eigen::Vector3d CanonicalBaseAngles(const Eigen::Isometry3d& X_WB) {
  const Eigen::Matrix<double, 6, 1> x = BaseConfigurationFromPose(X_WB);
  return Eigen::Vector3d(CanonicalAngle(x[3]), x[4], CanonicalAngle(x[5]));
}

}  // namespace uamp::planner
