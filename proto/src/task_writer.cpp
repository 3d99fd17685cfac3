// planner::Task → canonical uamp.task/1 JSON.

#include <stdexcept>

#include "json_checks.h"
#include "task_json.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

using detail::Json;

Json Vector(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json Pose(const Eigen::Isometry3d& X) {
  Eigen::Quaterniond q(X.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // One of the two equal quaternions, for a stable text.
  return Json{{"xyz", Vector(X.translation())},
              {"quat", Json::array({q.x(), q.y(), q.z(), q.w()})}};
}

Json Tolerance(const planner::PoseTolerance& tolerance) {
  return Json{{"position", tolerance.position}, {"orientation", tolerance.orientation}};
}

Json JointValues(const std::map<std::string, double>& joints) {
  Json values = Json::object();
  for (const auto& [name, value] : joints) values[name] = value;
  return values;
}

Json Containers(const std::vector<planner::ContainerSpec>& containers) {
  Json json = Json::object();
  for (const planner::ContainerSpec& c : containers) {
    Json spec = Json::object();
    if (!c.joint.empty()) spec["joint"] = c.joint;
    if (!c.handle.empty()) spec["handle"] = c.handle;
    if (c.X_HE) spec["grasp"] = Pose(*c.X_HE);
    if (c.closed) spec["closed"] = *c.closed;
    if (c.open) spec["open"] = *c.open;
    spec["capacity"] = c.capacity;
    spec["height"] = c.height;
    json[c.link] = spec;
  }
  return json;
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
  if (!object.containers.empty()) json["containers"] = Containers(object.containers);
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
    Json json{{"action", "place"},
              {"object", step.object},
              {"pose", Pose(step.X_WO)},
              {"tolerance", Tolerance(step.tolerance)}};
    if (step.into_object)
      json["into"] = *step.into_object + (step.into_link ? "/" + *step.into_link : "");
    json["release"] = step.release;
    json["straight"] = step.straight;
    return json;
  }
  Json operator()(const planner::MoveJointStep& step) const {
    return Json{{"action", "move_joint"},
                {"object", step.object},
                {"joint", step.joint},
                {"to", step.to},
                {"tolerance", step.tolerance}};
  }
  Json operator()(const planner::ReleaseStep& step) const {
    return Json{{"action", "release"}, {"retreat", step.retreat}};
  }
};

Json Goal(const planner::GoalFact& goal) {
  switch (goal.kind) {
    case planner::GoalFact::Kind::kInside:
      return Json{
          {"inside", Json::array({goal.object, goal.target_object + "/" + goal.target_link})}};
    case planner::GoalFact::Kind::kOn:
      return Json{{"on", Json::array({goal.object, goal.target_object})}};
    case planner::GoalFact::Kind::kJoint:
      return Json{{"joint", Json::array({goal.object + "/" + goal.joint, goal.value})}};
    case planner::GoalFact::Kind::kHeld:
      return Json{{"held", goal.object}};
    case planner::GoalFact::Kind::kAt:
      return Json{{"at", Json{{"base", Pose(goal.X_WB)}}}};
  }
  return Json::object();
}

}  // namespace

