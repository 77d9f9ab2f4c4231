#!/usr/bin/env bash
# Sets up uwsfm and runs the main job on a built-in default: a simulated lawnmower survey
# (rendered images, navigation with realistic errors, ground truth) through `uwsfm run` (every
# stage, resumable), then prints the evaluation table. The workspace stays in build/demo (or
# $UWSFM_DEMO_WS); running the script again simulates afresh.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
uwsfm="${UWSFM_BUILD_DIR:-build}/bin/uwsfm"
workspace=${UWSFM_DEMO_WS:-${UWSFM_BUILD_DIR:-build}/demo}
rm -rf "$workspace"

echo "== simulate: a small 'easy' survey, 640x480 fisheye images, navigation with errors =="
"$uwsfm" simulate --preset easy --images 100 --out "$workspace"
echo "== run: priors, normalize, extract, match, map (hierarchical), dense, eval, report, export =="
"$uwsfm" run --workspace "$workspace" --config scripts/demo_config.json
echo
echo "== eval: the model against the navigation and the simulated truth, the dense products against its terrain =="
"$uwsfm" eval --workspace "$workspace"
echo
echo "demo: model in $workspace/sparse (COLMAP text and binary); dense cloud, DEM and true orthomosaic in"
echo "      $workspace/dense; report in $workspace/reports/report.html;"
echo "      products in $workspace/export (PLY, trajectory CSV/GeoJSON, OpenMVS workspace, DEM and"
echo "      orthomosaic GeoTIFF); re-running 'uwsfm run --workspace $workspace' does nothing."
