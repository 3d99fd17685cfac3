#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "json_value.h"
#include "task_json.h"
#include "uamp/proto/plan.h"

namespace uamp::proto {

using planner::PlanResult;
using planner::PlanStatus;
using planner::StepEvent;
using planner::StepPlan;
using detail::Json;

namespace {

// Non-finite numbers have no JSON form; they become null (and read back as NaN).
Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Vector(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(Number(v[i]));
  return a;
}

Json Pose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return Json{{"xyz", {X.translation().x(), X.translation().y(), X.translation().z()}},
              {"quat", {q.x(), q.y(), q.z(), q.w()}}};
}

Json Metrics(const planner::StepMetrics& m) {
  return Json{{"duration_s", Number(m.duration_s)},
              {"path_length", Number(m.path_length)},
              {"base_path_length_m", Number(m.base_path_length_m)},
              {"arm_path_length_rad", Number(m.arm_path_length_rad)},
              {"smoothness", Number(m.smoothness)},
              {"min_clearance_m", Number(m.min_clearance_m)},
              {"max_chain_error", Number(m.max_chain_error)},
              {"goal_error", Number(m.goal_error)},
              {"waypoints", m.waypoints},
              {"retries", m.retries},
              {"approach_candidates", m.approach_candidates},
              {"optimizer", m.optimizer},
              {"optimizer_outcome", m.optimizer_outcome}};
}

Json Step(const StepPlan& s, int index, bool timing) {
  Json j{{"index", index}, {"action", s.action}, {"status", planner::PlanStatusName(s.status)},
         {"message", s.message}};
  j["held"] = s.held_object.empty() ? Json(nullptr)
                                    : Json{{"object", s.held_object}, {"link", s.held_link}};
  j["joints"] = s.trajectory ? s.trajectory->variable_names() : std::vector<std::string>{};
  if (s.trajectory) {
    Json times = Json::array(), positions = Json::array(), velocities = Json::array();
    for (int k = 0; k < s.trajectory->num_knots(); ++k) {
      times.push_back(s.trajectory->knot_times()[k]);
      positions.push_back(Vector(s.trajectory->knot_positions()[k]));
      velocities.push_back(Vector(s.trajectory->knot_velocities()[k]));
    }
    j["trajectory"] = Json{{"times", times}, {"positions", positions}, {"velocities", velocities}};
  } else {
    j["trajectory"] = nullptr;
  }
  Json events = Json::array();
  for (const StepEvent& e : s.events) {
    Json event{{"kind", planner::StepEventName(e.kind)}, {"time_s", e.time_s}};
    if (!e.object.empty()) event["object"] = e.object;
    if (!e.link.empty()) event["link"] = e.link;
    events.push_back(event);
  }
  j["events"] = events;
  if (!s.target_joint.empty()) {
    j["target"] = Json{{"joint", s.target_joint},
                       {"value", s.target_joint_value},
                       {"tolerance", s.target_tolerance}};
  } else if (s.target_object_pose) {
    j["target"] = Json{{"object", s.held_object},
                       {"pose", Pose(*s.target_object_pose)},
                       {"tolerance", s.target_tolerance},
                       {"container", s.target_container}};
  } else {
    j["target"] = nullptr;
  }
  j["metrics"] = Metrics(s.metrics);
  if (timing) {
    j["timing"] = Json{{"planning_s", s.metrics.total_time_s},
                       {"sampling_s", s.metrics.sampling_time_s},
                       {"optimization_s", s.metrics.optimization_time_s}};
  }
  return j;
}

// Reading ---------------------------------------------------------------------------------------

[[noreturn]] void Fail(const std::string& pointer, const std::string& message) {
  throw std::invalid_argument(PrintableText(pointer) + ": " + PrintableText(message));
}

const Json& Member(const Json& j, const char* key, const std::string& pointer) {
  if (!j.is_object() || !j.contains(key)) Fail(pointer + "/" + key, "missing");
  return j.at(key);
}

double ReadNumber(const Json& j, const std::string& pointer) {
  if (j.is_null()) return std::nan("");
  if (!j.is_number()) Fail(pointer, "expected a number");
  return j.get<double>();
}

Eigen::VectorXd ReadVector(const Json& j, const std::string& pointer, std::size_t size) {
  if (!j.is_array() || j.size() != size) {
    Fail(pointer, "expected an array of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    v[static_cast<Eigen::Index>(i)] = ReadNumber(j[i], pointer + "/" + std::to_string(i));
  }
  return v;
}

std::string ReadString(const Json& j, const std::string& pointer) {
  if (!j.is_string()) Fail(pointer, "expected a string");
  return j.get<std::string>();
}

PlanStatus ReadStatus(const Json& j, const std::string& pointer) {
  const std::string name = ReadString(j, pointer);
  for (PlanStatus s : {PlanStatus::kSuccess, PlanStatus::kInvalidStart, PlanStatus::kInfeasible,
                       PlanStatus::kNoPath, PlanStatus::kCollision, PlanStatus::kTimeout,
                       PlanStatus::kCancelled, PlanStatus::kSkipped, PlanStatus::kInvalidTask}) {
    if (name == planner::PlanStatusName(s)) return s;
  }
  Fail(pointer, "unknown status \"" + name + "\"");
}

Json GoalPlanningJson(const planner::GoalPlanning& g) {
  auto steps = [](const std::vector<planner::Step>& list) {
    Json a = Json::array();
    for (const planner::Step& step : list) a.push_back(detail::StepToJson(step));
    return a;
  };
  Json attempts = Json::array();
  for (const planner::GoalAttempt& attempt : g.attempts) {
    attempts.push_back(
        Json{{"actions", attempt.actions},
             {"steps", steps(attempt.steps)},
             {"accepted", attempt.accepted},
             {"failed_step", attempt.failed_step >= 0 ? Json(attempt.failed_step) : Json(nullptr)},
             {"failed_fact", attempt.failed_fact},
             {"reason", attempt.reason}});
  }
  return Json{{"search", g.search},         {"initial_facts", g.initial_facts},
              {"goal_facts", g.goal_facts}, {"unreachable", g.unreachable},
              {"steps", steps(g.steps)},    {"attempts", attempts}};
}

}  // namespace

std::string PlanToJson(const PlanResult& plan, const std::string& task_name,
                       const PlanJsonOptions& options) {
  Json j{{"format", kPlanFormat}, {"task", task_name},
         {"status", planner::PlanStatusName(plan.status)}, {"message", plan.message}};
  j["failed_step"] = plan.failed_step >= 0 ? Json(plan.failed_step) : Json(nullptr);
  planner::StepMetrics totals;
  for (const StepPlan& s : plan.steps) {
    totals.path_length += s.metrics.path_length;
    totals.base_path_length_m += s.metrics.base_path_length_m;
    totals.arm_path_length_rad += s.metrics.arm_path_length_rad;
    totals.smoothness += s.metrics.smoothness;
  }
  j["totals"] = Json{{"duration_s", plan.duration_s},
                     {"path_length", totals.path_length},
                     {"base_path_length_m", totals.base_path_length_m},
                     {"arm_path_length_rad", totals.arm_path_length_rad},
                     {"smoothness", totals.smoothness}};
  if (options.include_timing) {
    j["timing"] = Json{{"planning_s", plan.planning_time_s},
                       {"sampling_s", plan.sampling_time_s},
                       {"optimization_s", plan.optimization_time_s}};
    if (plan.goal_planning) j["timing"]["symbolic_s"] = plan.goal_planning->symbolic_time_s;
  }
  j["warnings"] = plan.warnings;
  if (plan.goal_planning) j["goal_planning"] = GoalPlanningJson(*plan.goal_planning);
  Json steps = Json::array();
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    steps.push_back(Step(plan.steps[i], static_cast<int>(i), options.include_timing));
  }
  j["steps"] = steps;
  return j.dump(options.indent) + "\n";
}

