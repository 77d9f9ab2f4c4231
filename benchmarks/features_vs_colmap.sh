#!/usr/bin/env bash
# Feature extraction and matching, uwsfm against Debian's COLMAP 3.8 CPU path, on the same
# simulated images with the same feature budget and the same spatial pairs (prior centres,
# same radius and neighbour count), measured in the same run. Prints a Markdown table row set.
# Usage: benchmarks/features_vs_colmap.sh [images=100] [width=640] [height=480] [max_features=8192]
set -euo pipefail
cd "$(dirname "$0")/.."
images=${1:-100}; width=${2:-640}; height=${3:-480}; max_features=${4:-8192}
uwsfm=${UWSFM_BUILD_DIR:-build}/bin/uwsfm
command -v colmap >/dev/null || { echo "colmap is not installed (apt-get install colmap)"; exit 1; }
command -v sqlite3 >/dev/null || { echo "sqlite3 is not installed (apt-get install sqlite3)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seconds() { local start=$1; echo "$(date +%s.%N) - $start" | bc; }

"$uwsfm" simulate --preset easy --images "$images" --width "$width" --height "$height" --out "$work/ws" >/dev/null 2>&1
"$uwsfm" priors --workspace "$work/ws" >/dev/null
n=$(ls "$work/ws/images" | wc -l)
params=$(sed -n 's/^params: \[ \(.*\) \]/\1/p' "$work/ws/camera.yaml" | tr -d ' ')

start=$(date +%s.%N)
"$uwsfm" extract --workspace "$work/ws" --max-features "$max_features" >/dev/null 2>"$work/uwsfm_extract.log"
t_uwsfm_extract=$(seconds "$start")
start=$(date +%s.%N)
"$uwsfm" match --workspace "$work/ws" --radius 5.2 --max-neighbours 30 >"$work/uwsfm_match.txt" 2>"$work/uwsfm_match.log"
t_uwsfm_match=$(seconds "$start")

start=$(date +%s.%N)
colmap feature_extractor --database_path "$work/colmap.db" --image_path "$work/ws/images" \
  --ImageReader.camera_model OPENCV_FISHEYE --ImageReader.single_camera 1 --ImageReader.camera_params "$params" \
  --SiftExtraction.use_gpu 0 --SiftExtraction.max_num_features "$max_features" >"$work/colmap_extract.log" 2>&1
t_colmap_extract=$(seconds "$start")
# COLMAP's spatial matcher reads the prior centres from its images table: give it ours.
sqlite3 "$work/colmap.db" "ATTACH '$work/ws/database.db' AS u;
  UPDATE images SET prior_tx = (SELECT prior_tx FROM u.images WHERE u.images.name = images.name),
                    prior_ty = (SELECT prior_ty FROM u.images WHERE u.images.name = images.name),
                    prior_tz = (SELECT prior_tz FROM u.images WHERE u.images.name = images.name);"
start=$(date +%s.%N)
colmap spatial_matcher --database_path "$work/colmap.db" --SiftMatching.use_gpu 0 --SpatialMatching.is_gps 0 \
  --SpatialMatching.max_num_neighbors 30 --SpatialMatching.max_distance 5.2 >"$work/colmap_match.log" 2>&1
t_colmap_match=$(seconds "$start")

features_ours=$(sqlite3 "$work/ws/database.db" "SELECT AVG(rows) FROM keypoints")
features_colmap=$(sqlite3 "$work/colmap.db" "SELECT AVG(rows) FROM keypoints")
pairs_ours=$(sqlite3 "$work/ws/database.db" "SELECT COUNT(*) FROM matches")
pairs_colmap=$(sqlite3 "$work/colmap.db" "SELECT COUNT(*) FROM matches")
verified_ours=$(sqlite3 "$work/ws/database.db" "SELECT COUNT(*), AVG(rows) FROM two_view_geometries WHERE rows >= 15" | tr '|' ' ')
verified_colmap=$(sqlite3 "$work/colmap.db" "SELECT COUNT(*), AVG(rows) FROM two_view_geometries WHERE rows >= 15" | tr '|' ' ')
echo "| stage | uwsfm | COLMAP 3.8 CPU | COLMAP / uwsfm |"
echo "| --- | --- | --- | --- |"
printf "| extraction, %d images %dx%d | %.1f s (%.0f features/image) | %.1f s (%.0f features/image) | %.2f |\n" \
  "$n" "$width" "$height" "$t_uwsfm_extract" "$features_ours" "$t_colmap_extract" "$features_colmap" \
  "$(echo "$t_colmap_extract / $t_uwsfm_extract" | bc -l)"
printf "| spatial matching + verification | %.1f s (%d pairs, verified/inliers: %s) | %.1f s (%d pairs, verified/inliers: %s) | %.2f |\n" \
  "$t_uwsfm_match" "$pairs_ours" "$verified_ours" "$t_colmap_match" "$pairs_colmap" "$verified_colmap" \
  "$(echo "$t_colmap_match / $t_uwsfm_match" | bc -l)"
