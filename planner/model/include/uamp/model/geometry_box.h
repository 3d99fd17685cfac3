#pragma once

/// @file
/// Axis-aligned bounding boxes of geometries, in their own frame G, and of boxes moved to another
/// frame [m].

#include <Eigen/Geometry>

#include "uamp/model/model.h"

namespace uamp::planner {

/// The bounding box of `g` in its frame G: a primitive's extents, a mesh's vertices (empty when
/// the mesh was not loaded).
Eigen::AlignedBox3d GeometryBox_G(const Geometry& g);

/// The bounding box of `box_A` (in a frame A) after X_BA takes it to a frame B: the box of its
/// eight transformed corners (empty stays empty).
Eigen::AlignedBox3d TransformedBox(const Eigen::AlignedBox3d& box_A, const Eigen::Isometry3d& X_BA);

}  // namespace uamp::planner
