# scripts/cluster.sh with the real HAProxy in front of three `uamp serve` processes (loopback only).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cluster_haproxy_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cluster_test.py
                 $<TARGET_FILE:uamp> ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster_haproxy_test PROPERTIES LABELS "cluster;server" TIMEOUT 300)
# `uamp bench --endpoint` through HAProxy with a server killed mid-suite, and --shard + merge: the
# outputs equal a local run's with the timing fields masked. Not in sanitizer builds: there its
# 72-run suite takes ~40 times as long (273 s locally under ASan) and the kill must land mid-suite;
# the code it drives runs under the sanitizers in Server.BenchRun and the other server tests.
if(NOT UAMP_SANITIZE)
  add_test(NAME cluster_bench_fleet_test
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/bench_fleet_test.py
                   $<TARGET_FILE:uamp> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cluster_bench_fleet_test PROPERTIES LABELS "cluster;cli;server" TIMEOUT 400)
endif()
