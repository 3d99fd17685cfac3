#pragma once

/// @file
/// The simulation result document, format "uamp.sim/1" (schema: proto/schema/sim.schema.json, fields:
/// proto/README.md, "Simulation result").
///
/// Layout (SI units, radians):
///   {"format": "uamp.sim/1", "task": name, "status": "success"|"step_failed"|"incomplete_plan"|
///    "diverged"|"cancelled"|"invalid_plan"|"invalid_task", "message": "", "failed_step": null|index,
///    "settings": {"seed", "noise", "delay_s", "physics_step_s"},
///    "tracking": {tracking errors over the whole run},
///    "totals": {"simulated_s"},
///    "timing": {"wall_s", "real_time_factor"},
///    "warnings": [...],
///    "steps": [{"index", "action", "success", "message", "start_s", "end_s",
///               "tracking": {"position_rmse_m", "position_max_m", "attitude_rmse_rad",
///                            "attitude_max_rad", "arm_rmse_rad", "arm_max_rad", "samples"},
///               "max_contact_force_n", "max_grasp_force_n",
///               "check": {"quantity", "measured", "target", "error", "tolerance"} | null}],
///    "timeseries": {"rate_hz": 100, "columns": [...], "data": [[...], ...]}}
/// Wall-clock figures live only in "timing", so two runs of the same task, plan and seed are identical
/// once that is removed (SimulationJsonOptions can leave it out).
/// The time series columns (sim/simulate.h, TimeSeries): t, step, ref_x, ref_y, ref_z, ref_roll,
/// ref_pitch, ref_yaw, x, y, z, roll, pitch, yaw, ref_arm_1.., arm_1.., T_1..T_4, alpha_1..alpha_4,
/// beta_1..beta_4, then one column per object joint named "<object>/<joint>".

#include <ostream>
#include <string>
#include <vector>

#include "uamp/sim/simulate.h"

namespace uamp::proto {

inline constexpr const char* kSimulationFormat = "uamp.sim/1";

struct SimulationJsonOptions {
  int indent = -1;             ///< Spaces per level; -1 writes one line (the time series is long).
  bool include_timing = true;  ///< Write the "timing" object (wall-clock, not reproducible).
  bool include_timeseries = true;
};

/// The simulation document of `result` for the task called `task_name`.
std::string SimulationToJson(const sim::SimulationResult& result, const std::string& task_name = "",
                             const SimulationJsonOptions& options = {});

/// The time series as CSV: a header line of the column names, then one line per sample.
/// The `faults` array of a simulation document (JSON text): per fault that acted, {index, type,
/// time_s, step (the flown step, or null), applied, message}.
std::string AppliedFaultsJson(const std::vector<sim::AppliedFault>& faults);

void WriteTimeSeriesCsv(const sim::TimeSeries& timeseries, std::ostream& out);

}  // namespace uamp::proto
