uamp_add_test(control_allocation_test SOURCES allocation_test.cpp LIBS uamp::control LABELS control)
target_compile_definitions(control_allocation_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(control_arm_test SOURCES arm_test.cpp LIBS uamp::control uamp::dep::kdl LABELS control)
target_compile_definitions(control_arm_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(control_vehicle_controller_test SOURCES vehicle_controller_test.cpp
              LIBS uamp::control LABELS control)
target_compile_definitions(control_vehicle_controller_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(control_gimbal_test SOURCES gimbal_test.cpp LIBS uamp::control LABELS control)
target_compile_definitions(control_gimbal_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Replaces malloc and operator new with counters: its own executable, nothing else linked in.
uamp_add_test(control_no_allocation_test SOURCES no_allocation_test.cpp
              LIBS uamp::control LABELS control)
target_compile_definitions(control_no_allocation_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
