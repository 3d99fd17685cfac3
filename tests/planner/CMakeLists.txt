# Tests of the planner's four libraries (planner/README.md), each executable linking the lowest
# library it tests: uamp::model, uamp::model_io, uamp::collision, uamp::planner.
uamp_add_test(planner_kinematics_test SOURCES kinematics_test.cpp LIBS uamp::model LABELS planner)
target_compile_definitions(planner_kinematics_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_vkc_test SOURCES vkc_test.cpp LIBS uamp::model LABELS planner)
target_compile_definitions(planner_vkc_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_world_test SOURCES world_test.cpp LIBS uamp::model LABELS planner)
target_compile_definitions(planner_world_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_ik_test SOURCES ik_test.cpp LIBS uamp::model LABELS planner)
target_compile_definitions(planner_ik_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_trajectory_test
  SOURCES trajectory_test.cpp ${PROJECT_SOURCE_DIR}/tests/allocation_counter.cpp
  LIBS uamp::model_io LABELS planner)
target_compile_definitions(planner_trajectory_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_optimization_test SOURCES optimization_test.cpp LIBS uamp::bench_suite LABELS planner)
target_compile_definitions(planner_optimization_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_urdf_test SOURCES urdf_test.cpp LIBS uamp::model_io LABELS planner)
target_compile_definitions(planner_urdf_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UAMP_EXPECTED_DATA_DIR="${UAMP_DATA_DIR}")
uamp_add_test(planner_scene_test SOURCES scene_test.cpp LIBS uamp::model_io LABELS planner)
target_compile_definitions(planner_scene_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_vkc_assets_test SOURCES vkc_assets_test.cpp LIBS uamp::model_io LABELS planner)
target_compile_definitions(planner_vkc_assets_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_sampling_test SOURCES sampling_test.cpp LIBS uamp::bench_suite LABELS planner)
target_compile_definitions(planner_sampling_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_collision_test
  SOURCES collision_test.cpp collision_acm_test.cpp collision_reference_test.cpp
    collision_gradient_test.cpp collision_thread_test.cpp collision_models_test.cpp
  LIBS uamp::collision uamp::model_io uamp::dep::fcl LABELS planner)
target_compile_definitions(planner_collision_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Its own executable: it replaces the global operator new to count allocations.
uamp_add_test(planner_collision_alloc_test SOURCES collision_alloc_test.cpp LIBS uamp::collision uamp::model_io
              LABELS planner)
target_compile_definitions(planner_collision_alloc_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(planner_benchmark_test SOURCES benchmark_test.cpp LIBS uamp::bench_suite LABELS planner)
target_compile_definitions(planner_benchmark_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The per-thread OMPL seed streams against OMPL's own global generator.
uamp_add_test(planner_ompl_seeds_test SOURCES ompl_seeds_test.cpp LIBS uamp::planner uamp::dep::ompl
              LABELS planner)
