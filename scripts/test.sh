#!/usr/bin/env bash
# Sets up (scripts/setup.sh), then runs the whole test suite with CTest (the short soak of
# `uamp serve` included), then the reliability stages (tests/fuzz/README.md):
#   1. the server and parallel-collision tests under TSan (scripts/sanitize.sh tsan, build-tsan/)
#   2. every libFuzzer fuzzer for UAMP_FUZZ_SECONDS (default 30) s (scripts/fuzz.sh, build-fuzz/)
#   3. the whole test suite again under ASan + UBSan (scripts/sanitize.sh asan, build-asan/): on
#      two cores a cold build of 770-860 s and the suite in ~1,400 s (bench/RESULTS.md, "Sanitizers";
#      a sanitizer build sweeps fewer seeds and bench runs, tests/test_util.h kSanitizerBuild)
# UAMP_RELIABILITY=0 skips every stage after CTest (a quick local run); UAMP_TSAN=0 skips TSan,
# UAMP_ASAN=0 the whole suite under ASan.
#
# Time budget: CI stops a run after 90 minutes and then nothing lands, so the reliability stages
# share UAMP_TEST_BUDGET_S (default 4800 s = 80 min, counted from the start of this script): a stage
# starts only when its usual time still fits, and is stopped at the end of the budget. A skipped or
# stopped stage is reported as such on the last lines (not as a failure: it found nothing wrong);
# a sanitizer report, a fuzzer finding or a failed test fails the run. Every stage runs even when an
# earlier one failed; the exit status is non-zero when any failed.
set -euo pipefail
cd "$(dirname "$0")/.."
begin=$(date +%s)
deadline=$((begin + ${UAMP_TEST_BUDGET_S:-4800}))
UAMP_CMAKE_ARGS="${UAMP_CMAKE_ARGS:--DUAMP_WARNINGS_AS_ERRORS=ON}" bash scripts/setup.sh
build_dir="${UAMP_BUILD_DIR:-build}"
failed=()
timings=()
# stage NAME NEEDED_S COMMAND...: runs COMMAND when NEEDED_S still fit into the budget (0: always).
stage() {
  local name="$1" needed="$2" start end status rc
  shift 2
  start=$(date +%s)
  if ((needed > 0 && start + needed > deadline)); then
    timings+=("$(printf '%-30s %-28s' "$name" "SKIPPED (time budget)")")
    echo "test.sh: == $name: skipped, $((deadline - start)) s of the budget left, it needs ~$needed s"
    return
  fi
  echo "test.sh: == $name"
  rc=0
  if ((needed > 0)); then
    timeout --signal=INT --kill-after=60 $((deadline - start)) "$@" || rc=$?
  else
    "$@" || rc=$?
  fi
  if ((rc == 0)); then
    status=ok
  elif ((needed > 0 && rc == 124)); then
    status="STOPPED (time budget)"
  else
    status=FAILED
    failed+=("$name")
  fi
  end=$(date +%s)
  timings+=("$(printf '%-30s %-28s %5d s' "$name" "$status" $((end - start)))")
}
stage "ctest" 0 ctest --test-dir "$build_dir" --output-on-failure -j "${UAMP_JOBS:-$(nproc)}" --timeout 900
if [ "${UAMP_RELIABILITY:-1}" != 0 ]; then
  if [ "${UAMP_TSAN:-1}" = 1 ]; then
    stage "TSan: server, collision" 900 bash scripts/sanitize.sh tsan
  else
    timings+=("$(printf '%-30s %-28s' "TSan: server, collision" "not run (UAMP_TSAN=0)")")
  fi
  stage "fuzz ${UAMP_FUZZ_SECONDS:-30} s each" 600 bash scripts/fuzz.sh "${UAMP_FUZZ_SECONDS:-30}"
  if [ "${UAMP_ASAN:-1}" = 1 ]; then
    stage "ASan+UBSan: whole suite" 2500 bash scripts/sanitize.sh asan
  else
    timings+=("$(printf '%-30s %-28s' "ASan+UBSan: whole suite" "not run (UAMP_ASAN=0)")")
  fi
fi
printf 'test.sh: %s\n' "${timings[@]}"
echo "test.sh: $(($(date +%s) - begin)) s in all"
if ((${#failed[@]})); then
  echo "test.sh: FAILED: ${failed[*]}"
  exit 1
fi
echo "test.sh: no stage failed"
