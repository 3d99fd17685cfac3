uamp_add_benchmark(sim_benchmark SOURCES sim_benchmark.cpp LIBS uamp::sim uamp::proto)
target_compile_definitions(sim_benchmark PRIVATE UAMP_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
