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

# The bundled goal tasks through the CLI: planned, flown in closed loop, the report written (exit 0
# only when the plan and every simulated step succeeded).
foreach(goal_task cabinet_goal drawer_goal bulb_goal household_goal)
  add_test(NAME cli_plan_and_simulate_${goal_task}
           COMMAND $<TARGET_FILE:uamp> plan-and-simulate ${PROJECT_SOURCE_DIR}/examples/${goal_task}.json
                   --out ${CMAKE_CURRENT_BINARY_DIR}/${goal_task})
  set_tests_properties(cli_plan_and_simulate_${goal_task} PROPERTIES LABELS "cli;slow" TIMEOUT 900)
endforeach()
# ... and derive the steps of their step-by-step counterparts: identical plan documents' steps.
if(Python3_Interpreter_FOUND)
  foreach(goal_task cabinet drawer bulb)
    add_test(NAME cli_goal_plan_equals_steps_${goal_task}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/goal_plan_check.py
                     $<TARGET_FILE:uamp> ${PROJECT_SOURCE_DIR} ${goal_task})
    set_tests_properties(cli_goal_plan_equals_steps_${goal_task} PROPERTIES LABELS "cli;slow" TIMEOUT 900)
  endforeach()
  # `uamp robustness` end to end on the bundled cabinet task: zero disturbance gives 100 % and each
  # trial the numbers of `uamp simulate` with its seed; --jobs 1 and 2 write the same document; bad
  # parameters exit 2 with their pointers.
  add_test(NAME cli_robustness_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/robustness_check.py
                   $<TARGET_FILE:uamp> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_robustness_test PROPERTIES LABELS cli TIMEOUT 1200)
  # `uamp generate` (every family, reproducible, valid documents, bad options) and the generated suite
  # of `uamp bench` on one task per family.
  add_test(NAME cli_generate_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/generate_check.py $<TARGET_FILE:uamp>)
  set_tests_properties(cli_generate_test PROPERTIES LABELS "cli;slow" TIMEOUT 900)
endif()
