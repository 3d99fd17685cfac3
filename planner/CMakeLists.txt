# planner: model, URDF import, VKC, kinematics, collision, sampling, optimisation, tasks.
# Knows nothing of JSON, sockets or ODE.
uamp_add_module(planner
  SOURCES
    src/math.cpp
    src/model.cpp
    src/kinematics.cpp
    src/vkc.cpp
    src/world.cpp
    src/ik.cpp
    src/trajectory.cpp
    src/mesh.cpp
    src/urdf.cpp
    src/urdf_check.cpp
    src/collision_geometry.cpp
    src/collision_world.cpp
    src/collision_query.cpp
    src/collision_narrow.cpp
    src/checker.cpp
    src/sampling.cpp
    src/optimization_path.cpp
    src/optimization_problem.cpp
    src/optimization_nlopt.cpp
    src/optimization.cpp
    src/scene_object_model.cpp
    src/task_planner.cpp
    src/benchmark.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS Threads::Threads uamp::dep::urdfdom uamp::dep::assimp uamp::dep::qhull
               uamp::dep::tinyxml2 uamp::dep::fcl uamp::dep::ompl uamp::dep::nlopt)
target_compile_definitions(uamp_planner PRIVATE UAMP_DEFAULT_DATA_DIR="${UAMP_DATA_DIR}")
