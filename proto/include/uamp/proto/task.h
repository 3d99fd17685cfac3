#pragma once

/// @file
/// The task document `uamp.task/1` (proto/README.md, proto/schema/task.schema.json): parsing and validation
/// into planner::Task. Validation reports every problem at once, each with a JSON Pointer and a sentence the
/// user can act on; a document with any problem yields no Task.
///
/// Checks, in order: the JSON itself (syntax, duplicate keys); structure (types, required fields, unknown
/// keys anywhere except inside "extensions", enum values, pose forms, finite numbers, positive sizes,
/// unique names, planner/sampler names); paths (every file exists; in model-root mode none escapes the
/// root); models (each URDF loads; link and joint names exist; joint values within limits); and the step
/// sequence (what is held at each step).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uamp/model/model.h"
#include "uamp/model/task.h"
#include "uamp/model_io/urdf.h"
#include "uamp/proto/json.h"
#include "uamp/proto/problem.h"

namespace uamp::proto {

/// The task format this version of uamp reads.
inline constexpr const char* kTaskFormat = "uamp.task/1";

/// The deepest nesting of arrays and objects a task document may have (the document is level 1).
inline constexpr int kMaxTaskDepth = 128;

/// Imports the URDF at an absolute, existing path. Throws std::exception (planner::UrdfError) with a
/// message naming the problem when the file cannot be imported; never returns null. Must be safe to call
/// from several threads if the context is shared between threads (a caching server loader, for instance).
using ModelLoader =
    std::function<std::shared_ptr<const planner::UrdfImport>(const std::string& resolved_path)>;

/// How paths other than `package://uamp/...` resolve.
enum class PathPolicy {
  /// Relative to `base_dir` (the task file's folder); absolute paths and file:// URIs are allowed.
  kRelativeToTaskFile,
  /// Relative to `base_dir` (the server's model root) and must stay inside it, also through `..` and
  /// symbolic links; absolute paths and file:// URIs are rejected. An empty root rejects every such path.
  kInsideModelRoot,
};

/// Where a document comes from: how its paths resolve and how its models load.
struct TaskContext {
  PathPolicy path_policy = PathPolicy::kRelativeToTaskFile;
  /// The task file's folder or the model root; empty with kRelativeToTaskFile means the working directory.
  std::string base_dir;
  /// Root of `package://uamp/`; empty means DataDir().
  std::string data_dir;
  /// Imports URDFs; empty means DefaultModelLoader(data_dir).
  ModelLoader load_model;
};

/// Context of a task file on disk: paths relative to its folder.
TaskContext TaskFileContext(const std::string& task_file);
/// Context of a document received by the server: paths inside `model_root` (may be empty: no root).
TaskContext ModelRootContext(const std::string& model_root);

/// The planner's URDF importer (planner::LoadUrdfFile, meshes and convex pieces loaded, not strict:
/// a missing mesh is a warning), `package://uamp/` inside URDFs resolving to `data_dir` (empty: DataDir()).
/// No cache beyond the importer's mesh cache. Thread-safe.
ModelLoader DefaultModelLoader(const std::string& data_dir = "");

/// DefaultModelLoader with a cache: a file is imported once and the import shared for as long as its
/// modification time and size stay the same (an edited file is imported again). Thread-safe; two threads
/// missing the cache at once may both import. Meant for the server, which sees the same models in every
/// request. The cache holds every distinct file it was asked for.
ModelLoader CachingModelLoader(const std::string& data_dir = "");

struct TaskParseResult {
  std::optional<planner::Task> task;  ///< Set iff `problems` is empty.
  std::vector<Problem> problems;      ///< In document order, structure before semantics.
  /// Recoverable findings that do not stop planning, e.g. a URDF's missing visual mesh (pointer: the
  /// document's path of that URDF).
  std::vector<Problem> warnings;
  /// Set when the text is not JSON: where and why (json.h); `problems` is then this one problem,
  /// at its pointer, `the document is not valid JSON: ` and its FormatJsonSyntaxError.
  std::optional<JsonSyntaxError> syntax_error;
  bool ok() const { return task.has_value(); }
};

/// Validates a parsed task document. Its repeated keys (json.h) come first among the problems; a
/// document nesting deeper than kMaxTaskDepth is one more problem, at the first array or object
/// that is too deep, and is not read further. Never throws for bad input.
TaskParseResult ParseTask(const JsonValue& document, const TaskContext& context);

/// Parses (ParseJsonText with kMaxTaskDepth) and validates a task document given as JSON text.
/// Never throws for bad input: malformed JSON is one problem (and `syntax_error`) at the pointer of
/// the value where the text stops being JSON, whose message gives the line, the column and the
/// pointer (`the document is not valid JSON: line 3, column 21 (at /robot/pose/0): number 1e999
/// does not fit a double`); nesting too deep, one problem at the first array or object that is too
/// deep.
TaskParseResult ParseTask(std::string_view json_text, const TaskContext& context);

/// Reads and parses a task file with TaskFileContext(path) (its `load_model` replaced by `load_model` when
/// that is non-empty). An unreadable file is one problem at pointer "".
TaskParseResult ParseTaskFile(const std::string& path, const ModelLoader& load_model = {});

/// The task as a canonical `uamp.task/1` document (JSON text, 2-space indented): every default explicit,
/// every path absolute (a built-in robot by its name), every pose as {"xyz", "quat"} ([x, y, z, w], w ≥ 0),
/// `pick.link` and `place.into` with the link resolved. ParseTask(TaskToJson(task)) gives the same task
/// (poses up to rounding) under a kRelativeToTaskFile context; kInsideModelRoot rejects the absolute paths.
std::string TaskToJson(const planner::Task& task);

}  // namespace uamp::proto
