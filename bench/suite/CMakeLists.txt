# uamp::bench_suite: the planner-quality benchmark suite of `uamp bench` (problems, planner
# configurations, runs and their statistics; values only). proto/benchmark_report.h writes its
# documents, the CLI its processes and files.
uamp_add_module(bench_suite
  SOURCES
    src/benchmark.cpp
    src/suite.cpp
    src/generator.cpp
  PUBLIC_DEPS uamp::planner uamp::model)
