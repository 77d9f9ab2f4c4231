#!/usr/bin/env bash
# Time and peak memory (VmHWM, reset at each stage) of every stage of `uwsfm run`, from its
# reports/stage_log.md: a rendered survey at reduced resolution through all stages, and a
# geometry-only survey (priors, cluster, map, eval, report, export; no images to read).
# Usage: benchmarks/stage_memory.sh [rendered images=1000] [geometry-only images=10000] [threads=0]
set -euo pipefail
cd "$(dirname "$0")/.."
rendered=${1:-1000}; geometry=${2:-10000}; threads=${3:-0}
uwsfm=${UWSFM_BIN:-"$(pwd)/${UWSFM_BUILD_DIR:-build}/bin/uwsfm"}
work=${UWSFM_BENCHMARK_DIR:-$(mktemp -d)}
echo "workspace: $work"

"$uwsfm" --threads "$threads" simulate --preset medium --images "$rendered" --width 640 --height 480 \
  --out "$work/rendered" | tail -2
# 2,048 features an image (of up to 6,000 found at 640x480) keep the matching of 13,000 pairs
# within a quarter of an hour on one core; memory per stage scales with it.
echo '{"extract": {"sift": {"max_features": 2048}}}' >"$work/rendered.json"
"$uwsfm" --threads "$threads" run --workspace "$work/rendered" --config "$work/rendered.json" >"$work/rendered.log" 2>&1
echo "## rendered medium survey, $(ls "$work/rendered/images" | wc -l) images at 640x480, 2,048 features each"
cat "$work/rendered/reports/stage_log.md"

"$uwsfm" simulate --preset medium --images "$geometry" --geometry-only --out "$work/geometry" | tail -2
"$uwsfm" --threads "$threads" run --workspace "$work/geometry" >"$work/geometry.log" 2>&1
echo "## geometry-only medium survey, $(grep -c '' "$work/geometry/nav.csv") navigation lines"
cat "$work/geometry/reports/stage_log.md"
