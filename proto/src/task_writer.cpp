// planner::Task → canonical uamp.task/1 JSON.

#include <stdexcept>

#include "json_checks.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

using detail::Json;

Json Vector(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json Pose(const Eigen::Isometry3d& X) {
  Eigen::Quaterniond q(X.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // One of the two equal quaternions, for a stable text.
  return Json{{"xyz", Vector(X.translation())}, {"quat", Json::array({q.x(), q.y(), q.z(), q.w()})}};
}

Json Tolerance(const planner::PoseTolerance& tolerance) {
  return Json{{"position", tolerance.position}, {"orientation", tolerance.orientation}};
}

Json JointValues(const std::map<std::string, double>& joints) {
  Json values = Json::object();
  for (const auto& [name, value] : joints) values[name] = value;
  return values;
}

Json Object(const planner::SceneObject& object) {
  Json json{{"name", object.name}};
  switch (object.kind) {
    case planner::ObjectKind::kUrdf:
      json["urdf"] = object.urdf_path;
      break;
    case planner::ObjectKind::kBox:
      json["box"] = Json{{"size", Vector(object.box_size)}};
      break;
    case planner::ObjectKind::kCylinder:
      json["cylinder"] = Json{{"radius", object.radius}, {"length", object.length}};
      break;
    case planner::ObjectKind::kSphere:
      json["sphere"] = Json{{"radius", object.radius}};
      break;
    case planner::ObjectKind::kMesh:
      json["mesh"] = Json{{"file", object.mesh_path}, {"scale", Vector(object.mesh_scale)}};
      break;
  }
  json["pose"] = Pose(object.X_WO);
  if (object.kind == planner::ObjectKind::kUrdf) json["joints"] = JointValues(object.joints);
  json["movable"] = object.movable;
  return json;
}

struct StepWriter {
  Json operator()(const planner::GotoStep& step) const {
    Json json{{"action", "goto"}};
    if (step.X_WB) json["base"] = Pose(*step.X_WB);
    if (step.X_WE) json["ee"] = Pose(*step.X_WE);
    json["tolerance"] = Tolerance(step.tolerance);
    return json;
  }
  Json operator()(const planner::PickStep& step) const {
    Json json{{"action", "pick"}, {"object", step.object}, {"link", step.link}};
    if (step.X_LE) json["grasp"] = Pose(*step.X_LE);
    return json;
  }
  Json operator()(const planner::PlaceStep& step) const {
    Json json{{"action", "place"}, {"object", step.object}, {"pose", Pose(step.X_WO)},
              {"tolerance", Tolerance(step.tolerance)}};
    if (step.into_object) json["into"] = *step.into_object + (step.into_link ? "/" + *step.into_link : "");
    json["release"] = step.release;
    json["straight"] = step.straight;
    return json;
  }
  Json operator()(const planner::MoveJointStep& step) const {
    return Json{{"action", "move_joint"}, {"object", step.object}, {"joint", step.joint},
                {"to", step.to},         {"tolerance", step.tolerance}};
  }
  Json operator()(const planner::ReleaseStep& step) const {
    return Json{{"action", "release"}, {"retreat", step.retreat}};
  }
};

}  // namespace

std::string TaskToJson(const planner::Task& task) {
  Json json{{"format", kTaskFormat}, {"name", task.name}};
  if (!task.robot.builtin_name.empty()) {
    json["robot"] = task.robot.builtin_name;
  } else {
    Json robot{{"urdf", task.robot.urdf_path}};
    if (!task.robot.end_effector.empty()) robot["end_effector"] = task.robot.end_effector;
    if (!task.robot.gripper_joint.empty()) robot["gripper_joint"] = task.robot.gripper_joint;
    robot["base"] = "floating";
    json["robot"] = robot;
  }
  json["start"] = Json{{"base", Pose(task.start.X_WB)}, {"joints", JointValues(task.start.joints)}};
  json["scene"] = Json::array();
  for (const planner::SceneObject& object : task.scene) json["scene"].push_back(Object(object));
  json["steps"] = Json::array();
  for (const planner::Step& step : task.steps) json["steps"].push_back(std::visit(StepWriter{}, step));
  const planner::PlannerOptions& p = task.planner;
  json["planner"] = Json{{"seed", p.seed},
                         {"sampler", p.sampler},
                         {"sampling_time_s", p.sampling_time_s},
                         {"optimizer", p.optimizer},
                         {"waypoints", p.waypoints},
                         {"time_limit_s", p.time_limit_s},
                         {"safety_distance", p.safety_distance},
                         {"velocity_weight", p.velocity_weight},
                         {"acceleration_weight", p.acceleration_weight},
                         {"mode", p.mode}};
  if (p.workspace) {
    json["planner"]["workspace"] =
        Json{{"min", Vector(p.workspace->min_W)}, {"max", Vector(p.workspace->max_W)}};
  }
  const planner::SimulationOptions& s = task.simulation;
  json["simulation"] = Json{{"seed", s.seed},
                            {"duration_margin_s", s.duration_margin_s},
                            {"noise", s.noise},
                            {"delay_s", s.delay_s},
                            {"wind", Vector(s.wind_W)},
                            {"physics_step_s", s.physics_step_s},
                            {"allocation", s.allocation},
                            {"downwash", s.downwash}};
  // The extensions as ParseTask kept them: JSON text.
  detail::Parsed<Json> extensions = detail::ParseJson<Json>(
      task.extensions_json.empty() ? "{}" : task.extensions_json,
      {.max_depth = 0, .collect_repeated_keys = false});
  if (!extensions.value) {
    throw std::invalid_argument("the task's extensions are not JSON: " +
                                FormatJsonSyntaxError(*extensions.syntax_error));
  }
  json["extensions"] = std::move(*extensions.value);
  return json.dump(2);
}

}  // namespace uamp::proto
