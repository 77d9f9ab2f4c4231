#!/usr/bin/env bash
# Sets up uwsfm and runs the main job on a built-in default: a simulated lawnmower survey
# (rendered images, navigation with realistic errors, ground truth), then every stage that
# exists so far on it, and prints a summary. The workspace stays in build/demo (or $UWSFM_DEMO_WS).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
uwsfm="${UWSFM_BUILD_DIR:-build}/bin/uwsfm"
workspace=${UWSFM_DEMO_WS:-${UWSFM_BUILD_DIR:-build}/demo}
rm -rf "$workspace"

echo "== simulate: a small 'easy' survey, 640x480 fisheye images =="
"$uwsfm" simulate --preset easy --images 120 --out "$workspace"
echo
echo "== priors: navigation -> camera prior poses with covariance =="
"$uwsfm" priors --workspace "$workspace"
echo
echo "demo: workspace $workspace holds images/, nav.csv, camera.yaml, rig.yaml, gt_poses.csv,"
echo "      database.db (images, camera, 6-DoF priors) and priors.csv."
