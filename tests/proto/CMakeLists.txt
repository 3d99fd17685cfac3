add_library(uamp_test_task_rules STATIC task_rules.cpp json_schema.cpp)
target_link_libraries(uamp_test_task_rules PUBLIC uamp::dep::json GTest::gtest PRIVATE uamp::warnings)

uamp_add_test(proto_task_parser_test SOURCES task_parser_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_task_parser_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

uamp_add_test(proto_paths_test SOURCES paths_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_paths_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

uamp_add_test(proto_schema_test SOURCES schema_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_schema_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

uamp_add_test(proto_task_fuzz_test SOURCES task_fuzz_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_task_fuzz_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

uamp_add_test(proto_task_writer_test SOURCES task_writer_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_task_writer_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

uamp_add_test(proto_plan_json_test SOURCES plan_json_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_plan_json_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(proto_sim_json_test SOURCES sim_json_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_sim_json_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(proto_json_rpc_test SOURCES json_rpc_test.cpp LIBS uamp::proto LABELS proto)
target_compile_definitions(proto_json_rpc_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(proto_robustness_test SOURCES robustness_test.cpp
              LIBS uamp::proto uamp_test_task_rules uamp::dep::json LABELS proto)
target_compile_definitions(proto_robustness_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
