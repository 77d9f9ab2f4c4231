#!/usr/bin/env bash
# Every benchmark, rerun from scratch, into benchmarks/RESULTS.md (its "full" or "quick" block):
# the kernels (Google Benchmark), then the four mappers (uwsfm, INC-NAV, COLMAP-DEF, COLMAP-PRO)
# on the same database of each rendered preset survey (the paper's Table 1), then the scaling
# series of geometry-only surveys. Installs what is missing (Debian's colmap for the peers,
# benchmark only) and builds Release first.
#
# Usage: benchmarks/run.sh [--quick] [threads=all]
#   full:  presets easy, medium, featureless, turbid, nodules at ~300 images (640x480); scaling
#          500 ... 16,000 images; each mapper stopped after an hour. About a day on 2 cores.
#   quick: presets easy and nodules at ~60 images; scaling 200 and 400 images; 4-minute stops.
#          Sized for 15 minutes on 2 cores once built (not yet timed end to end).
# Environment: UWSFM_BENCHMARK_DIR (workspaces; default /tmp/uwsfm-benchmarks-MODE).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=full
if [ "${1:-}" = --quick ]; then mode=quick; shift; fi
threads=${1:-$(nproc)}

UWSFM_EXTRA_PACKAGES="colmap ${UWSFM_EXTRA_PACKAGES:-}" scripts/setup.sh
uwsfm=$(pwd)/build/bin/uwsfm
driver=$(pwd)/build/bin/peer_benchmark
work=${UWSFM_BENCHMARK_DIR:-/tmp/uwsfm-benchmarks-$mode}
rm -rf "$work"
mkdir -p "$work"
rows=$work/rows.jsonl
started=$(date -u '+%Y-%m-%d %H:%M UTC')
start_seconds=$(date +%s)

if [ "$mode" = quick ]; then
  presets=(easy nodules); preset_images=60; sizes=(200 400); timeout=240
  scaling_peers=uwsfm,inc-nav,colmap-def
  kernel_args=(--benchmark_min_time=0.05 --benchmark_filter='640|P3p|Bundle.*threads:1|PoseGraph|Spectral')
  simulator_filter=Rendered
else
  presets=(easy medium featureless turbid nodules); preset_images=300; sizes=(500 1000 2000 4000 8000 16000)
  timeout=3600; scaling_peers=uwsfm,inc-nav,colmap-def,colmap-pro
  kernel_args=(--benchmark_min_time=1); simulator_filter=.
fi

echo "[run.sh] kernels" >&2
build/bin/kernels_benchmark "${kernel_args[@]}" --benchmark_out="$work/kernels.json" --benchmark_out_format=json >/dev/null
build/bin/sim_benchmark --benchmark_filter="$simulator_filter" \
  --benchmark_out="$work/simulator.json" --benchmark_out_format=json >/dev/null

for preset in "${presets[@]}"; do
  echo "[run.sh] $preset: simulate, priors, normalize, extract, match" >&2
  survey=$work/$preset
  "$uwsfm" --threads "$threads" simulate --preset "$preset" --images "$preset_images" --out "$survey" >/dev/null
  for stage in priors normalize extract match; do
    "$uwsfm" --threads "$threads" "$stage" --workspace "$survey" >/dev/null 2>>"$work/$preset.log"
  done
  "$driver" run --workspace "$survey" --survey "$preset" --kind table --timeout "$timeout" --threads "$threads" \
    --uwsfm "$uwsfm" --rows "$rows"
done

for images in "${sizes[@]}"; do
  echo "[run.sh] geometry-only survey of $images images" >&2
  survey=$work/scaling-$images
  "$uwsfm" simulate --preset medium --images "$images" --geometry-only --out "$survey" >/dev/null
  "$uwsfm" priors --workspace "$survey" >/dev/null
  "$driver" run --workspace "$survey" --survey "scaling-$images" --kind scaling --peers "$scaling_peers" \
    --timeout "$timeout" --threads "$threads" --uwsfm "$uwsfm" --rows "$rows"
done

cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
memory=$(free -g | awk '/^Mem:/ {print $2}')
preamble="## All benchmarks, $mode run (\`benchmarks/run.sh$([ "$mode" = quick ] && echo ' --quick') $threads\`), $started

Machine: $(nproc) cores ($cpu), $memory GiB; Debian $(cat /etc/debian_version); uwsfm at commit
$(git rev-parse --short HEAD)$(git diff --quiet || echo ' (with local changes)'); $(colmap help 2>&1 | grep -m1 -o 'COLMAP [0-9.]*' || echo 'COLMAP not found');
every mapper on $threads threads, one after the other on the same database of each survey, each
stopped after $timeout s. The whole run took $(( ($(date +%s) - start_seconds) / 60 )) minutes.
Figures as measured: shortfalls against the targets are named below the tables by hand."
"$driver" table --rows "$rows" --kernels "$work/kernels.json" "$work/simulator.json" --mode "$mode" \
  --preamble "$preamble" --results benchmarks/RESULTS.md
echo "[run.sh] wrote benchmarks/RESULTS.md ($mode block); workspaces in $work" >&2
