#pragma once

/// @file
/// How the paths of a task document resolve to files.
///
///   package://uamp/<p>   <DataDir()>/<p> (the bundled models); must stay inside the data folder.
///   file:///abs/path     /abs/path (kRelativeToTaskFile only).
///   /abs/path            itself (kRelativeToTaskFile only).
///   rel/path             <base_dir>/rel/path; with kInsideModelRoot it must stay inside base_dir, also
///                        after resolving `..` and symbolic links.
/// Any other URI scheme (or package) is an error. The resolved file must exist and be a regular file.

#include <string>

#include "uamp/proto/task.h"

namespace uamp::proto {

/// Root of `package://uamp/`: the environment variable UAMP_DATA_DIR when set and non-empty, else the
/// compile-time UAMP_DEFAULT_DATA_DIR (the source tree); the same root as planner::PackageRoot().
std::string DataDir();

struct PathResolution {
  std::string path;   ///< Absolute, normalised path of an existing regular file (when ok()).
  std::string error;  ///< Why the path is rejected: a sentence without the JSON Pointer.
  bool ok() const { return error.empty(); }
};

/// Resolves `written` (as it appears in a document) under `context`; see the file comment.
PathResolution ResolveTaskPath(const std::string& written, const TaskContext& context);

}  // namespace uamp::proto
