#pragma once

// The model of a scene object that is not a URDF: one rigid link.

#include <memory>

#include "uamp/model/model.h"
#include "uamp/model/task.h"

namespace uamp::planner {

/// The single-link model of a primitive or mesh scene object (object.kind is not kUrdf): one link
/// named after the object, whose frame is the object frame O, with one collision and one visual
/// shape at O. A mesh uses object.mesh (loaded with object.mesh_scale by the task parser) or, when
/// that is null, loads object.mesh_path with object.mesh_scale (LoadMesh: MeshError or
/// std::invalid_argument when it cannot). The link has a nominal mass of 0.1 kg with the inertia of
/// a 10 cm solid sphere-like body (1e-4 kg·m² about each axis), so that a movable object can be
/// simulated. InstantiateScene (scene.h) builds the scene objects of every task with it.
std::shared_ptr<Model> SingleLinkObjectModel(const SceneObject& object);

}  // namespace uamp::planner
