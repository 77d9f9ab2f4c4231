#!/usr/bin/env bash
# Installs the Debian packages uwsfm needs (where missing) and builds it into build/.
# As root it runs apt-get itself; otherwise it prints the one apt-get line to run and stops
# (scripts/packages.sh).
# Environment: UWSFM_BUILD_DIR (default build), UWSFM_BUILD_TYPE (default Release),
# UWSFM_JOBS (default: all cores), UWSFM_EXTRA_PACKAGES (more packages, e.g. colmap for tests).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev libopencv-dev libopengv-dev
  libgeographiclib-dev libflann-dev libspectra-dev libsqlite3-dev libopenblas-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgdal-dev libexiv2-dev libyaml-cpp-dev libgtest-dev libbenchmark-dev libopenmpi-dev openmpi-bin
)
# shellcheck disable=SC2206
packages+=(${UWSFM_EXTRA_PACKAGES:-})

scripts/packages.sh "${packages[@]}"

build_dir=${UWSFM_BUILD_DIR:-build}
jobs=${UWSFM_JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${UWSFM_BUILD_TYPE:-Release}" >/dev/null
cmake --build "$build_dir" -j "$jobs"
echo "setup: built $build_dir/bin/uwsfm" >&2
