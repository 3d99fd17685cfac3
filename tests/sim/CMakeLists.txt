uamp_add_test(sim_physics_test SOURCES physics_test.cpp LIBS uamp::sim LABELS sim)
target_compile_definitions(sim_physics_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uamp_add_test(sim_simulate_test SOURCES simulate_test.cpp LIBS uamp::sim LABELS sim)
target_compile_definitions(sim_simulate_test PRIVATE UAMP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
