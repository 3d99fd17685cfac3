#pragma once

/// @file
/// Triangle meshes from files (OBJ, STL, DAE and whatever else Assimp reads) and their convex
/// pieces (one Qhull hull per mesh piece), behind a process-wide, thread-safe cache.
///
/// Frames and units: vertices are in the mesh file's frame (the URDF geometry frame G) with the
/// node transforms of the file applied, except a COLLADA file's up-axis conversion, which is
/// ignored (ROS convention: the file's z is up, as RViz draws it). The per-axis `scale` is applied
/// last. Metres.

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "uamp/model/mesh_asset.h"
#include "uamp/model/model.h"

namespace uamp::planner {

/// A mesh file that does not exist or that Assimp cannot read. what() names the file.
class MeshError : public std::runtime_error {
 public:
  MeshError(const std::string& path, const std::string& message)
      : std::runtime_error(message), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Loads the mesh file at `path` (absolute or relative to the working directory) with the per-axis
/// `scale` (each component finite and non-zero), computing the convex pieces.
/// With `use_cache`, a file already loaded with the same scale and unchanged on disk (same size and
/// modification time) is not read again: the same shared pointer is returned.
/// Throws MeshError when the file does not exist, cannot be read, or holds no triangles;
/// std::invalid_argument on a bad scale. Thread-safe.
std::shared_ptr<const MeshAsset> LoadMesh(const std::string& path,
                                          const Eigen::Vector3d& scale = Eigen::Vector3d::Ones(),
                                          bool use_cache = true);

/// The convex hull of `points` as outward-facing triangles over the hull's vertices (a subset of
/// `points`), or null when the points are degenerate (fewer than 4, or all (nearly) coplanar) or
/// any point is not finite. Thread-safe.
std::shared_ptr<const TriangleMesh> ConvexHull(const std::vector<Eigen::Vector3d>& points);

struct MeshCacheStats {
  std::size_t entries = 0;  ///< Meshes held by the cache.
  std::size_t hits = 0;     ///< LoadMesh calls answered from the cache since the last clear.
  std::size_t misses = 0;   ///< LoadMesh calls (with use_cache) that read the file.
};

/// Counters of the process-wide mesh cache. Thread-safe.
MeshCacheStats GetMeshCacheStats();

/// Empties the mesh cache and resets its counters. Meshes still referenced elsewhere stay valid.
/// Thread-safe.
void ClearMeshCache();

}  // namespace uamp::planner