Json detail::StepToJson(const planner::Step& step) { return std::visit(StepWriter{}, step); }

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
  for (const planner::Step& step : task.steps)
    json["steps"].push_back(std::visit(StepWriter{}, step));
  if (!task.goals.empty()) {
    json["goals"] = Json::array();
    for (const planner::GoalFact& goal : task.goals) json["goals"].push_back(Goal(goal));
    Json places = Json::object();
    for (const planner::PlaceHint& hint : task.places) {
      Json place{{"tolerance", Tolerance(hint.tolerance)}, {"straight", hint.straight}};
      if (hint.X_WO) place["pose"] = Pose(*hint.X_WO);
      if (hint.region_min_W)
        place["region"] =
            Json{{"min", Vector(*hint.region_min_W)}, {"max", Vector(*hint.region_max_W)}};
      places[hint.object] = place;
    }
    json["places"] = places;
  }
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
  if (!task.goals.empty()) {
    json["planner"]["symbolic_search"] = p.symbolic_search;
    json["planner"]["goal_attempts"] = p.goal_attempts;
  }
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
  // The disturbance and mismatch options only when set: a task without them keeps its canonical
  // form.
  if (s.wind_velocity) {
    const planner::WindVelocity& w = *s.wind_velocity;
    Json wind{{"mean_m_s", Vector(w.mean_W)}};
    if (w.gust) {
      wind["gust"] = Json{{"start_s", w.gust->start_s},
                          {"duration_s", w.gust->duration_s},
                          {"amplitude_m_s", w.gust->amplitude_m_s},
                          {"direction", Vector(w.gust->direction_W)}};
    }
    if (w.turbulence) {
      const planner::WindTurbulence& t = *w.turbulence;
      wind["turbulence"] = Json{{"sigma_m_s", Vector(t.sigma_m_s)},
                                {"length_scale_m", Vector(t.length_scale_m)},
                                {"seed", t.seed}};
      if (t.airspeed_m_s > 0.0) wind["turbulence"]["airspeed_m_s"] = t.airspeed_m_s;
    }
    json["simulation"]["wind_velocity"] = std::move(wind);
  }
  if (!(s.mismatch == planner::ModelMismatch{})) {
    const planner::ModelMismatch& m = s.mismatch;
    Json mismatch{{"mass_scale", m.mass_scale},
                  {"inertia_scale", m.inertia_scale},
                  {"com_offset_m", Vector(m.com_offset_B)},
                  {"thrust_scale", m.thrust_scale},
                  {"drag_torque_scale", m.drag_torque_scale},
                  {"motor_time_constant_scale", m.motor_time_constant_scale}};
    if (m.gimbal_rate_scale) mismatch["gimbal_rate_scale"] = *m.gimbal_rate_scale;
    json["simulation"]["mismatch"] = std::move(mismatch);
  }
  if (s.degraded_generator) {
    json["simulation"]["degraded_generator"] =
        Json{{"index", s.degraded_generator->index},
             {"thrust_scale", s.degraded_generator->thrust_scale}};
  }
  if (s.noise_scale != 1.0) json["simulation"]["noise_scale"] = s.noise_scale;
  if (!s.faults.empty()) {
    Json faults = Json::array();
    for (const planner::Fault& f : s.faults) {
      Json fault{{"type", std::string(planner::kFaultTypeNames[static_cast<int>(f.type)])}};
      if (f.at_s) fault["at_s"] = *f.at_s;
      if (f.before_step) fault["before_step"] = *f.before_step;
      switch (f.type) {
        case planner::FaultType::kObjectPoseOffset:
          fault["object"] = f.object;
          fault["translation_m"] = Vector(f.translation_m);
          fault["yaw_rad"] = f.yaw_rad;
          break;
        case planner::FaultType::kObjectJointValue:
          fault["object"] = f.object;
          fault["joint"] = f.joint;
          fault["value"] = f.value;
          break;
        case planner::FaultType::kJointFriction:
          fault["object"] = f.object;
          fault["joint"] = f.joint;
          fault["friction_scale"] = f.friction_scale;
          fault["damping_scale"] = f.damping_scale;
          break;
        case planner::FaultType::kGripForce:
          fault["scale"] = f.scale;
          fault["duration_s"] = f.duration_s;
          break;
        case planner::FaultType::kWindGust:
          fault["amplitude_m_s"] = f.amplitude_m_s;
          fault["duration_s"] = f.duration_s;
          fault["direction"] = Vector(f.direction_W);
          break;
        case planner::FaultType::kObjectMass:
          fault["object"] = f.object;
          fault["scale"] = f.scale;
          break;
      }
      faults.push_back(std::move(fault));
    }
    json["simulation"]["faults"] = std::move(faults);
  }
  // The extensions as ParseTask kept them: JSON text.
  detail::Parsed<Json> extensions =
      detail::ParseJson<Json>(task.extensions_json.empty() ? "{}" : task.extensions_json,
                              {.max_depth = 0, .collect_repeated_keys = false});
  if (!extensions.value) {
    throw std::invalid_argument("the task's extensions are not JSON: " +
                                FormatJsonSyntaxError(*extensions.syntax_error));
  }
  json["extensions"] = std::move(*extensions.value);
  return json.dump(2);
}

}  // namespace uamp::proto
