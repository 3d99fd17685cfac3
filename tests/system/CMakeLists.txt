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
