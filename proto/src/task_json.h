#pragma once

// The JSON forms of a task's parts that more than one document writes (the task document's steps
// also appear in a goal task's plan document). Private to proto.

#include "json_value.h"
#include "uamp/model/task.h"

namespace uamp::proto::detail {

/// A step as the task document writes it (every default explicit); ParseTask reads it back.
Json StepToJson(const planner::Step& step);

}  // namespace uamp::proto::detail
