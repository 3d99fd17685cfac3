#include "uamp/proto/paths.h"

#include "uamp/model_io/urdf.h"

#include <filesystem>
#include <fstream>
#include <system_error>

namespace uamp::proto {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kPackagePrefix = "package://";
constexpr std::string_view kFilePrefix = "file://";

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

// Is `path` equal to `root` or inside it? Both absolute and canonical (or weakly canonical).
bool IsInside(const fs::path& path, const fs::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    // A trailing separator in root shows up as an empty last element.
    if (r->empty() && std::next(r) == root.end()) return true;
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

// Weakly canonical form (symbolic links of the existing prefix resolved, `..` removed).
fs::path Canonical(const fs::path& path) {
  std::error_code error;
  fs::path result = fs::weakly_canonical(path, error);
  if (error) return fs::absolute(path).lexically_normal();
  return result;
}

// Checks that `candidate` exists, is a regular file and can be opened; fills `result`.
PathResolution CheckFile(const fs::path& candidate, const std::string& written) {
  PathResolution result;
  std::error_code error;
  const fs::file_status status = fs::status(candidate, error);
  const std::string where = candidate.string() == written ? std::string()
                                                         : " (looked for " + candidate.string() + ")";
  if (error || !fs::exists(status)) {
    result.error = "file " + Quoted(written) + " does not exist" + where;
  } else if (fs::is_directory(status)) {
    result.error = Quoted(written) + " is a folder, not a file" + where;
  } else if (!fs::is_regular_file(status)) {
    result.error = Quoted(written) + " is not a regular file" + where;
  } else if (!std::ifstream(candidate).good()) {
    result.error = "file " + Quoted(written) + " cannot be read" + where;
  } else {
    result.path = candidate.string();
  }
  return result;
}

}  // namespace

std::string DataDir() { return planner::PackageRoot(); }

PathResolution ResolveTaskPath(const std::string& written, const TaskContext& context) {
  PathResolution result;
  if (written.empty()) {
    result.error = "the path is empty";
    return result;
  }
  const bool server = context.path_policy == PathPolicy::kInsideModelRoot;

  if (written.starts_with(kPackagePrefix)) {
    const std::string rest = written.substr(kPackagePrefix.size());
    const std::size_t slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    if (package != "uamp") {
      result.error = "unknown package " + Quoted(package) +
                     " (the only package is \"uamp\": package://uamp/<path> names a bundled model)";
      return result;
    }
    const std::string relative = slash == std::string::npos ? "" : rest.substr(slash + 1);
    if (relative.empty() || fs::path(relative).is_absolute()) {
      result.error = Quoted(written) + " names no file (write package://uamp/<path>, e.g. " +
                     "package://uamp/models/objects/cabinet.urdf)";
      return result;
    }
    const fs::path root = Canonical(context.data_dir.empty() ? DataDir() : context.data_dir);
    const fs::path candidate = Canonical(root / relative);
    if (!IsInside(candidate, root)) {
      result.error = Quoted(written) + " leaves the bundled data folder " + root.string();
      return result;
    }
    return CheckFile(candidate, written);
  }

  std::string path_text = written;
  if (written.starts_with(kFilePrefix)) {
    path_text = written.substr(kFilePrefix.size());
    if (!fs::path(path_text).is_absolute()) {
      result.error = "a file:// URI needs an absolute path (file:///abs/path), got " + Quoted(written);
      return result;
    }
  } else if (const std::size_t scheme = written.find("://"); scheme != std::string::npos) {
    result.error = "unsupported URI scheme " + Quoted(written.substr(0, scheme)) +
                   " (use package://uamp/<path> or a file path)";
    return result;
  }
  const fs::path path(path_text);

  if (!server) {
    const fs::path base = context.base_dir.empty() ? fs::current_path() : fs::path(context.base_dir);
    const fs::path candidate = path.is_absolute() ? path : base / path;
    return CheckFile(fs::absolute(candidate).lexically_normal(), written);
  }

  if (path.is_absolute() || written.starts_with(kFilePrefix)) {
    result.error = "absolute paths are not accepted by the server: give a path relative to its model "
                   "root or a package://uamp/ model, got " + Quoted(written);
    return result;
  }
  if (context.base_dir.empty()) {
    result.error = "this server has no model root (start it with --models DIR), so " + Quoted(written) +
                   " cannot be resolved; use a package://uamp/ model";
    return result;
  }
  std::error_code error;
  const fs::path root = fs::canonical(context.base_dir, error);
  if (error) {
    result.error = "the server's model root " + context.base_dir + " is not accessible";
    return result;
  }
  // Resolve symbolic links (of every existing prefix) before the containment check, so a link inside the
  // root that points outside it is caught too.
  const fs::path candidate = Canonical(root / path);
  if (!IsInside(candidate, root)) {
    result.error = "path " + Quoted(written) + " leaves the server's model root; give a path inside it " +
                   "or a package://uamp/ model";
    return result;
  }
  PathResolution checked = CheckFile(candidate, written);
  // Do not reveal the server's folder layout in messages.
  if (!checked.ok()) {
    checked.error = checked.error.substr(0, checked.error.find(" (looked for "));
    if (checked.error.find("does not exist") != std::string::npos) {
      checked.error += " in the server's model root";
    }
  }
  return checked;
}

}  // namespace uamp::proto
