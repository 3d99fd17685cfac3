#pragma once

// Tasks for the simulator's tests: the bundled robot in a small scene, built without the JSON layer.

#include <Eigen/Geometry>
#include <string>

#include "test_util.h"
#include "uamp/model/task.h"
#include "uamp/model_io/urdf.h"

namespace uamp::test {

/// The bundled UAM at X_WB over a floor (a static 6 m box whose top is at z = 0), arm at `arm`.
inline planner::Task RobotOverFloorTask(const Eigen::Vector3d& p_WB = Eigen::Vector3d(0, 0, 1.0),
                                        const Eigen::Vector3d& arm = Eigen::Vector3d::Zero()) {
  planner::Task task;
  task.name = "test";
  task.robot.builtin_name = "uam";
  task.robot.urdf_path = SourceDir() + "/models/uam.urdf";
  planner::UrdfImport imported = planner::LoadUrdfFile(task.robot.urdf_path);
  task.robot.model = imported.model;
  task.robot.end_effector = imported.robot.end_effector;
  task.robot.gripper_joint = imported.robot.gripper_joint;
  task.robot.arm_joints = imported.robot.arm_joints;
  task.start.X_WB = Eigen::Isometry3d::Identity();
  task.start.X_WB.translation() = p_WB;
  for (int j = 0; j < 3; ++j) task.start.joints[task.robot.arm_joints[j]] = arm[j];
  task.start.joints[task.robot.gripper_joint] = 0.0175;
  planner::SceneObject floor;
  floor.name = "floor";
  floor.kind = planner::ObjectKind::kBox;
  floor.box_size = Eigen::Vector3d(6, 6, 0.02);
  floor.X_WO.translation() = Eigen::Vector3d(0, 0, -0.01);
  task.scene.push_back(floor);
  return task;
}

/// Adds a URDF object from models/objects/<file>.
inline void AddUrdfObject(planner::Task* task, const std::string& name, const std::string& file,
                          const Eigen::Vector3d& p_WO, bool movable) {
  planner::SceneObject object;
  object.name = name;
  object.kind = planner::ObjectKind::kUrdf;
  object.urdf_path = SourceDir() + "/models/objects/" + file;
  object.model = planner::LoadUrdfFile(object.urdf_path).model;
  object.X_WO.translation() = p_WO;
  object.movable = movable;
  task->scene.push_back(object);
}

}  // namespace uamp::test
