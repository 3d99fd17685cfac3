uamp_add_test(cli_test SOURCES cli_test.cpp LIBS uamp_test_task_rules uamp::dep::json Eigen3::Eigen LABELS cli)
target_compile_definitions(cli_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>" UAMP_VERSION="${PROJECT_VERSION}")
add_dependencies(cli_test uamp)
uamp_add_test(cli_contract_test SOURCES cli_contract_test.cpp LIBS uamp::dep::json Eigen3::Eigen LABELS cli)
target_compile_definitions(cli_contract_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(cli_contract_test uamp)
