#!/usr/bin/env bash
# Builds and runs tests under sanitizers; exits non-zero on any sanitizer report or test failure.
#
#   bash scripts/sanitize.sh asan   # ASan + UBSan (clang): the whole test suite, in build-asan/
#   bash scripts/sanitize.sh tsan   # TSan (gcc): the server tests and the parallel-collision test, in build-tsan/
#
# build-asan is not the fuzzers' build (scripts/fuzz.sh, build-fuzz/): with libFuzzer's coverage
# instrumentation on every target as well (UAMP_FUZZ=ON: trace-cmp hooks on every comparison), the
# planner ran ~30x slower than the normal build (Sampling.FliesThroughAWindow: no path within its
# 10 s budget in 20 of 20 runs, against 20 solved runs in 6.1 s), with perf showing the coverage and
# poisoning hooks and Eigen left un-inlined, so the suite's wall-clock sampling budgets ran out.
#
# Every report aborts the test that made it (-fno-sanitize-recover=all, halt_on_error), so a report
# is a failed test. Debian's libraries (OMPL, FCL, ODE, urdfdom, Assimp, …) are not instrumented;
# the suppressions in scripts/sanitizers/ say, entry by entry, why each one is not ours.
# UAMP_JOBS (default nproc) bounds the build and the test run; CCACHE_DISABLE=1 measures a cold build.
set -euo pipefail
cd "$(dirname "$0")/.."
# -O2 and line tables only (a report's stack trace still has files and lines; gcc spells line
# tables -g1). Not -O1: with Eigen's expression templates left un-inlined and every access checked
# by UBSan, -O1 ran the planner ~200x slower than the normal build, so that the tests' sampling
# budgets (then wall-clock) ran out; the budgets are counted in work now (uamp/planner/sampling.h), so
# a slow build plans the same, only later and up to the wall-clock caps (20 x sampling_time_s,
# 60 s per optimisation), which a 200x slowdown would still reach. -O2 keeps the sanitizers'
# checks and inlines them.
flags() {
  echo "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 $1 -DNDEBUG"
  echo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 $1 -DNDEBUG"
}
kind="${1:?usage: scripts/sanitize.sh asan|tsan}"
jobs="${UAMP_JOBS:-$(nproc)}"
supp="$PWD/scripts/sanitizers"
export UAMP_SOURCE_DIR="$PWD"

case "$kind" in
  asan)
    build_dir="${UAMP_ASAN_BUILD_DIR:-build-asan}"
    sanitize="address,undefined"
    compiler=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DUAMP_FUZZ=OFF)
    mapfile -t flags < <(flags -gline-tables-only)
    targets=()            # everything
    ctest_args=()         # the whole suite
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
    export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
    ;;
  tsan)
    build_dir="${UAMP_TSAN_BUILD_DIR:-build-tsan}"
    sanitize="thread"
    compiler=()
    mapfile -t flags < <(flags -g1)
    targets=(server_test planner_ompl_seeds_test planner_collision_test)
    ctest_args=(-R "^(Server|ThreadOmplSeeds|CollisionThreads)\.")
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
    ;;
  *)
    echo "usage: scripts/sanitize.sh asan|tsan" >&2
    exit 2
    ;;
esac

start=$(date +%s)
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${flags[@]}" -DUAMP_SANITIZE="$sanitize" \
  "${compiler[@]}" -DUAMP_BUILD_BENCHMARKS=OFF >/dev/null
if ((${#targets[@]})); then
  cmake --build "$build_dir" -j "$jobs" --target "${targets[@]}"
else
  cmake --build "$build_dir" -j "$jobs"
fi
built=$(date +%s)
echo "sanitize $kind: built in $((built - start)) s"
status=0
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 1800 "${ctest_args[@]}" || status=$?
end=$(date +%s)
echo "sanitize $kind: tests ran in $((end - built)) s (exit $status)"
# A report that did not fail its test (it should always do) still counts.
if grep -rlE "ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:|WARNING: ThreadSanitizer" \
     "$build_dir/Testing/Temporary/" >/dev/null 2>&1; then
  echo "sanitize $kind: a sanitizer report is in $build_dir/Testing/Temporary/LastTest.log"
  status=1
fi
exit "$status"
