#include "uamp/proto/task.h"

namespace uamp::proto {

ModelLoader DefaultModelLoader(const std::string& data_dir) {
  return [data_dir](const std::string& path) -> std::shared_ptr<const planner::UrdfImport> {
    planner::UrdfImportOptions options;
    options.package_root = data_dir;
    return std::make_shared<const planner::UrdfImport>(planner::LoadUrdfFile(path, options));
  };
}

}  // namespace uamp::proto
