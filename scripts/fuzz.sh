#!/usr/bin/env bash
# Builds every libFuzzer fuzzer of tests/fuzz (clang, ASan + UBSan, coverage instrumentation) and
# runs each for SECONDS (default 60), one after the other. Exits non-zero when any fuzzer crashed,
# broke a property or leaked; the input that did it is in $UAMP_FUZZ_BUILD_DIR/artifacts/ (copy it
# into tests/fuzz/regressions/<fuzzer>/ once fixed, so the fuzz_<fuzzer>_regressions test replays it).
#
#   bash scripts/fuzz.sh 600          # ten minutes per fuzzer
#   UAMP_FUZZERS="task urdf" bash scripts/fuzz.sh 30
#
# The build is build-fuzz/ (UAMP_FUZZ_BUILD_DIR): scripts/sanitize.sh asan's flags plus libFuzzer's
# coverage instrumentation (UAMP_FUZZ=ON), only the fuzzers and what they link. The corpus each run
# grows is kept in build-fuzz/corpus/<fuzzer>/;
# the seeds are tests/fuzz/seeds/<fuzzer>/, tests/fuzz/regressions/<fuzzer>/ and the bundled files
# (examples/*.json for the task fuzzer, models/**/*.urdf for the URDF fuzzer).
set -euo pipefail
cd "$(dirname "$0")/.."
# -O2 and line tables only, as scripts/sanitize.sh asan (the same build; the reason is there).
flags=(-DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG"
       -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG")
seconds="${1:-60}"
build_dir="${UAMP_FUZZ_BUILD_DIR:-build-fuzz}"
jobs="${UAMP_JOBS:-$(nproc)}"
fuzzers=(${UAMP_FUZZERS:-task rpc_line urdf plan_json})

# Keep in step with scripts/sanitize.sh asan (and UAMP_FUZZ=ON).
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${flags[@]}" -DUAMP_SANITIZE=address,undefined \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DUAMP_FUZZ=ON -DUAMP_BUILD_BENCHMARKS=OFF >/dev/null
targets=()
for f in "${fuzzers[@]}"; do targets+=("fuzz_$f"); done
cmake --build "$build_dir" -j "$jobs" --target "${targets[@]}"

declare -A seeds=(
  [task]="examples"
  [rpc_line]=""
  [urdf]="models models/objects"
  [plan_json]=""
)
declare -A dicts=([task]=json.dict [rpc_line]=json.dict [urdf]=urdf.dict [plan_json]=json.dict)

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export UAMP_SOURCE_DIR="$PWD"
failed=()
summary=()
for f in "${fuzzers[@]}"; do
  corpus="$build_dir/corpus/$f"
  artifacts="$build_dir/artifacts/$f"
  mkdir -p "$corpus" "$artifacts"
  log="$build_dir/fuzz-$f.log"
  echo "fuzz: $f for ${seconds}s (log $log)"
  # shellcheck disable=SC2086
  if "$build_dir/bin/fuzz_$f" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=4096 \
      -max_len=262144 -print_final_stats=1 -dict="tests/fuzz/${dicts[$f]}" \
      -artifact_prefix="$artifacts/" "$corpus" "tests/fuzz/seeds/$f" "tests/fuzz/regressions/$f" \
      ${seeds[$f]} >"$log" 2>&1; then
    status=ok
  else
    status=FAILED
    failed+=("$f")
    tail -n 60 "$log"
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  size=$(find "$corpus" -type f | wc -l)
  summary+=("$(printf '%-10s %-6s %8s runs %6s exec/s  %s  corpus %s files' "$f" "$status" "${runs:-?}" "${rate:-?}" "${cov:-cov: ?}" "$size")")
done
printf 'fuzz: %s\n' "${summary[@]}"
if ((${#failed[@]})); then
  echo "fuzz: FAILED: ${failed[*]} (inputs in $build_dir/artifacts/)"
  exit 1
fi
echo "fuzz: every fuzzer ran ${seconds}s without a finding"
