#include "uamp/proto/exec_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "uamp/model/math.h"
#include "uamp/model/vkc.h"
#include "uamp/proto/sim_json.h"

namespace uamp::proto {

using Json = nlohmann::ordered_json;

namespace {

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Vector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Json out = Json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(Number(v[i]));
  return out;
}

// {"xyz": [...], "rpy": [...]} with the plan's intrinsic x-y-z angles.
Json Pose(const Eigen::Isometry3d& X) {
  const Eigen::Matrix<double, 6, 1> c = planner::BaseConfigurationFromPose(X);
  return Json{{"xyz", Vector(c.head<3>())}, {"rpy", Vector(c.tail<3>())}};
}

Json World(const sim::WorldObservation& w) {
  Json objects = Json::object();
  for (std::size_t i = 0; i < w.object_names.size() && i < w.X_WO.size(); ++i) {
    objects[w.object_names[i]] = Pose(w.X_WO[i]);
  }
  Json joints = Json::object();
  for (std::size_t j = 0; j < w.object_joint_names.size(); ++j) {
    joints[w.object_joint_names[j]] = Number(w.object_joint_values[static_cast<int>(j)]);
  }
  Json arm = Json::object();
  for (std::size_t j = 0; j < w.arm_joint_names.size(); ++j) {
    arm[w.arm_joint_names[j]] = Number(w.arm_q[static_cast<int>(j)]);
  }
  return Json{
      {"time_s", Number(w.time_s)},
      {"base", Pose(w.X_WB)},
      {"arm", std::move(arm)},
      {"gripper_m", Number(w.gripper_q)},
      {"held", w.held_object.empty() ? Json(nullptr) : Json(w.held_object + "/" + w.held_link)},
      {"objects", std::move(objects)},
      {"object_joints", std::move(joints)},
      {"position_error_m", Number(w.position_error_m)}};
}

}  // namespace

std::string ExecutionToJson(const exec::ExecutionResult& result, const std::string& task_name,
                            const ExecJsonOptions& options) {
  const auto timing = [&](double seconds) {
    return options.include_timing ? Number(seconds) : Json(0.0);
  };
  Json j;
  j["format"] = kExecutionFormat;
  j["task"] = task_name;
  j["status"] = exec::ExecutionStatusName(result.status);
  j["message"] = result.message;
  j["options"] = Json{{"max_replans_per_step", result.options.max_replans_per_step},
                      {"replan_budget_s", Number(result.options.replan_budget_s)}};
  j["plan_status"] = planner::PlanStatusName(result.plan.status);
  j["simulation_status"] = sim::SimulationStatusName(result.simulation.status);
  int failed = 0;
  for (const exec::Attempt& a : result.attempts) failed += a.success ? 0 : 1;
  int replanned = 0;
  for (const exec::Replan& r : result.replans) replanned += r.status == "success" ? 1 : 0;
  j["totals"] = Json{{"attempts", result.attempts.size()},
                     {"failed_attempts", failed},
                     {"replans", result.replans.size()},
                     {"successful_replans", replanned},
                     {"task_restarts", result.task_restarts},
                     {"simulated_s", Number(result.simulation.simulated_time_s)},
                     {"replan_time_s", timing(result.replan_time_s)}};
  Json attempts = Json::array();
  for (const exec::Attempt& a : result.attempts) {
    attempts.push_back(Json{{"index", a.flown},
                            {"task_step", a.task_step},
                            {"action", a.action},
                            {"plan", a.plan},
                            {"start_s", Number(a.start_s)},
                            {"end_s", Number(a.end_s)},
                            {"success", a.success},
                            {"message", a.message},
                            {"cut_short", a.cut_short},
                            {"monitor", a.monitor},
                            {"outcome", a.outcome},
                            {"observation", a.observation},
                            {"world", World(a.world)}});
  }
  j["attempts"] = std::move(attempts);
  Json replans = Json::array();
  for (const exec::Replan& r : result.replans) {
    replans.push_back(Json{{"index", r.index},
                           {"after_attempt", r.after_flown},
                           {"task_step", r.task_step},
                           {"trigger", r.trigger},
                           {"reason", r.reason},
                           {"time_s", Number(r.time_s)},
                           {"planning_time_s", timing(r.planning_time_s)},
                           {"latency_s", timing(r.latency_s)},
                           {"mode", r.mode},
                           {"status", r.status},
                           {"message", r.message},
                           {"steps", r.steps},
                           {"task_steps", r.task_steps},
                           {"recovery_steps", r.recovery_steps}});
  }
  j["replans"] = std::move(replans);
  j["faults"] = Json::parse(AppliedFaultsJson(result.simulation.faults));
  return j.dump(options.indent) + "\n";
}

}  // namespace uamp::proto