namespace {

// A step as StepToJson writes it (every field explicit), for a goal plan's derived steps.
Eigen::Isometry3d ReadPose(const Json& pose, const std::string& p) {
  const Eigen::VectorXd xyz = ReadVector(Member(pose, "xyz", p), p + "/xyz", 3);
  const Eigen::VectorXd q = ReadVector(Member(pose, "quat", p), p + "/quat", 4);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = xyz;
  X.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  return X;
}

planner::PoseTolerance ReadTolerance(const Json& t, const std::string& p) {
  return {ReadNumber(Member(t, "position", p), p + "/position"),
          ReadNumber(Member(t, "orientation", p), p + "/orientation")};
}

planner::Step ReadDerivedStep(const Json& s, const std::string& p) {
  const std::string action = ReadString(Member(s, "action", p), p + "/action");
  auto text = [&](const char* key) { return ReadString(Member(s, key, p), p + "/" + key); };
  auto flag = [&](const char* key) {
    const Json& v = Member(s, key, p);
    if (!v.is_boolean()) Fail(p + "/" + key, "expected true or false");
    return v.get<bool>();
  };
  if (action == "goto") {
    planner::GotoStep step;
    if (s.contains("base")) step.X_WB = ReadPose(s["base"], p + "/base");
    if (s.contains("ee")) step.X_WE = ReadPose(s["ee"], p + "/ee");
    step.tolerance = ReadTolerance(Member(s, "tolerance", p), p + "/tolerance");
    return step;
  }
  if (action == "pick") {
    planner::PickStep step;
    step.object = text("object");
    step.link = text("link");
    if (s.contains("grasp")) step.X_LE = ReadPose(s["grasp"], p + "/grasp");
    return step;
  }
  if (action == "place") {
    planner::PlaceStep step;
    step.object = text("object");
    step.X_WO = ReadPose(Member(s, "pose", p), p + "/pose");
    step.tolerance = ReadTolerance(Member(s, "tolerance", p), p + "/tolerance");
    if (s.contains("into")) {
      const std::string into = ReadString(s["into"], p + "/into");
      const std::size_t slash = into.find('/');
      step.into_object = into.substr(0, slash);
      if (slash != std::string::npos) step.into_link = into.substr(slash + 1);
    }
    step.release = flag("release");
    step.straight = flag("straight");
    return step;
  }
  if (action == "move_joint") {
    planner::MoveJointStep step;
    step.object = text("object");
    step.joint = text("joint");
    step.to = ReadNumber(Member(s, "to", p), p + "/to");
    step.tolerance = ReadNumber(Member(s, "tolerance", p), p + "/tolerance");
    return step;
  }
  if (action == "release") {
    planner::ReleaseStep step;
    step.retreat = ReadNumber(Member(s, "retreat", p), p + "/retreat");
    return step;
  }
  Fail(p + "/action", "unknown action \"" + action + "\"");
}

// What the simulator needs of a goal plan's record: the derived steps.
void ReadGoalPlanning(const Json& g, PlanResult* plan) {
  const std::string p = "/goal_planning";
  planner::GoalPlanning planning;
  if (g.contains("search")) planning.search = ReadString(g["search"], p + "/search");
  if (g.contains("unreachable"))
    planning.unreachable = ReadString(g["unreachable"], p + "/unreachable");
  const Json& steps = Member(g, "steps", p);
  if (!steps.is_array()) Fail(p + "/steps", "expected an array of steps");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    planning.steps.push_back(ReadDerivedStep(steps[i], p + "/steps/" + std::to_string(i)));
  }
  plan->goal_planning = std::move(planning);
}

