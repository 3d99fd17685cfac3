#!/usr/bin/env bash
# Installs every Debian 12 package that building, testing and benchmarking uamp needs (only what is
# missing, so a second run is quick), then configures and builds into ./build (or $UAMP_BUILD_DIR).
#
#   bash scripts/setup.sh                 # install + configure + build (RelWithDebInfo)
#   UAMP_CMAKE_ARGS="-DUAMP_SANITIZE=address,undefined" UAMP_BUILD_DIR=build-asan bash scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git ccache
  libeigen3-dev libompl-dev libfcl-dev libnlopt-cxx-dev liburdfdom-dev liburdfdom-tools libode-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  nlohmann-json3-dev libasio-dev libcli11-dev libspdlog-dev
  libassimp-dev libqhull-dev liborocos-kdl-dev libtinyxml2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  ompl-demos python3 python3-matplotlib python3-numpy python3-pytest python3-dev pybind11-dev
  clang libclang-rt-14-dev
  chromium
  haproxy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build_dir="${UAMP_BUILD_DIR:-build}"
jobs="${UAMP_JOBS:-$(nproc)}"
# A full disk fails the build with the compiler's "No space left on device" deep in its log: say it
# first. A build folder takes ~1.7 GB; scripts/test.sh's sanitizer and fuzzer folders ~2 GB more.
free_mb=$(df -Pm . | awk 'NR == 2 { print $4 }')
if [ -n "$free_mb" ] && ((free_mb < 4096)); then
  echo "setup: warning: only $free_mb MB free on $(df -P . | awk 'NR == 2 { print $6 }');" \
       "building and testing uamp needs ~4 GB" >&2
fi
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${UAMP_BUILD_TYPE:-RelWithDebInfo}" \
  ${UAMP_CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$jobs"
