uamp_add_test(planner_kinematics_test SOURCES kinematics_test.cpp LIBS uamp::planner LABELS planner)
target_compile_definitions(planner_kinematics_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_urdf_test SOURCES urdf_test.cpp LIBS uamp::planner LABELS planner)
target_compile_definitions(planner_urdf_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXPECTED_DATA_DIR="${UAMP_DATA_DIR}")
