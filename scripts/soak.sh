#!/usr/bin/env bash
# The load test of `uamp serve` (tests/soak/soak.cpp) for SECONDS (default 600) with 16 clients
# over loopback; builds uamp and uamp_soak into ./build (or $UAMP_BUILD_DIR) first. Prints the
# request counts and the server's RSS at start and end, writes them to $UAMP_BUILD_DIR/soak.json,
# and exits non-zero when a request went unanswered or wrong, the server died or its memory grew.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
build_dir="${UAMP_BUILD_DIR:-build}"
cmake --build "$build_dir" -j "${UAMP_JOBS:-$(nproc)}" --target uamp uamp_soak
UAMP_DATA_DIR="$PWD" "$build_dir/bin/uamp_soak" --uamp "$build_dir/bin/uamp" --duration-s "$seconds" \
  --clients "${UAMP_SOAK_CLIENTS:-16}" --workers 2 --json "$build_dir/soak.json"
