#pragma once

// Output files that are never half-written.

#include <optional>
#include <ostream>
#include <string>
#include <string_view>

namespace uamp::cli {

/// Writes `text` to `path` so that `path` holds either its previous contents (or does not exist,
/// as before) or all of `text`, never a part of it: the text goes to a new temporary file in the
/// same folder (`<path>.tmp-<pid>-<n>`, created with mode 0666 less the umask), which is written,
/// flushed to the disk (fsync) and closed, every step checked, and then renamed over `path`
/// (atomic on POSIX file systems); the folder is synced afterwards. A symbolic link at `path` is
/// replaced by the file, not followed.
/// Returns nothing on success; on failure the temporary file is removed and the message names the
/// path and the system's reason ("plan.json: No space left on device"). Never throws for an I/O
/// failure. Safe to call from several threads for different paths.
std::optional<std::string> WriteFileAtomically(const std::string& path, std::string_view text);

/// Creates the output folder `path` and its parents (nothing to do when it exists). Returns true
/// when it exists afterwards; otherwise writes "<command>: cannot create <path>: <reason>" to `err`
/// and returns false.
bool CreateOutputFolder(const std::string& path, std::string_view command, std::ostream& err);

}  // namespace uamp::cli
