// The report page: the embedded data (models, planned replay, simulation time series) as one JSON
// document inside the HTML template, with the page's code and the vendored libraries inlined.

#include "uamp/report/report.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "uamp/model/kinematics.h"
#include "uamp/model_io/scene.h"

namespace uamp::report {
namespace assets {
extern const std::string_view kPageHtml;
extern const std::string_view kPageCss;
extern const std::string_view kPageJs;
extern const std::string_view kThreeJs;
extern const std::string_view kUplotJs;
extern const std::string_view kUplotCss;
}  // namespace assets

namespace {

using Json = nlohmann::ordered_json;
using planner::GeometryType;
using planner::Model;

// Rounded so that the page stays small: 10 µm / 10 µrad.
double R5(double v) { return std::isfinite(v) ? std::round(v * 1e5) / 1e5 : 0.0; }
double R4(double v) { return std::isfinite(v) ? std::round(v * 1e4) / 1e4 : 0.0; }

Json Vec(const Eigen::Vector3d& v) { return Json::array({R5(v.x()), R5(v.y()), R5(v.z())}); }
Json Quat(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return Json::array({R5(q.x()), R5(q.y()), R5(q.z()), R5(q.w())});
}

class MeshTable {
 public:
  explicit MeshTable(int max_triangles) : max_triangles_(max_triangles) {}
  int Add(const planner::TriangleMesh& mesh) {
    for (std::size_t i = 0; i < added_.size(); ++i) {
      if (added_[i] == &mesh) return static_cast<int>(i);
    }
    Json vertices = Json::array();
    for (const Eigen::Vector3d& v : mesh.vertices) {
      vertices.push_back(R4(v.x()));
      vertices.push_back(R4(v.y()));
      vertices.push_back(R4(v.z()));
    }
    Json triangles = Json::array();
    for (const Eigen::Vector3i& t : mesh.triangles) {
      triangles.push_back(t.x());
      triangles.push_back(t.y());
      triangles.push_back(t.z());
    }
    json_.push_back(Json{{"v", std::move(vertices)}, {"i", std::move(triangles)}});
    added_.push_back(&mesh);
    return static_cast<int>(added_.size()) - 1;
  }
  int max_triangles() const { return max_triangles_; }
  Json& json() { return json_; }

