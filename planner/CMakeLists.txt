# planner: model, URDF import, VKC, kinematics, collision, sampling, optimisation, tasks.
# Knows nothing of JSON, sockets or ODE.
uamp_add_module(planner
  SOURCES
    src/math.cpp
    src/model.cpp
    src/kinematics.cpp
    src/collision_geometry.cpp
    src/collision_world.cpp
    src/collision_query.cpp
    src/collision_narrow.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS Threads::Threads uamp::dep::fcl uamp::dep::qhull)
target_compile_definitions(uamp_planner PRIVATE UAMP_DEFAULT_DATA_DIR="${UAMP_DATA_DIR}")
