# proto: the JSON documents (task, plan, simulation result), their schemas and their conversion to and
# from the domain types. JSON stays private: public headers use std types and the model's types only.
uamp_add_module(proto
  SOURCES
    src/problem.cpp
    src/json_value.cpp
    src/json_location.cpp
    src/json_checks.cpp
    src/rpc.cpp
    src/paths.cpp
    src/model_loader.cpp
    src/task_parser.cpp
    src/plan_json.cpp
    src/task_writer.cpp
    src/benchmark_report.cpp
    src/sim_json.cpp
    src/exec_json.cpp
    src/bench_run.cpp
    src/robustness.cpp
    src/robustness_report.cpp
  PUBLIC_DEPS uamp::bench_suite uamp::exec uamp::sim uamp::model_io uamp::model
  PRIVATE_DEPS uamp::dep::json)
