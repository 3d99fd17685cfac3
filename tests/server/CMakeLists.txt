uamp_add_test(server_test SOURCES server_test.cpp LIBS uamp::server uamp::dep::json LABELS server)
target_compile_definitions(server_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_VERSION="${PROJECT_VERSION}")
uamp_add_test(serve_process_test SOURCES serve_process_test.cpp LIBS uamp::dep::json Eigen3::Eigen LABELS server)
target_compile_definitions(serve_process_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(serve_process_test uamp)
uamp_add_test(server_access_test SOURCES server_access_test.cpp LIBS uamp::server uamp::dep::json LABELS server)
target_compile_definitions(server_access_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(server_execute_test SOURCES server_execute_test.cpp LIBS uamp::server uamp::dep::json LABELS server)
target_compile_definitions(server_execute_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
