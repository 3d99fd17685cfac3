uamp_add_benchmark(planner_trajectory_benchmark SOURCES trajectory_benchmark.cpp LIBS uamp::planner)
uamp_add_benchmark(planner_urdf_benchmark SOURCES urdf_benchmark.cpp LIBS uamp::planner)
target_compile_definitions(planner_urdf_benchmark PRIVATE
                           UAMP_BENCH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/../shared/assets")
uamp_add_benchmark(planner_collision_benchmark SOURCES collision_benchmark.cpp LIBS uamp::planner)
target_compile_definitions(planner_collision_benchmark PRIVATE
                           UAMP_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_benchmark(planner_kinematics_benchmark SOURCES kinematics_benchmark.cpp LIBS uamp::planner)
target_compile_definitions(planner_kinematics_benchmark PRIVATE UAMP_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_benchmark(planner_optimization_benchmark SOURCES optimization_benchmark.cpp
                   LIBS uamp::bench_suite)
target_include_directories(planner_optimization_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)
target_include_directories(planner_optimization_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(planner_optimization_benchmark PRIVATE
                           UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_benchmark(planner_sampling_benchmark SOURCES sampling_benchmark.cpp LIBS uamp::bench_suite)
target_include_directories(planner_sampling_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner
                           ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(planner_sampling_benchmark PRIVATE
                           UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_benchmark(planner_bundled_sampling_benchmark SOURCES bundled_sampling_benchmark.cpp
                   LIBS uamp::planner uamp::proto)
target_compile_definitions(planner_bundled_sampling_benchmark PRIVATE
                           UAMP_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_benchmark(planner_symbolic_benchmark SOURCES symbolic_benchmark.cpp LIBS uamp::symbolic)
