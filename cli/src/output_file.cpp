#include "output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <ostream>

namespace uamp::cli {
namespace {

std::string Reason(const std::string& path, int error) {
  return path + ": " + std::strerror(error);
}

// Syncs the folder holding `path`, so that the rename itself survives a power loss. Best effort:
// some file systems refuse to open or sync a folder, and the file's contents are already synced.
void SyncFolder(const std::string& path) {
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  (void)::close(fd);
}

}  // namespace

std::optional<std::string> WriteFileAtomically(const std::string& path, std::string_view text) {
  static std::atomic<unsigned> counter{0};
  const std::string temporary =
      path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return Reason(path, errno);
  int error = 0;
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0 && error == 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno != EINTR) error = errno;
      continue;
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  // A full disk may only show at fsync or close (delayed allocation): both are checked.
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0 && ::rename(temporary.c_str(), path.c_str()) != 0) error = errno;
  if (error != 0) {
    (void)::unlink(temporary.c_str());
    return Reason(path, error);
  }
  SyncFolder(path);
  return std::nullopt;
}

bool CreateOutputFolder(const std::string& path, std::string_view command, std::ostream& err) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error) err << command << ": cannot create " << path << ": " << error.message() << "\n";
  return !error;
}

}  // namespace uamp::cli
