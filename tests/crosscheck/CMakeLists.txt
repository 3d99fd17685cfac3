# Cross-checks against independent third-party solvers, in executables of their own so that the
# module tests link only their module's libraries (tests/layers).
uamp_add_test(crosscheck_allocation_reference_test SOURCES allocation_reference_test.cpp
              LIBS uamp::control uamp::dep::nlopt LABELS control)
target_include_directories(crosscheck_allocation_reference_test PRIVATE
                           ${PROJECT_SOURCE_DIR}/tests/control)
target_compile_definitions(crosscheck_allocation_reference_test PRIVATE
                           UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
