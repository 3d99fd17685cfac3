#pragma once

// The models of a task as the report draws them: the robot and one model per scene object
// (primitives and meshes as one-link models, like the planner's). Private to the report module.

#include <memory>
#include <string>
#include <vector>

#include "uamp/model/model.h"
#include "uamp/model/task.h"
#include "uamp/model/vkc.h"

namespace uamp::report {

struct SceneModels {
  planner::ChainRobot robot;
  std::vector<std::shared_ptr<const planner::Model>> objects;  // Task::scene order.
};

// Uses the task's loaded models; a URDF the task did not load is imported here. Throws
// std::invalid_argument (or planner::UrdfError) when a model cannot be had.
SceneModels LoadSceneModels(const planner::Task& task);

}  // namespace uamp::report
