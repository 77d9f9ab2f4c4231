#!/usr/bin/env bash
# The dense stage on rendered surveys against the true terrain the simulator wrote: `uwsfm run`
# (every stage, dense included) on a simulated preset at each size, then one markdown row per
# survey from reports/dense_eval.json and the stage log: depth maps, time per depth map and per
# megapixel, the cloud's distance to the true surface, completeness, the dense and the sparse
# DEM's height error, the boulders' tops.
# Usage: benchmarks/dense.sh [preset=medium] [images=100] [threads=0] [sizes="640x480 1600x1200"]
#   A 1600x1200 survey's depth maps are computed at its own size (dense.max_image_size 0).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-medium}; images=${2:-100}; threads=${3:-0}; sizes=${4:-"640x480 1600x1200"}
uwsfm=${UWSFM_BIN:-"$(pwd)/${UWSFM_BUILD_DIR:-build}/bin/uwsfm"}
work=${UWSFM_BENCHMARK_DIR:-$(mktemp -d)}
echo "workspace: $work" >&2
echo "| survey | registered | depth maps | s per map | s per Mpx | points | cloud to truth, median / p90 (mm) | shape median (mm) | GSD (mm) | completeness | dense DEM median (mm) | sparse DEM median (mm) | boulders within 2 cm |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for size in $sizes; do
  width=${size%x*}; height=${size#*x}
  ws="$work/$preset-$size"
  "$uwsfm" --threads "$threads" simulate --preset "$preset" --images "$images" --width "$width" --height "$height" \
    --out "$ws" >/dev/null
  echo "{\"dense\": {\"max_image_size\": 0}}" >"$ws.json"
  "$uwsfm" --threads "$threads" run --workspace "$ws" --config "$ws.json" >"$ws.log" 2>&1
  # The sparse DEM is exported after eval: evaluate once more to compare it.
  "$uwsfm" eval --workspace "$ws" >/dev/null
  python3 - "$ws" "$width" "$height" "$preset" <<'PY'
import json, re, sys
ws, width, height, preset = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
e = json.load(open(ws + "/reports/dense_eval.json"))
state = json.load(open(ws + "/reports/run_state.json"))["stages"]
dense = state["dense"]["summary"]
maps = int(re.search(r"(\d+) depth maps", dense).group(1))
per_map = float(re.search(r"([\d.]+) s each", dense).group(1))
registered = json.load(open(ws + "/reports/map.json"))["registered"]
gsd = e["completeness_cell_m"] / 2  # the completeness cells are half the DEM's: 2 GSD
mm = lambda v: f"{1000 * v:.1f}"
dem = lambda key: mm(e[key]["median_error_m"]) if key in e else "-"
print(f"| {preset}, {width}x{height} | {registered} | {maps} | {per_map:.1f} | {per_map / (width * height / 1e6):.1f} | "
      f"{e['points']} | {mm(e['median_distance_m'])} / {mm(e['p90_distance_m'])} | {mm(e['shape_median_distance_m'])} | "
      f"{mm(gsd)} | {100 * e['completeness']:.0f}% | {dem('dense_dem')} | {dem('sparse_dem')} | "
      f"{e['boulders_within_2cm']} of {e['boulders']} |")
PY
done
