# The bounded load test of `uamp serve` (tests/soak/soak.cpp). CTest runs a short version (45 s);
# scripts/soak.sh runs any length (the 10-minute figures are in bench/RESULTS.md).
add_executable(uamp_soak soak.cpp)
target_link_libraries(uamp_soak PRIVATE uamp::dep::json uamp::warnings Threads::Threads)
target_include_directories(uamp_soak PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(uamp_soak uamp)
add_test(NAME soak_short
         COMMAND uamp_soak --uamp $<TARGET_FILE:uamp> --duration-s 45 --clients 16 --workers 2)
set_tests_properties(soak_short PROPERTIES LABELS soak TIMEOUT 600
                     ENVIRONMENT "UAMP_DATA_DIR=${PROJECT_SOURCE_DIR}")
