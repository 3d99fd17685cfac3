#!/usr/bin/env bash
# Sets up (scripts/setup.sh), then runs the whole test suite with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
UAMP_CMAKE_ARGS="${UAMP_CMAKE_ARGS:--DUAMP_WARNINGS_AS_ERRORS=ON}" bash scripts/setup.sh
build_dir="${UAMP_BUILD_DIR:-build}"
ctest --test-dir "$build_dir" --output-on-failure -j "${UAMP_JOBS:-$(nproc)}" --timeout 900
