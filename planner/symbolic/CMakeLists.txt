# uamp::symbolic: the task-level layer (facts, the manipulation actions, a planner over them, PDDL
# export). The standard library only: no geometry, no motion.
uamp_add_module(symbolic
  SOURCES
    src/strips.cpp
    src/domain.cpp
    src/pddl.cpp)
