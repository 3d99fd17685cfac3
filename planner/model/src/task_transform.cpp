#include "uamp/model/task_transform.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace uamp::planner {

Task TransformTask(const Task& task, const Eigen::Isometry3d& X_NW) {
  if (std::abs(X_NW.linear()(2, 2) - 1.0) > 1e-9) {
    throw std::invalid_argument(
        "a task can only be turned about z (gravity stays along -z); this transform tilts z");
  }
  Task moved = task;
  moved.start.X_WB = X_NW * task.start.X_WB;
  for (SceneObject& object : moved.scene) object.X_WO = X_NW * object.X_WO;
  for (Step& step : moved.steps) {
    if (auto* go = std::get_if<GotoStep>(&step)) {
      if (go->X_WB) go->X_WB = X_NW * *go->X_WB;
      if (go->X_WE) go->X_WE = X_NW * *go->X_WE;
    } else if (auto* place = std::get_if<PlaceStep>(&step)) {
      place->X_WO = X_NW * place->X_WO;
    }
  }
  moved.simulation.wind_W = X_NW.linear() * task.simulation.wind_W;
  if (task.planner.workspace) {
    const WorkspaceBox& box = *task.planner.workspace;
    WorkspaceBox turned{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                        Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p_W((corner & 1) ? box.max_W.x() : box.min_W.x(),
                                (corner & 2) ? box.max_W.y() : box.min_W.y(),
                                (corner & 4) ? box.max_W.z() : box.min_W.z());
      const Eigen::Vector3d p_N = X_NW * p_W;
      turned.min_W = turned.min_W.cwiseMin(p_N);
      turned.max_W = turned.max_W.cwiseMax(p_N);
    }
    moved.planner.workspace = turned;
  }
  return moved;
}

Eigen::Isometry3d PlanarTransform(const Eigen::Vector3d& p_NW, double yaw) {
  Eigen::Isometry3d X_NW = Eigen::Isometry3d::Identity();
  X_NW.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_NW.translation() = p_NW;
  return X_NW;
}

}  // namespace uamp::planner
