# uamp::model_io: models from files. URDF import (urdfdom, with the uamp extension elements read
# by tinyxml2), meshes (Assimp) and their convex pieces (Qhull), the single-link models of
# primitive and mesh objects, and the scene of a task (its robot, models and start state).
uamp_add_module(model_io
  SOURCES
    src/mesh.cpp
    src/urdf.cpp
    src/urdf_check.cpp
    src/scene_object_model.cpp
    src/scene.cpp
  PUBLIC_DEPS uamp::model
  PRIVATE_DEPS uamp::dep::urdfdom uamp::dep::tinyxml2 uamp::dep::assimp uamp::dep::qhull)
target_compile_definitions(uamp_model_io PRIVATE UAMP_DEFAULT_DATA_DIR="${UAMP_DATA_DIR}")
