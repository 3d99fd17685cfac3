uamp_add_test(control_allocation_test SOURCES allocation_test.cpp
              LIBS uamp::control uamp::dep::nlopt LABELS control)
target_compile_definitions(control_allocation_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(control_scratch /tmp/ctl/scratch.cpp)
target_link_libraries(control_scratch PRIVATE uamp::control)
target_include_directories(control_scratch PRIVATE ${PROJECT_SOURCE_DIR}/tests/control ${PROJECT_SOURCE_DIR}/tests)
