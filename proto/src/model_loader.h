#pragma once

#include "uamp/proto/task.h"

namespace uamp::proto::detail {

/// The loader used when a TaskContext gives none: the planner's URDF importer, uncached.
ModelLoader DefaultModelLoader();

}  // namespace uamp::proto::detail