PlanResult ReadPlan(const Json& j) {
  if (!j.is_object()) Fail("", "a plan document is a JSON object");
  if (ReadString(Member(j, "format", ""), "/format") != kPlanFormat) {
    Fail("/format", std::string("expected \"") + kPlanFormat + "\"");
  }
  PlanResult plan;
  plan.status = ReadStatus(Member(j, "status", ""), "/status");
  if (j.contains("message")) plan.message = ReadString(j["message"], "/message");
  if (j.contains("failed_step") && !j["failed_step"].is_null()) {
    const Json& f = j["failed_step"];
    if (!f.is_number_integer() || f.get<std::int64_t>() < 0 ||
        f.get<std::int64_t>() > std::numeric_limits<int>::max()) {
      Fail("/failed_step", "expected a step index (an integer >= 0) or null");
    }
    plan.failed_step = static_cast<int>(f.get<std::int64_t>());
  }
  if (j.contains("warnings")) {
    const Json& warnings = j["warnings"];
    if (!warnings.is_array()) Fail("/warnings", "expected an array of strings");
    for (std::size_t k = 0; k < warnings.size(); ++k) {
      plan.warnings.push_back(ReadString(warnings[k], "/warnings/" + std::to_string(k)));
    }
  }
  const Json& steps = Member(j, "steps", "");
  if (!steps.is_array()) Fail("/steps", "expected an array");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string p = "/steps/" + std::to_string(i);
    const Json& s = steps[i];
    StepPlan step;
    step.action = ReadString(Member(s, "action", p), p + "/action");
    step.status = ReadStatus(Member(s, "status", p), p + "/status");
    if (s.contains("message")) step.message = ReadString(s["message"], p + "/message");
    if (s.contains("held") && !s["held"].is_null()) {
      step.held_object = ReadString(Member(s["held"], "object", p + "/held"), p + "/held/object");
      step.held_link = ReadString(Member(s["held"], "link", p + "/held"), p + "/held/link");
    }
    const Json& joints = Member(s, "joints", p);
    if (!joints.is_array()) Fail(p + "/joints", "expected an array of joint names");
    std::vector<std::string> names;
    for (std::size_t k = 0; k < joints.size(); ++k) {
      names.push_back(ReadString(joints[k], p + "/joints/" + std::to_string(k)));
    }
    const std::size_t n = names.size();
    if (s.contains("trajectory") && !s["trajectory"].is_null()) {
      const std::string tp = p + "/trajectory";
      const Json& t = s["trajectory"];
      const Json& times = Member(t, "times", tp);
      const Json& positions = Member(t, "positions", tp);
      const Json& velocities = Member(t, "velocities", tp);
      if (!times.is_array() || !positions.is_array() || !velocities.is_array() ||
          positions.size() != times.size() || velocities.size() != times.size()) {
        Fail(tp, "times, positions and velocities must be arrays of the same length");
      }
      std::vector<double> tk;
      std::vector<Eigen::VectorXd> qk, vk;
      for (std::size_t k = 0; k < times.size(); ++k) {
        const std::string kp = "/" + std::to_string(k);
        tk.push_back(ReadNumber(times[k], tp + "/times" + kp));
        qk.push_back(ReadVector(positions[k], tp + "/positions" + kp, n));
        vk.push_back(ReadVector(velocities[k], tp + "/velocities" + kp, n));
      }
      try {
        step.trajectory.emplace(std::move(tk), std::move(qk), std::move(vk), std::move(names));
      } catch (const std::invalid_argument& e) {
        Fail(tp, e.what());
      }
    }
    if (s.contains("events")) {
      if (!s["events"].is_array()) Fail(p + "/events", "expected an array of events");
      for (std::size_t k = 0; k < s["events"].size(); ++k) {
        const std::string ep = p + "/events/" + std::to_string(k);
        const Json& e = s["events"][k];
        StepEvent event;
        const std::string kind = ReadString(Member(e, "kind", ep), ep + "/kind");
        bool known = false;
        for (StepEvent::Kind c : {StepEvent::Kind::kGripperClose, StepEvent::Kind::kAttach,
                                  StepEvent::Kind::kGripperOpen, StepEvent::Kind::kDetach}) {
          if (kind == planner::StepEventName(c)) {
            event.kind = c;
            known = true;
          }
        }
        if (!known) Fail(ep + "/kind", "unknown event \"" + kind + "\"");
        event.time_s = ReadNumber(Member(e, "time_s", ep), ep + "/time_s");
        if (e.contains("object")) event.object = ReadString(e["object"], ep + "/object");
        if (e.contains("link")) event.link = ReadString(e["link"], ep + "/link");
        step.events.push_back(event);
      }
    }
    if (s.contains("target") && !s["target"].is_null()) {
      const Json& t = s["target"];
      const std::string tp = p + "/target";
      if (t.contains("joint")) {
        step.target_joint = ReadString(t["joint"], tp + "/joint");
        step.target_joint_value = ReadNumber(Member(t, "value", tp), tp + "/value");
      } else {
        const Json& pose = Member(t, "pose", tp);
        const Eigen::VectorXd xyz = ReadVector(Member(pose, "xyz", tp + "/pose"), tp + "/pose/xyz", 3);
        const Eigen::VectorXd q = ReadVector(Member(pose, "quat", tp + "/pose"), tp + "/pose/quat", 4);
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = xyz;
        X.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
        step.target_object_pose = X;
        if (t.contains("container")) step.target_container = ReadString(t["container"], tp + "/container");
      }
      if (t.contains("tolerance")) step.target_tolerance = ReadNumber(t["tolerance"], tp + "/tolerance");
    }
    if (step.trajectory) plan.duration_s += step.trajectory->duration();
    plan.steps.push_back(std::move(step));
  }
  if (j.contains("goal_planning")) ReadGoalPlanning(j["goal_planning"], &plan);
  return plan;
}

}  // namespace

PlanResult PlanFromJson(const JsonValue& document) { return ReadPlan(*document.impl().Ordered()); }

PlanResult PlanFromJson(std::string_view text) {
  // No depth limit and no repeated-key check: the plan reader has never had them.
  detail::Parsed<Json> parsed =
      detail::ParseJson<Json>(text, {.max_depth = 0, .collect_repeated_keys = false});
  if (!parsed.value) {
    Fail(parsed.syntax_error->pointer,
         "not valid JSON: " + FormatJsonSyntaxError(*parsed.syntax_error));
  }
  return ReadPlan(*parsed.value);
}

}  // namespace uamp::proto
