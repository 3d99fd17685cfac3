# exec: closed-loop execution with monitoring and replanning (uamp/exec/execute.h): plans with the
# planner, flies in the simulation, replans from the simulated world state.
uamp_add_module(exec
  SOURCES
    src/execute.cpp
  PUBLIC_DEPS uamp::sim uamp::planner uamp::model_io uamp::model Eigen3::Eigen)
