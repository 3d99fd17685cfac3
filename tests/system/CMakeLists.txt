uamp_add_test(system_tasks_test SOURCES tasks_test.cpp LIBS uamp::proto uamp::planner LABELS system)
target_compile_definitions(system_tasks_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(system_tasks_test uamp)
uamp_add_test(system_determinism_test SOURCES determinism_test.cpp LIBS uamp::dep::json Eigen3::Eigen LABELS system)
target_compile_definitions(system_determinism_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(system_determinism_test uamp)
uamp_add_test(system_planner_seeds_test SOURCES planner_seeds_test.cpp LIBS uamp::dep::json Eigen3::Eigen LABELS system)
target_compile_definitions(system_planner_seeds_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(system_planner_seeds_test uamp)
# The bundled tasks, planned and flown in closed loop (slow: tens of seconds).
uamp_add_test(system_sim_tasks_test SOURCES sim_tasks_test.cpp LIBS uamp::sim uamp::planner uamp::proto
              LABELS "system;slow")
target_compile_definitions(system_sim_tasks_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Task-level goals: the bundled goal tasks planned and flown, the feedback loop, unreachable goals
# (slow: each plans a bundled task twice).
uamp_add_test(system_goal_tasks_test SOURCES goal_tasks_test.cpp
              LIBS uamp::sim uamp::planner uamp::proto uamp::dep::json LABELS "system;slow")
target_compile_definitions(system_goal_tasks_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The bundled tasks moved by (±1 km, ±1 km, 0) and turned about z (exactly ±π among the turns),
# planned and flown against the originals with the default seed: a transformed task must have the
# original's step outcomes. The cabinet and the drawer also turned by −2.0 rad and π/2; the bulb's
# flip (a roll about the world's x axis in the virtual base's Euler chain) holds only for ±π
# (bench/RESULTS.md "Invariance", where the full sweep over seeds is:
# `uamp_invariance_bench --seeds 10 --transforms full`).
add_executable(uamp_invariance_bench invariance_bench.cpp)
target_link_libraries(uamp_invariance_bench PRIVATE uamp::sim uamp::bench_suite uamp::planner uamp::proto uamp::warnings)
target_compile_definitions(uamp_invariance_bench PRIVATE UAMP_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(case cabinet:quick drawer:quick bulb:pi)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 task)
  list(GET parts 1 frames)
  add_test(NAME system_invariance_${task}
           COMMAND uamp_invariance_bench --tasks ${task} --transforms ${frames} --check)
  set_tests_properties(system_invariance_${task} PROPERTIES LABELS "system;slow"
                       ENVIRONMENT "UAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
uamp_add_test(system_frame_test SOURCES frame_test.cpp LIBS uamp::proto uamp::planner LABELS system)
target_compile_definitions(system_frame_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The task generator: pure, valid documents placed anywhere and turned, rejections with reasons; one
# task of each family planned and flown.
uamp_add_test(system_generator_test SOURCES generator_test.cpp
              LIBS uamp::bench_suite uamp::sim uamp::planner uamp::proto LABELS "system;slow")
target_compile_definitions(system_generator_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
