#!/usr/bin/env bash
# The hierarchical mapper against INC-NAV (our incremental mapper with the same priors) and,
# where installed, Debian's COLMAP 3.8 mapper, on one simulated geometry-only survey (the same
# database for all), measured in the same run. Prints uwsfm eval's table for the three models.
# Usage: benchmarks/mappers.sh [preset=medium] [images=1000] [threads=0]
# UWSFM_SKIP_COLMAP=1 leaves COLMAP out (its mapper takes hours on 1,000+ images).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-medium}; images=${2:-1000}; threads=${3:-0}
uwsfm=${UWSFM_BIN:-"$(pwd)/${UWSFM_BUILD_DIR:-build}/bin/uwsfm"}
work=${UWSFM_BENCHMARK_DIR:-$(mktemp -d)}
echo "workspace: $work"
seconds() { local start=$1; echo "$(date +%s.%N) - $start" | bc; }

"$uwsfm" simulate --preset "$preset" --images "$images" --geometry-only --out "$work/hierarchical" | tail -3
"$uwsfm" priors --workspace "$work/hierarchical" >/dev/null
mkdir -p "$work/incremental"
cp "$work/hierarchical"/{database.db,nav.csv,camera.yaml,rig.yaml,gt_poses.csv} "$work/incremental/"

start=$(date +%s.%N)
"$uwsfm" --threads "$threads" map --workspace "$work/incremental" --mode incremental 2>"$work/incremental.log" | head -1
t_incremental=$(seconds "$start")
start=$(date +%s.%N)
"$uwsfm" --threads "$threads" map --workspace "$work/hierarchical" 2>"$work/hierarchical.log" | head -1
t_hierarchical=$(seconds "$start")
models=(--model "$work/hierarchical/sparse" --model "$work/incremental/sparse")
if [ "${UWSFM_SKIP_COLMAP:-0}" != 1 ] && command -v colmap >/dev/null; then
  mkdir -p "$work/colmap"
  cp "$work/hierarchical/database.db" "$work/colmap/database.db"
  start=$(date +%s.%N)
  colmap mapper --database_path "$work/colmap/database.db" --image_path "$work/hierarchical" \
    --output_path "$work/colmap" --Mapper.num_threads "$(nproc)" >"$work/colmap.log" 2>&1 || true
  t_colmap=$(seconds "$start")
  [ -d "$work/colmap/0" ] && models+=(--model "$work/colmap/0")
  echo "COLMAP mapper: ${t_colmap} s"
fi
echo "wall time: hierarchical ${t_hierarchical} s, incremental ${t_incremental} s," \
  "speed-up $(echo "scale=2; $t_incremental / $t_hierarchical" | bc)x"
"$uwsfm" eval --workspace "$work/hierarchical" "${models[@]}"
