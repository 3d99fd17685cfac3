# uamp::planner: sampling (OMPL), trajectory optimisation (NLopt), the sequential task planner and
# the goal planner (task-level goals through uamp::symbolic);
# the per-thread OMPL seed streams that make plans in parallel threads reproducible.
uamp_add_module(planner
  SOURCES
    src/sampling.cpp
    src/optimization_path.cpp
    src/optimization_problem.cpp
    src/optimization_nlopt.cpp
    src/optimization.cpp
    src/task_planner.cpp
    src/goal_planner.cpp
    src/ompl_seeds.cpp
  PUBLIC_DEPS uamp::collision uamp::model_io uamp::model uamp::symbolic
  PRIVATE_DEPS Threads::Threads uamp::dep::ompl uamp::dep::nlopt)
# ompl_seeds.cpp defines ompl::RNG::RNG() for the whole executable (ompl_seeds.h); libompl must
# find it in the executable's dynamic symbol table to call it.
target_link_options(uamp_planner INTERFACE "LINKER:--export-dynamic-symbol=_ZN4ompl3RNGC1Ev")
