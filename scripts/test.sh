#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite. Test-only peers are installed so that the
# interoperability tests run instead of skipping: Debian's colmap (uwsfm never links or calls
# it), gdal-bin (gdalinfo reads our GeoTIFFs), chromium (loads report.html headless) and sqlite3
# (the tests damage and inspect databases with it).
# The unit tests run first under AddressSanitizer and UBSan (scripts/sanitize.sh, build-sanitize/),
# then the whole suite, whose CTest summary is the last line.
set -euo pipefail
cd "$(dirname "$0")/.."
UWSFM_EXTRA_PACKAGES="colmap gdal-bin chromium sqlite3 ${UWSFM_EXTRA_PACKAGES:-}" scripts/setup.sh
scripts/sanitize.sh
cd "${UWSFM_BUILD_DIR:-build}"
ctest --output-on-failure -j "${UWSFM_JOBS:-$(nproc)}" --timeout 900
