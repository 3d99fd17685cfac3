#include "uamp/proto/sim_json.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace uamp::proto {

using Json = nlohmann::ordered_json;

namespace {

// Non-finite numbers have no JSON form; they become null.
Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Tracking(const sim::TrackingErrors& t) {
  return Json{{"position_rmse_m", Number(t.position_rmse_m)},
              {"position_max_m", Number(t.position_max_m)},
              {"attitude_rmse_rad", Number(t.attitude_rmse_rad)},
              {"attitude_max_rad", Number(t.attitude_max_rad)},
              {"arm_rmse_rad", Number(t.arm_rmse_rad)},
              {"arm_max_rad", Number(t.arm_max_rad)},
              {"samples", t.samples}};
}

}  // namespace

std::string SimulationToJson(const sim::SimulationResult& result, const std::string& task_name,
                             const SimulationJsonOptions& options) {
  Json j;
  j["format"] = kSimulationFormat;
  j["task"] = task_name;
  j["status"] = sim::SimulationStatusName(result.status);
  j["message"] = result.message;
  j["failed_step"] = result.failed_step >= 0 ? Json(result.failed_step) : Json(nullptr);
  j["settings"] = Json{{"seed", result.seed},
                       {"noise", result.noise},
                       {"delay_s", Number(result.delay_s)},
                       {"physics_step_s", Number(result.physics_step_s)}};
  j["tracking"] = Tracking(result.tracking);
  j["totals"] = Json{{"simulated_s", Number(result.simulated_time_s)}};
  if (options.include_timing) {
    j["timing"] = Json{{"wall_s", Number(result.wall_time_s)},
                       {"real_time_factor", Number(result.real_time_factor)}};
  }
  j["warnings"] = result.warnings;
  Json steps = Json::array();
  for (const sim::StepSimulation& s : result.steps) {
    Json step{{"index", s.index},
              {"action", s.action},
              {"success", s.success},
              {"message", s.message},
              {"start_s", Number(s.start_time_s)},
              {"end_s", Number(s.end_time_s)},
              {"tracking", Tracking(s.tracking)},
              {"max_contact_force_n", Number(s.max_contact_force_n)},
              {"max_grasp_force_n", Number(s.max_grasp_force_n)},
              {"downwash",
               {{"exposure_s", Number(s.wake_exposure_s)},
                {"min_thrust_factor", Number(s.min_wake_thrust_factor)}}}};
    if (result.wind_velocity) {
      step["wind"] = Json{{"max_speed_m_s", Number(s.max_wind_speed_m_s)},
                          {"max_drag_n", Number(s.max_wind_drag_n)},
                          {"min_inflow_thrust_factor", Number(s.min_inflow_thrust_factor)}};
    }
    if (s.checked.empty()) {
      step["check"] = nullptr;
    } else {
      step["check"] = Json{{"quantity", s.checked},
                           {"measured", Number(s.measured)},
                           {"target", Number(s.target)},
                           {"error", Number(s.error)},
                           {"tolerance", Number(s.tolerance)}};
    }
    steps.push_back(std::move(step));
  }
  j["steps"] = std::move(steps);
  // An execution's steps stand for task steps other than their index (a retried step, a
  // recovery): written only then, and the faults only when the task had some, so a plain
  // simulation's document is unchanged.
  bool identity = true;
  for (std::size_t k = 0; k < result.task_steps.size(); ++k) {
    identity = identity && result.task_steps[k] == static_cast<int>(k);
  }
  if (!identity) j["task_steps"] = result.task_steps;
  if (!result.faults.empty()) j["faults"] = Json::parse(AppliedFaultsJson(result.faults));
  if (options.include_timeseries) {
    const sim::TimeSeries& ts = result.timeseries;
    Json data = Json::array();
    const int columns = static_cast<int>(ts.columns.size());
    for (int r = 0; r < ts.num_rows(); ++r) {
      Json row = Json::array();
      for (int c = 0; c < columns; ++c) row.push_back(Number(ts.at(r, c)));
      data.push_back(std::move(row));
    }
    j["timeseries"] = Json{{"rate_hz", Number(ts.rate_hz)}, {"columns", ts.columns}, {"data", std::move(data)}};
  }
  return j.dump(options.indent) + "\n";
}

std::string AppliedFaultsJson(const std::vector<sim::AppliedFault>& faults) {
  Json out = Json::array();
  for (const sim::AppliedFault& f : faults) {
    out.push_back(Json{{"index", f.index},
                       {"type", f.type},
                       {"time_s", Number(f.time_s)},
                       {"step", f.step >= 0 ? Json(f.step) : Json(nullptr)},
                       {"applied", f.applied},
                       {"message", f.message}});
  }
  return out.dump();
}

void WriteTimeSeriesCsv(const sim::TimeSeries& timeseries, std::ostream& out) {
  const int columns = static_cast<int>(timeseries.columns.size());
  for (int c = 0; c < columns; ++c) out << (c ? "," : "") << timeseries.columns[c];
  out << "\n";
  char buffer[32];
  for (int r = 0; r < timeseries.num_rows(); ++r) {
    for (int c = 0; c < columns; ++c) {
      std::snprintf(buffer, sizeof buffer, "%.9g", timeseries.at(r, c));
      out << (c ? "," : "") << buffer;
    }
    out << "\n";
  }
}

}  // namespace uamp::proto
