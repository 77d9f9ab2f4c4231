#!/usr/bin/env bash
# Sets up uwsfm and runs the main job on a built-in default: a simulated lawnmower survey
# (rendered images, navigation with realistic errors, ground truth) through every stage that
# exists so far, and prints the evaluation table. The workspace stays in build/demo (or $UWSFM_DEMO_WS).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
uwsfm="${UWSFM_BUILD_DIR:-build}/bin/uwsfm"
workspace=${UWSFM_DEMO_WS:-${UWSFM_BUILD_DIR:-build}/demo}
rm -rf "$workspace"

echo "== simulate: a small 'easy' survey, 640x480 fisheye images =="
"$uwsfm" simulate --preset easy --images 100 --out "$workspace"
echo "== priors: navigation -> camera prior poses with covariance =="
"$uwsfm" priors --workspace "$workspace"
echo "== normalize: remove the artificial lighting =="
"$uwsfm" normalize --workspace "$workspace"
echo "== extract: SIFT features =="
"$uwsfm" extract --workspace "$workspace" --use-normalized --max-features 2500
echo "== match: spatial pairs, matching, verification =="
"$uwsfm" match --workspace "$workspace"
echo "== map: navigation-aided hierarchical SfM (clusters of at most 40 images) =="
"$uwsfm" map --workspace "$workspace" --cluster-size 40
echo "== eval: the model against the navigation and the simulated truth =="
"$uwsfm" eval --workspace "$workspace"
echo
echo "demo: the model is in $workspace/sparse (COLMAP text and binary), its summary in"
echo "      $workspace/reports/map.json, the cluster jobs in $workspace/clusters/;"
echo "      gt_poses.csv holds the simulated truth."
