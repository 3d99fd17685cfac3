# control: the seed paper's hierarchical controller. High-level feedback linearisation on SO(3)
# with control allocation (pseudo-inverse, nullspace, downwash-aware), low-level gimbal loops with
# motor mixing, and the arm's computed-torque controller. Depends on the model library only.
uamp_add_module(control
  SOURCES
    src/platform.cpp
    src/gains.cpp
    src/allocation.cpp
    src/arm.cpp
    src/dynamics.cpp
    src/vehicle_controller.cpp
    src/gimbal.cpp
    src/reference.cpp
  PUBLIC_DEPS uamp::model Eigen3::Eigen)
