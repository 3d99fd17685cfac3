uamp_add_test(cli_test SOURCES cli_test.cpp LIBS uamp_test_task_rules uamp::dep::json Eigen3::Eigen LABELS cli)
target_compile_definitions(cli_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>" UAMP_VERSION="${PROJECT_VERSION}")
add_dependencies(cli_test uamp)
uamp_add_test(cli_contract_test SOURCES cli_contract_test.cpp LIBS uamp::dep::json Eigen3::Eigen LABELS cli)
target_compile_definitions(cli_contract_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(cli_contract_test uamp)

# A tiny `uamp bench` suite, twice: its OMPL logs parse with OMPL's own ompl_benchmark_statistics
# into a database holding every configuration, and the same seed gives the same results.
find_program(UAMP_OMPL_BENCHMARK_STATISTICS ompl_benchmark_statistics)
find_package(Python3 COMPONENTS Interpreter)
if(UAMP_OMPL_BENCHMARK_STATISTICS AND Python3_Interpreter_FOUND)
  # A sanitizer build runs the same checks on fewer and shorter runs (bench_check.py).
  set(uamp_bench_check_args "")
  if(UAMP_SANITIZE)
    set(uamp_bench_check_args --sanitizer-build)
  endif()
  add_test(NAME cli_bench_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_check.py
                   $<TARGET_FILE:uamp> ${UAMP_OMPL_BENCHMARK_STATISTICS} ${uamp_bench_check_args})
  set_tests_properties(cli_bench_test PROPERTIES LABELS cli TIMEOUT 1200)
endif()

# Output files on a small tmpfs filled to the brim (needs root to mount it; skipped otherwise).
uamp_add_test(cli_full_disk_test SOURCES full_disk_test.cpp LIBS Eigen3::Eigen LABELS cli)
target_compile_definitions(cli_full_disk_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(cli_full_disk_test uamp)

# `uamp robustness` end to end on the bundled cabinet task: zero disturbance gives 100 % and each
# trial the numbers of `uamp simulate` with its seed; --jobs 1 and 2 write the same document; bad
# parameters exit 2 with their pointers.
if(Python3_Interpreter_FOUND)
  add_test(NAME cli_robustness_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/robustness_check.py
                   $<TARGET_FILE:uamp> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_robustness_test PROPERTIES LABELS cli TIMEOUT 1200)
endif()
