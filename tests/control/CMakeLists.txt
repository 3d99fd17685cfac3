uamp_add_test(control_allocation_test SOURCES allocation_test.cpp
              LIBS uamp::control uamp::dep::nlopt LABELS control)
target_compile_definitions(control_allocation_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(control_arm_test SOURCES arm_test.cpp LIBS uamp::control uamp::dep::kdl LABELS control)
target_compile_definitions(control_arm_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