 private:
  int max_triangles_;
  std::vector<const planner::TriangleMesh*> added_;
  Json json_ = Json::array();
};

void AddShapes(const planner::Shape& shape, MeshTable* meshes, Json* out) {
  const planner::Geometry& g = shape.geometry;
  Json s{{"p", Vec(shape.X_LG.translation())}, {"q", Quat(shape.X_LG.linear())}};
  switch (g.type) {
    case GeometryType::kBox:
      s["type"] = "box";
      s["size"] = Vec(g.box_size);
      break;
    case GeometryType::kCylinder:
      s["type"] = "cylinder";
      s["radius"] = R5(g.radius);
      s["length"] = R5(g.length);
      break;
    case GeometryType::kSphere:
      s["type"] = "sphere";
      s["radius"] = R5(g.radius);
      break;
    case GeometryType::kCapsule:
      s["type"] = "capsule";
      s["radius"] = R5(g.radius);
      s["length"] = R5(g.length);
      break;
    case GeometryType::kMesh: {
      if (g.mesh && static_cast<int>(g.mesh->triangles.size()) <= meshes->max_triangles()) {
        s["type"] = "mesh";
        s["mesh"] = meshes->Add(*g.mesh);
      } else {
        // Too large (or not loaded): its convex pieces, when there are any.
        for (const auto& piece : g.convex_pieces) {
          if (!piece) continue;
          Json p = s;
          p["type"] = "mesh";
          p["mesh"] = meshes->Add(*piece);
          out->push_back(std::move(p));
        }
        return;
      }
      break;
    }
  }
  out->push_back(std::move(s));
}

const char* JointType(planner::JointType type) { return planner::JointTypeName(type); }

Json ModelJson(const Model& model, MeshTable* meshes) {
  Json links = Json::array();
  for (const planner::Link& link : model.links()) {
    Json shapes = Json::array();
    const std::vector<planner::Shape>& drawn =
        link.visuals.empty() ? link.collisions : link.visuals;
    for (const planner::Shape& shape : drawn) AddShapes(shape, meshes, &shapes);
    links.push_back(Json{{"name", link.name}, {"shapes", std::move(shapes)}});
  }
  Json joints = Json::array();
  for (const planner::Joint& j : model.joints()) {
    Json joint{
        {"name", j.name},        {"type", JointType(j.type)},       {"parent", j.parent_link},
        {"child", j.child_link}, {"p", Vec(j.X_PJ.translation())},  {"q", Quat(j.X_PJ.linear())},
        {"axis", Vec(j.axis_J)}, {"cp", Vec(j.X_JC.translation())}, {"cq", Quat(j.X_JC.linear())},
        {"qi", j.q_index}};
    if (j.mimic) {
      joint["mimic"] = Json::array({j.mimic->source_joint, j.mimic->multiplier, j.mimic->offset});
    }
    joints.push_back(std::move(joint));
  }
  return Json{{"name", model.name()},         {"root", model.root_link()},
              {"links", std::move(links)},    {"joints", std::move(joints)},
              {"order", model.joint_order()}, {"positions", model.PositionNames()}};
}

Json PlannedJson(const std::vector<PlannedFrame>& frames, const planner::SceneInstance& scene,
                 const planner::Task& task, double rate_hz) {
  Json columns = Json::array({"t", "step"});
  for (const char* name : planner::kVirtualBaseJointNames) columns.push_back(name);
  for (const std::string& name : scene.robot.model->PositionNames()) columns.push_back(name);
  for (std::size_t i = 0; i < scene.start.objects.size(); ++i) {
    const std::string& object = task.scene[i].name;
    for (const std::string& name : scene.start.objects[i].model->PositionNames())
      columns.push_back(object + "/" + name);
    for (const char* field : {"@x", "@y", "@z", "@qx", "@qy", "@qz", "@qw", "@held"}) {
      columns.push_back(object + "/" + field);
    }
  }
  Json data = Json::array();
  for (const PlannedFrame& f : frames) {
    Json row = Json::array({R4(f.time_s), f.step});
    for (int k = 0; k < 6; ++k) row.push_back(R5(f.base[k]));
    for (Eigen::Index k = 0; k < f.robot_q.size(); ++k) row.push_back(R5(f.robot_q[k]));
    for (std::size_t i = 0; i < f.object_q.size(); ++i) {
      for (Eigen::Index k = 0; k < f.object_q[i].size(); ++k) row.push_back(R5(f.object_q[i][k]));
      const Eigen::Isometry3d& X = f.X_W_object[i];
      for (const auto& v : Vec(X.translation())) row.push_back(v);
      for (const auto& v : Quat(X.linear())) row.push_back(v);
      row.push_back(f.held_rigidly[i] ? 1 : 0);
    }
    data.push_back(std::move(row));
  }
  return Json{{"rate_hz", rate_hz}, {"columns", std::move(columns)}, {"data", std::move(data)}};
}

Json StepsJson(const planner::PlanResult& plan) {
  Json steps = Json::array();
  double t0 = 0.0;
  for (std::size_t s = 0; s < plan.steps.size(); ++s) {
    const planner::StepPlan& step = plan.steps[s];
    const double duration = step.trajectory ? step.trajectory->duration() : 0.0;
    Json events = Json::array();
    for (const planner::StepEvent& e : step.events) {
      events.push_back(Json{{"kind", planner::StepEventName(e.kind)}, {"t", R4(t0 + e.time_s)}});
    }
    const planner::StepMetrics& m = step.metrics;
    Json derived_from;
    if (plan.goal_planning && !plan.goal_planning->attempts.empty() &&
        s < plan.goal_planning->attempts.back().actions.size()) {
      derived_from = plan.goal_planning->attempts.back().actions[s];
    }
    steps.push_back(
        Json{{"index", s},
             {"action", step.action},
             {"status", planner::PlanStatusName(step.status)},
             {"message", step.message},
             {"held", step.held_object.empty() ? "" : step.held_object + "/" + step.held_link},
             {"t0", R4(t0)},
             {"t1", R4(t0 + duration)},
             {"events", std::move(events)},
             {"metrics",
              {{"planning_time_s", R4(m.total_time_s)},
               {"path_length", R4(m.path_length)},
               {"min_clearance_m", R5(m.min_clearance_m)},
               {"max_chain_error", R5(m.max_chain_error)},
               {"goal_error", R5(m.goal_error)}}}});
    if (!derived_from.is_null()) steps.back()["derived_from"] = std::move(derived_from);
    t0 += duration;
  }
  return steps;
}

// Non-finite numbers have no JSON form: null, as in the simulation document.
Json Finite(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json TrackingJson(const sim::TrackingErrors& t) {
  return Json{{"position_rmse_m", Finite(t.position_rmse_m)},
              {"position_max_m", Finite(t.position_max_m)},
              {"attitude_rmse_rad", Finite(t.attitude_rmse_rad)},
              {"attitude_max_rad", Finite(t.attitude_max_rad)},
              {"arm_rmse_rad", Finite(t.arm_rmse_rad)},
              {"arm_max_rad", Finite(t.arm_max_rad)},
              {"samples", t.samples}};
}

// The simulator's per-step results, in the layout of the simulation document's steps (proto/README.md,
// "Simulation result"): the page shows them as the document has them.
Json SimStepJson(const sim::StepSimulation& s) {
  Json check = nullptr;
  if (!s.checked.empty()) {
    check = Json{{"quantity", s.checked},    {"measured", Finite(s.measured)},
                 {"target", Finite(s.target)}, {"error", Finite(s.error)},
                 {"tolerance", Finite(s.tolerance)}};
  }
  return Json{{"index", s.index},
              {"action", s.action},
              {"success", s.success},
              {"message", s.message},
              {"start_s", Finite(s.start_time_s)},
              {"end_s", Finite(s.end_time_s)},
              {"tracking", TrackingJson(s.tracking)},
              {"max_contact_force_n", Finite(s.max_contact_force_n)},
              {"max_grasp_force_n", Finite(s.max_grasp_force_n)},
              {"downwash",
               {{"exposure_s", Finite(s.wake_exposure_s)},
                {"min_thrust_factor", Finite(s.min_wake_thrust_factor)}}},
              {"check", std::move(check)}};
}

// The simulation part of the page, or null with the reason in *notice.
Json SimJson(const sim::SimulationResult* simulation, int max_values, std::string* notice) {
  if (simulation == nullptr) {
    *notice = "No simulation result: the page shows the planned motion only.";
    return nullptr;
  }
  Json out{{"status", sim::SimulationStatusName(simulation->status)},
           {"message", simulation->message}};
  Json steps = Json::array();
  for (const sim::StepSimulation& step : simulation->steps) steps.push_back(SimStepJson(step));
  out["steps"] = std::move(steps);
  const sim::TimeSeries& series = simulation->timeseries;
  if (series.num_rows() == 0) {
    *notice = "The simulation result has no time series: the page shows the planned motion only.";
    out["timeseries"] = nullptr;
    return out;
  }
  if (series.columns[0] != "t") {
    *notice =
        "The simulation's time series does not start with the time column \"t\": the page shows "
        "the planned motion only.";
    out["timeseries"] = nullptr;
    return out;
  }
  const std::size_t width = series.columns.size();
  const std::size_t rows = static_cast<std::size_t>(series.num_rows());
  const std::size_t stride =
      std::max<std::size_t>(1, (rows * width + static_cast<std::size_t>(max_values) - 1) /
                                   static_cast<std::size_t>(max_values));
  Json data = Json::array();
  for (std::size_t r = 0; r < rows; r += stride) {
    Json values = Json::array();
    for (std::size_t c = 0; c < width; ++c) {
      const double v = series.at(static_cast<int>(r), static_cast<int>(c));
      values.push_back(std::isfinite(v) ? Json(R5(v)) : Json(nullptr));
    }
    data.push_back(std::move(values));
  }
  const double rate = std::isfinite(series.rate_hz) ? series.rate_hz : 0.0;
  out["timeseries"] = Json{{"rate_hz", rate / static_cast<double>(stride)},
                           {"decimation", stride},
                           {"columns", series.columns},
                           {"data", std::move(data)}};
  return out;
}

// JSON inside <script type="application/json">: no '<' may appear, so none can close the element.
std::string EmbeddableJson(const Json& j) {
  const std::string text = j.dump(-1, ' ', false, Json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size() + 64);
  for (char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

// An inlined script or style must not contain its own end tag.
std::string Inlinable(std::string_view code, std::string_view end_tag) {
  std::string out(code);
  for (std::size_t at = out.find(end_tag); at != std::string::npos;
       at = out.find(end_tag, at + 2)) {
    out.replace(at, 2, "<\\");
  }
  return out;
}

// Replaces the template's markers in the order they appear, each searched for after the previous
// replacement, so no substituted text is ever searched again.
class Template {
 public:
  explicit Template(std::string_view text) : page_(text) {}
  void Substitute(const std::string& marker, const std::string& value) {
    const std::size_t at = page_.find(marker, cursor_);
    if (at == std::string::npos) throw std::logic_error("report template lacks " + marker);
    page_.replace(at, marker.size(), value);
    cursor_ = at + value.size();
  }
  std::string Take() { return std::move(page_); }

 private:
  std::string page_;
  std::size_t cursor_ = 0;
};

std::string HtmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

std::string RenderReport(const planner::Task& written_task, const planner::PlanResult& plan,
                         const sim::SimulationResult* simulation, const ReportOptions& options) {
  // A goal task is shown with the steps its plan derived.
  const planner::Task task = planner::WithDerivedSteps(written_task, plan);
  if (options.max_timeseries_values < 1000) {
    throw std::invalid_argument("max_timeseries_values must be at least 1000, not " +
                                std::to_string(options.max_timeseries_values));
  }
  if (options.max_mesh_triangles < 0) {
    throw std::invalid_argument("max_mesh_triangles must not be negative");
  }
  const std::vector<PlannedFrame> frames = ReplayPlan(task, plan, options.replay_rate_hz);
  const planner::SceneInstance scene = planner::InstantiateScene(task);

  MeshTable meshes(options.max_mesh_triangles);
  Json model_list = Json::array();
  model_list.push_back(ModelJson(*scene.robot.model, &meshes));
  Json objects = Json::array();
  for (std::size_t i = 0; i < scene.start.objects.size(); ++i) {
    model_list.push_back(ModelJson(*scene.start.objects[i].model, &meshes));
    objects.push_back(Json{{"name", task.scene[i].name},
                           {"kind", planner::ObjectKindName(task.scene[i].kind)},
                           {"model", i + 1}});
  }
  std::string notice;
  Json sim = SimJson(simulation, options.max_timeseries_values, &notice);

  Json data{{"format", "uamp.report/1"},
            {"task", task.name},
            {"plan",
             {{"status", planner::PlanStatusName(plan.status)},
              {"message", plan.message},
              {"failed_step", plan.failed_step},
              {"duration_s", R4(plan.duration_s)},
              {"planning_time_s", R4(plan.planning_time_s)},
              {"warnings", plan.warnings}}},
            {"steps", StepsJson(plan)},
            {"robot",
             {{"model", 0},
              {"end_effector", scene.robot.end_effector_link},
              {"gripper_joint", scene.robot.gripper_joint},
              {"arm_joints", scene.robot.arm_joints}}},
            {"objects", std::move(objects)},
            {"models", std::move(model_list)},
            {"meshes", std::move(meshes.json())},
            {"planned", PlannedJson(frames, scene, task, options.replay_rate_hz)},
            {"sim", std::move(sim)},
            {"sim_notice", notice}};
  if (!options.events.empty()) {
    Json events = Json::array();
    for (const TimelineEvent& e : options.events) {
      events.push_back(
          Json{{"t", R4(e.time_s)}, {"label", e.label}, {"detail", e.detail}, {"ok", e.ok}});
    }
    data["events"] = std::move(events);
  }
  if (plan.goal_planning) {
    Json attempts = Json::array();
    for (const planner::GoalAttempt& a : plan.goal_planning->attempts) {
      attempts.push_back(Json{{"actions", a.actions},
                              {"accepted", a.accepted},
                              {"failed_step", a.failed_step},
                              {"failed_fact", a.failed_fact},
                              {"reason", a.reason}});
    }
    data["goal_planning"] = Json{{"goal_facts", plan.goal_planning->goal_facts},
                                 {"unreachable", plan.goal_planning->unreachable},
                                 {"attempts", std::move(attempts)}};
  }

  Template page(assets::kPageHtml);
  page.Substitute("@TITLE@", HtmlEscape("uamp report: " + task.name));
  page.Substitute("/*@UPLOT_CSS@*/", Inlinable(assets::kUplotCss, "</style"));
  page.Substitute("/*@PAGE_CSS@*/", Inlinable(assets::kPageCss, "</style"));
  page.Substitute("/*@THREE_JS@*/", Inlinable(assets::kThreeJs, "</script"));
  page.Substitute("/*@UPLOT_JS@*/", Inlinable(assets::kUplotJs, "</script"));
  page.Substitute("@DATA@", EmbeddableJson(data));
  page.Substitute("/*@PAGE_JS@*/", Inlinable(assets::kPageJs, "</script"));
  return page.Take();
}

}  // namespace uamp::report
