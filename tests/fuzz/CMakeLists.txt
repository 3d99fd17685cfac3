# Fuzzers (libFuzzer) of the inputs uamp reads from users and the network, and their regression
# replays (tests/fuzz/README.md).
#
# In every build, fuzz_<name>_replay links the fuzzer's LLVMFuzzerTestOneInput with replay_main.cpp
# and the CTest test fuzz_<name>_regressions runs it on tests/fuzz/regressions/<name>/ (every input
# a fuzzer ever crashed on) and on the seed corpus. With -DUAMP_FUZZ=ON (clang), fuzz_<name> is the
# libFuzzer executable itself; scripts/fuzz.sh builds and runs them.

set(UAMP_FUZZ_TASK_LIBS uamp::proto)
set(UAMP_FUZZ_RPC_LINE_LIBS uamp::server uamp::proto uamp::dep::json)
set(UAMP_FUZZ_URDF_LIBS uamp::model_io Eigen3::Eigen)
set(UAMP_FUZZ_PLAN_JSON_LIBS uamp::proto)

# Seeds beyond tests/fuzz/seeds/<name>/: the bundled files.
set(UAMP_FUZZ_TASK_SEEDS ${PROJECT_SOURCE_DIR}/examples)
set(UAMP_FUZZ_RPC_LINE_SEEDS "")
set(UAMP_FUZZ_URDF_SEEDS ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/models/objects)
set(UAMP_FUZZ_PLAN_JSON_SEEDS "")

set(UAMP_FUZZERS task rpc_line urdf plan_json)
set(UAMP_FUZZERS ${UAMP_FUZZERS} PARENT_SCOPE)
add_custom_target(uamp_fuzzers)

function(uamp_fuzz_target target fuzzer)
  string(TOUPPER ${fuzzer} upper)
  target_link_libraries(${target} PRIVATE ${UAMP_FUZZ_${upper}_LIBS} uamp::warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(fuzzer STREQUAL "rpc_line")
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
  endif()
  target_compile_definitions(${target} PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

foreach(fuzzer ${UAMP_FUZZERS})
  string(TOUPPER ${fuzzer} upper)
  add_executable(fuzz_${fuzzer}_replay ${fuzzer}_fuzzer.cpp replay_main.cpp)
  uamp_fuzz_target(fuzz_${fuzzer}_replay ${fuzzer})
  if(UAMP_FUZZ)
    add_executable(fuzz_${fuzzer} ${fuzzer}_fuzzer.cpp)
    uamp_fuzz_target(fuzz_${fuzzer} ${fuzzer})
    target_compile_options(fuzz_${fuzzer} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(fuzz_${fuzzer} PRIVATE -fsanitize=fuzzer)
    add_dependencies(uamp_fuzzers fuzz_${fuzzer})
  endif()
  add_test(NAME fuzz_${fuzzer}_regressions
           COMMAND fuzz_${fuzzer}_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${fuzzer}
                   ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${fuzzer} ${UAMP_FUZZ_${upper}_SEEDS})
  set_tests_properties(fuzz_${fuzzer}_regressions PROPERTIES LABELS fuzz
                       ENVIRONMENT "UAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

# The bad-input catalogue (README.md), at the CLI and over the server's socket.
uamp_add_test(fuzz_bad_input_test SOURCES bad_input_test.cpp LIBS uamp::server uamp::dep::json Eigen3::Eigen
              LABELS bad_input)
target_compile_definitions(fuzz_bad_input_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(fuzz_bad_input_test uamp)
