uamp_add_benchmark(server_benchmark SOURCES server_benchmark.cpp LIBS uamp::server uamp::dep::json)
target_compile_definitions(server_benchmark PRIVATE UAMP_EXECUTABLE="$<TARGET_FILE:uamp>")
add_dependencies(server_benchmark uamp)
