#pragma once

/// @file
/// The plan result document, format "uamp.plan/1" (schema: proto/schema/plan.schema.json,
/// fields: proto/README.md, "Plan result").
///
/// Layout (every number SI / radians):
///   {"format": "uamp.plan/1", "task": name, "status": "success"|…, "message": "",
///    "failed_step": null|index,
///    "totals": {"duration_s", "path_length", "base_path_length_m", "arm_path_length_rad",
///               "smoothness"},
///    "timing": {"planning_s", "sampling_s", "optimization_s"},
///    "warnings": [...],
///    "steps": [{"index", "action", "status", "message", "held": {"object", "link"}|null,
///               "joints": [names], "trajectory": {"times": [...], "positions": [[...]],
///               "velocities": [[...]]} | null,
///               "events": [{"kind", "time_s", "object"?, "link"?}],
///               "target": {...} | null, "metrics": {...}, "timing": {...}}],
///    "goal_planning": {...}}  (a task with goals only: the derived steps and the attempts)
/// Wall-clock figures live only in the "timing" objects, so two plans of the same task and seed
/// are identical once those are removed (PlanToJson can leave them out).
///
/// The trajectory of a step is a piecewise cubic Hermite curve (uamp/model/trajectory.h): for
/// t in [t_k, t_k+1], h = t_k+1 − t_k, s = (t − t_k)/h,
///   q(t) = (2s³−3s²+1) q_k + (s³−2s²+s) h v_k + (−2s³+3s²) q_k+1 + (s³−s²) h v_k+1.

#include <string>
#include <string_view>

#include "uamp/model/plan.h"
#include "uamp/proto/json.h"

namespace uamp::proto {

inline constexpr const char* kPlanFormat = "uamp.plan/1";

struct PlanJsonOptions {
  int indent = 1;             ///< Spaces per level; -1 writes one line.
  bool include_timing = true; ///< Write the "timing" objects (wall-clock, not reproducible).
};

/// The plan document of `plan` for the task called `task_name`.
std::string PlanToJson(const planner::PlanResult& plan, const std::string& task_name,
                       const PlanJsonOptions& options = {});

/// Reads a parsed plan document back (the server's `simulate`). Throws std::invalid_argument with
/// "POINTER: sentence" for anything malformed. Repeated keys are not a problem here (the last one
/// counts).
planner::PlanResult PlanFromJson(const JsonValue& document);

/// Parses (ParseJsonText's parser, with no depth limit) and reads a plan document given as JSON
/// text. Throws std::invalid_argument as above; text that is not JSON gives "POINTER: not valid
/// JSON: " and FormatJsonSyntaxError (json.h; POINTER may be empty). `uamp simulate PLAN.json`
/// parses with ParseJsonText itself, to print a syntax error's line and column.
planner::PlanResult PlanFromJson(std::string_view text);

}  // namespace uamp::proto
