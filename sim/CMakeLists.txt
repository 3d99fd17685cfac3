# sim: the closed-loop simulation of a plan. A multibody world in ODE (double precision) built from
# the same Model as the planner, actuated through the control library's loops. ODE stays private.
uamp_add_module(sim
  SOURCES
    src/ode_runtime.cpp
    src/physics.cpp
    src/simulate.cpp
    src/downwash.cpp
    src/wind.cpp
  PUBLIC_DEPS uamp::control uamp::model_io uamp::model Eigen3::Eigen
  PRIVATE_DEPS uamp::dep::ode)
