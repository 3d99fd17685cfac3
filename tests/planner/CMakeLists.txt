uamp_add_test(planner_kinematics_test SOURCES kinematics_test.cpp LIBS uamp::planner LABELS planner)
target_compile_definitions(planner_kinematics_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_collision_test
  SOURCES collision_test.cpp collision_acm_test.cpp collision_reference_test.cpp
    collision_gradient_test.cpp collision_thread_test.cpp
  LIBS uamp::planner uamp::dep::fcl LABELS planner)
target_compile_definitions(planner_collision_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
