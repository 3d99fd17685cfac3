# The `uamp` command line. One source file per subcommand (src/<name>_command.cpp); each registers itself
# with UAMP_REGISTER_COMMAND, so adding a command is a new file plus one line in SOURCES below.
add_executable(uamp
  src/main.cpp
  src/command.cpp
  src/task_input.cpp
  src/validate_command.cpp
  src/plan_command.cpp
  src/bench_command.cpp
  src/generate_command.cpp
  src/generated_suite.cpp
  src/plan_summary.cpp
  src/sim_summary.cpp
  src/simulate_command.cpp
  src/plan_and_simulate_command.cpp
  src/execute_command.cpp
  src/robustness_command.cpp
  src/progress.cpp
  src/output_file.cpp
  src/serve_command.cpp
  src/rpc_client.cpp
  src/token_file.cpp)
target_include_directories(uamp PRIVATE src)
target_link_libraries(uamp PRIVATE uamp::server uamp::report uamp::proto uamp::exec uamp::bench_suite uamp::sim uamp::planner uamp::model_io uamp::model uamp::dep::cli11 uamp::dep::asio uamp::warnings)
target_compile_definitions(uamp PRIVATE UAMP_VERSION="${PROJECT_VERSION}")
# GCC 12 reports a false -Wnull-dereference inside libstdc++ strings inlined into CLI11 2.1.2's parser
# (source options come after the target's warning flags, so this one wins).
get_target_property(_uamp_cli_sources uamp SOURCES)
set_source_files_properties(${_uamp_cli_sources} PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
