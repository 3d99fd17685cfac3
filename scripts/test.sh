#!/usr/bin/env bash
# Sets up (scripts/setup.sh), then runs the whole test suite with CTest (the short soak of
# `uamp serve` included), then the reliability stages (tests/fuzz/README.md):
#   1. the whole test suite again under ASan + UBSan  (scripts/sanitize.sh asan, build-asan/)
#   2. the server and parallel-collision tests under TSan (scripts/sanitize.sh tsan, build-tsan/)
#   3. every libFuzzer fuzzer for UAMP_FUZZ_SECONDS (default 30) s (scripts/fuzz.sh, in build-asan/)
# UAMP_RELIABILITY=0 skips the three stages (a quick local run). Every stage runs even when an
# earlier one failed; the exit status is non-zero when any failed.
set -euo pipefail
cd "$(dirname "$0")/.."
UAMP_CMAKE_ARGS="${UAMP_CMAKE_ARGS:--DUAMP_WARNINGS_AS_ERRORS=ON}" bash scripts/setup.sh
build_dir="${UAMP_BUILD_DIR:-build}"
stage() {  # name, command...
  local name="$1" start end
  shift
  start=$(date +%s)
  echo "test.sh: == $name"
  if "$@"; then status=ok; else status=FAILED; failed+=("$name"); fi
  end=$(date +%s)
  timings+=("$(printf '%-28s %-6s %5d s' "$name" "$status" $((end - start)))")
}
failed=()
timings=()
stage "ctest" ctest --test-dir "$build_dir" --output-on-failure -j "${UAMP_JOBS:-$(nproc)}" --timeout 900
if [ "${UAMP_RELIABILITY:-1}" != 0 ]; then
  stage "ASan+UBSan: whole suite" bash scripts/sanitize.sh asan
  stage "TSan: server, collision" bash scripts/sanitize.sh tsan
  stage "fuzz ${UAMP_FUZZ_SECONDS:-30} s each" bash scripts/fuzz.sh "${UAMP_FUZZ_SECONDS:-30}"
fi
printf 'test.sh: %s\n' "${timings[@]}"
if ((${#failed[@]})); then
  echo "test.sh: FAILED: ${failed[*]}"
  exit 1
fi
echo "test.sh: every stage passed"
