# server: the JSON-RPC 2.0 service over TCP (contract: shared/spec/protocol.md). Asio and JSON stay
# private: the public header uses std types only.
uamp_add_module(server
  SOURCES
    src/server.cpp
    src/envelope.cpp
    src/methods.cpp
    src/worker_pool.cpp
    src/scheduling.cpp
    src/bench_run.cpp
  PUBLIC_DEPS uamp::proto uamp::exec uamp::bench_suite uamp::sim uamp::planner
  PRIVATE_DEPS uamp::dep::asio uamp::dep::json)
target_compile_definitions(uamp_server PRIVATE UAMP_VERSION="${PROJECT_VERSION}")
