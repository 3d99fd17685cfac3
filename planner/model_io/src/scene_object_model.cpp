#include "uamp/model_io/scene_object_model.h"

#include <stdexcept>

#include "uamp/model_io/mesh.h"

namespace uamp::planner {

std::shared_ptr<Model> SingleLinkObjectModel(const SceneObject& object) {
  Link link;
  link.name = object.name;
  Shape shape;
  shape.name = object.name;
  switch (object.kind) {
    case ObjectKind::kBox:
      shape.geometry.type = GeometryType::kBox;
      shape.geometry.box_size = object.box_size;
      break;
    case ObjectKind::kCylinder:
      shape.geometry.type = GeometryType::kCylinder;
      shape.geometry.radius = object.radius;
      shape.geometry.length = object.length;
      break;
    case ObjectKind::kSphere:
      shape.geometry.type = GeometryType::kSphere;
      shape.geometry.radius = object.radius;
      break;
    case ObjectKind::kMesh: {
      const std::shared_ptr<const MeshAsset> asset =
          object.mesh ? object.mesh : LoadMesh(object.mesh_path, object.mesh_scale);
      shape.geometry.type = GeometryType::kMesh;
      shape.geometry.mesh_file = object.mesh_path;
      shape.geometry.mesh_scale = asset->scale;
      shape.geometry.mesh = asset->mesh;
      shape.geometry.convex_pieces = asset->convex_pieces;
      break;
    }
    case ObjectKind::kUrdf:
      throw std::invalid_argument("scene object '" + object.name +
                                  "' is a URDF: its model comes from the URDF importer");
  }
  link.collisions.push_back(shape);
  link.visuals.push_back(shape);
  link.inertial.mass = 0.1;
  link.inertial.I_Cm_L = Eigen::Matrix3d::Identity() * 1e-4;
  auto model = std::make_shared<Model>(object.name);
  model->AddLink(std::move(link));
  model->Finalize();
  return model;
}

}  // namespace uamp::planner
