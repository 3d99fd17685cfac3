#include "uamp/model_io/scene.h"

#include <stdexcept>
#include <utility>

#include "uamp/model/workspace.h"
#include "uamp/model_io/scene_object_model.h"
#include "uamp/model_io/urdf.h"

namespace uamp::planner {

PlanVariableMap SceneInstance::MapPlanVariables(std::vector<std::string> names) const {
  return PlanVariableMap(std::move(names), *robot.model, start.objects);
}

SceneInstance InstantiateScene(const Task& task) {
  SceneInstance scene;
  std::shared_ptr<const Model> robot_model = task.robot.model;
  RobotDeclaration declaration{task.robot.end_effector, task.robot.gripper_joint,
                               task.robot.arm_joints};
  if (!robot_model) {
    UrdfImport imported = LoadUrdfFile(task.robot.urdf_path);
    robot_model = imported.model;
    for (const std::string& w : imported.warnings) scene.warnings.push_back(w);
    if (declaration.end_effector.empty()) declaration.end_effector = imported.robot.end_effector;
    if (declaration.gripper_joint.empty()) {
      declaration.gripper_joint = imported.robot.gripper_joint;
    }
    if (declaration.arm_joints.empty()) declaration.arm_joints = imported.robot.arm_joints;
  }
  scene.robot.model = robot_model;
  scene.robot.end_effector_link = declaration.end_effector;
  scene.robot.gripper_joint = declaration.gripper_joint;
  scene.robot.arm_joints = declaration.arm_joints;
  if (scene.robot.end_effector_link.empty()) {
    throw std::invalid_argument("the robot declares no end-effector link");
  }
  WorldState& world = scene.start;
  world.X_W_base = task.start.X_WB;
  world.robot_q = robot_model->HomePositions();
  for (const auto& [name, value] : task.start.joints) {
    const auto j = robot_model->FindJoint(name);
    if (!j || robot_model->joint(*j).q_index < 0) {
      throw std::invalid_argument("the robot has no joint '" + name + "' to start from");
    }
    world.robot_q[robot_model->joint(*j).q_index] = value;
  }
  for (const std::string& w : task.warnings) scene.warnings.push_back(w);
  for (const SceneObject& object : task.scene) {
    ObjectState state;
    state.name = object.name;
    if (object.kind == ObjectKind::kUrdf) {
      if (object.model) {
        state.model = object.model;
      } else {
        UrdfImport imported = LoadUrdfFile(object.urdf_path);
        for (const std::string& w : imported.warnings) {
          scene.warnings.push_back(object.name + ": " + w);
        }
        state.model = imported.model;
      }
    } else {
      state.model = SingleLinkObjectModel(object);
    }
    state.q = state.model->HomePositions();
    for (const auto& [name, value] : object.joints) {
      const auto j = state.model->FindJoint(name);
      if (j && state.model->joint(*j).q_index >= 0) {
        state.q[state.model->joint(*j).q_index] = value;
      }
    }
    state.X_P_root = object.X_WO;
    state.movable = object.movable;
    world.objects.push_back(std::move(state));
  }
  world.base_angles = CanonicalBaseAngles(world.X_W_base);
  world.base_limits = TaskBaseLimits(TaskWorkspace(task, world.objects), world.base_angles);
  return scene;
}

}  // namespace uamp::planner
