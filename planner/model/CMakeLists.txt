# uamp::model: the robot and object models, kinematics, the virtual kinematic chain, the world
# state, trajectories, IK, the task and plan types and the map of plan variables. Eigen only.
uamp_add_module(model
  SOURCES
    src/math.cpp
    src/geometry_box.cpp
    src/model.cpp
    src/kinematics.cpp
    src/vkc.cpp
    src/world.cpp
    src/workspace.cpp
    src/task_transform.cpp
    src/ik.cpp
    src/trajectory.cpp
    src/plan.cpp
    src/plan_variables.cpp
  PUBLIC_DEPS Eigen3::Eigen)
