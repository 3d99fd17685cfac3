#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>

#include "uamp/proto/task.h"

namespace uamp::proto {

ModelLoader DefaultModelLoader(const std::string& data_dir) {
  return [data_dir](const std::string& path) -> std::shared_ptr<const planner::UrdfImport> {
    planner::UrdfImportOptions options;
    options.package_root = data_dir;
    return std::make_shared<const planner::UrdfImport>(planner::LoadUrdfFile(path, options));
  };
}

namespace {

struct ModelCache {
  struct Entry {
    std::filesystem::file_time_type modified;
    std::uintmax_t size = 0;
    std::shared_ptr<const planner::UrdfImport> imported;
  };
  std::mutex mutex;
  std::map<std::string, Entry> entries;
};

}  // namespace

ModelLoader CachingModelLoader(const std::string& data_dir) {
  auto cache = std::make_shared<ModelCache>();
  ModelLoader load = DefaultModelLoader(data_dir);
  return [cache, load](const std::string& path) -> std::shared_ptr<const planner::UrdfImport> {
    std::error_code error;
    const auto modified = std::filesystem::last_write_time(path, error);
    const std::uintmax_t size = error ? 0 : std::filesystem::file_size(path, error);
    if (!error) {
      std::lock_guard<std::mutex> lock(cache->mutex);
      const auto it = cache->entries.find(path);
      if (it != cache->entries.end() && it->second.modified == modified && it->second.size == size) {
        return it->second.imported;
      }
    }
    // Import outside the lock: it can take a while (meshes) and must not serialise other requests.
    std::shared_ptr<const planner::UrdfImport> imported = load(path);
    if (!error) {
      std::lock_guard<std::mutex> lock(cache->mutex);
      cache->entries[path] = {modified, size, imported};
    }
    return imported;
  };
}

}  // namespace uamp::proto
