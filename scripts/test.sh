#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite. Debian's colmap is installed as a test-only
# peer (uwsfm never links or calls it), so the interoperability tests run instead of skipping.
set -euo pipefail
cd "$(dirname "$0")/.."
UWSFM_EXTRA_PACKAGES="colmap ${UWSFM_EXTRA_PACKAGES:-}" scripts/setup.sh
cd "${UWSFM_BUILD_DIR:-build}"
ctest --output-on-failure -j "${UWSFM_JOBS:-$(nproc)}" --timeout 900
