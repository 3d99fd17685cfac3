# Execution with monitoring and replanning (uamp/exec/execute.h) under the simulation's faults, on
# the bundled cabinet task; the command line's `uamp execute` (documents, exit status, determinism
# across processes).
uamp_add_test(exec_test SOURCES exec_test.cpp
              LIBS uamp::exec uamp::proto uamp::planner uamp_test_task_rules uamp::dep::json LABELS exec)
target_compile_definitions(exec_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME exec.cli
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/execute_check.py $<TARGET_FILE:uamp>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(exec.cli PROPERTIES LABELS "exec;cli" TIMEOUT 300)
