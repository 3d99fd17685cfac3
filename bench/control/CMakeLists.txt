uamp_add_benchmark(control_bench SOURCES control_bench.cpp LIBS uamp::control uamp::dep::nlopt)
target_include_directories(control_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/control
                           ${PROJECT_SOURCE_DIR}/tests)
