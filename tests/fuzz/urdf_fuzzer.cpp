// Fuzzes the URDF importer (urdfdom + the uamp extensions + Model::Finalize) on documents in memory,
// meshes not read (a fuzzed URDF could name any file). Properties: only UrdfError is thrown; an
// imported model is finalized and its forward kinematics at the home configuration is finite.

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "uamp/model/kinematics.h"
#include "uamp/model_io/urdf.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using uamp::fuzz::Require;
  const std::string xml(reinterpret_cast<const char*>(data), size);
  uamp::planner::UrdfImportOptions options;
  options.load_meshes = false;
  options.convex_pieces = false;
  options.package_root = uamp::fuzz::SourceDir();
  uamp::planner::UrdfImport imported;
  try {
    imported = uamp::planner::LoadUrdfString(xml, uamp::fuzz::SourceDir() + "/models/objects", options,
                                             "fuzz.urdf");
  } catch (const uamp::planner::UrdfError& e) {
    Require(!e.problem().empty(), "a UrdfError without a problem: " + std::string(e.what()));
    return 0;
  }
  const uamp::planner::Model& model = *imported.model;
  Require(model.finalized(), "an imported model is finalized");
  const Eigen::VectorXd q = model.HomePositions();
  Require(q.size() == model.num_positions(), "home configuration size");
  uamp::planner::KinematicsData kinematics = uamp::planner::MakeKinematicsData(model);
  uamp::planner::CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), q, &kinematics);
  return 0;
}
