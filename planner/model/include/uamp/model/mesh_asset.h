#pragma once

/// @file
/// A mesh file as the models use it: the merged triangle mesh, its pieces and their convex hulls.
/// Plain data; uamp/model_io/mesh.h loads it (Assimp, Qhull). Frames and units as there: the mesh
/// file's frame with the file's node transforms and the per-axis `scale` applied, metres.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "uamp/model/model.h"

namespace uamp::planner {

/// A loaded mesh file. Immutable once returned; safe to share between threads.
struct MeshAsset {
  std::string path;  ///< Absolute, lexically normalised path.
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  /// Every piece merged into one mesh (scale applied).
  std::shared_ptr<const TriangleMesh> mesh;
  /// Each Assimp mesh piece (one per mesh instance in the node tree), scale applied.
  std::vector<std::shared_ptr<const TriangleMesh>> pieces;
  /// Convex hulls of the pieces, outward-facing triangles. Degenerate pieces (fewer than 4
  /// non-coplanar points) have no hull, so this can be shorter than `pieces`.
  std::vector<std::shared_ptr<const TriangleMesh>> convex_pieces;
  /// For each convex piece, the index of its source piece in `pieces`.
  std::vector<int> convex_piece_source;
};

}  // namespace uamp::planner
