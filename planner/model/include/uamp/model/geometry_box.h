#pragma once

/// @file
/// Axis-aligned bounding boxes of geometries, in their own frame G [m].

#include <Eigen/Geometry>

#include "uamp/model/model.h"

namespace uamp::planner {

/// The bounding box of `g` in its frame G: a primitive's extents, a mesh's vertices (empty when
/// the mesh was not loaded).
Eigen::AlignedBox3d GeometryBox_G(const Geometry& g);

}  // namespace uamp::planner
