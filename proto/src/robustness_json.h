#pragma once

// The JSON of a trial's outcome, shared by the worker's line (robustness.cpp) and robustness.json
// (robustness_report.cpp). Private to proto.

#include "json_value.h"
#include "uamp/proto/robustness.h"

namespace uamp::proto::detail {

/// {"trial", "seed", "sampled", "status", "message", "failed_step", "failure", "simulated_s",
///  "errors", "steps": [{"success", "message", "errors"}]} (proto/README.md, "Robustness").
Json TrialJson(const TrialOutcome& outcome);

}  // namespace uamp::proto::detail
