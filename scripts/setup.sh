#!/usr/bin/env bash
# Installs the Debian packages uwsfm needs (where missing) and builds it into build/.
# As root it runs apt-get itself; otherwise it prints the one apt-get line to run and stops.
# Environment: UWSFM_BUILD_DIR (default build), UWSFM_BUILD_TYPE (default Release),
# UWSFM_JOBS (default: all cores), UWSFM_EXTRA_PACKAGES (more packages, e.g. colmap for tests).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev libopencv-dev libopengv-dev
  libgeographiclib-dev libflann-dev libspectra-dev libsqlite3-dev libopenblas-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libtbb-dev
  libgdal-dev libexiv2-dev libgtest-dev libbenchmark-dev
)
# shellcheck disable=SC2206
packages+=(${UWSFM_EXTRA_PACKAGES:-})

missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ]; then
    echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "setup: missing Debian packages; run as root:" >&2
    echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
fi

build_dir=${UWSFM_BUILD_DIR:-build}
jobs=${UWSFM_JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${UWSFM_BUILD_TYPE:-Release}" >/dev/null
cmake --build "$build_dir" -j "$jobs"
echo "setup: built $build_dir/bin/uwsfm" >&2
