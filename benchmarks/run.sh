#!/usr/bin/env bash
# Every benchmark, rerun from scratch, into benchmarks/RESULTS.md (its "full" or "quick" block):
# the kernels (Google Benchmark), then the four mappers (uwsfm, INC-NAV, COLMAP-DEF, COLMAP-PRO)
# on the same database of each rendered preset survey (the paper's Table 1), then the scaling
# series of geometry-only surveys. Installs what is missing (Debian's colmap for the peers,
# benchmark only) and builds Release first.
#
# Usage: benchmarks/run.sh [--quick] [--resume] [threads=all]
#   full:  presets easy, medium, featureless, turbid, nodules at ~300 images (640x480); scaling
#          500 ... 16,000 images; each peer stopped after an hour (and not run at larger sizes),
#          uwsfm never. About half a day on 2 cores.
#   quick: presets easy and nodules at ~40 images; scaling 150 and 300 images (uwsfm and
#          COLMAP-DEF only); 3-minute stops. Under 15 minutes on 2 cores once built.
#   --resume: keep the workspaces and rows of an interrupted run of the same commit and go on
#          from the first survey not finished (the full run outlasts a working session); the
#          table is written at the end.
# Environment: UWSFM_BENCHMARK_DIR (workspaces; default /tmp/uwsfm-benchmarks-MODE).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=full
resume=false
if [ "${1:-}" = --quick ]; then mode=quick; shift; fi
if [ "${1:-}" = --resume ]; then resume=true; shift; fi
threads=${1:-$(nproc)}

UWSFM_EXTRA_PACKAGES="colmap ${UWSFM_EXTRA_PACKAGES:-}" scripts/setup.sh
uwsfm=$(pwd)/build/bin/uwsfm
driver=$(pwd)/build/bin/peer_benchmark
work=${UWSFM_BENCHMARK_DIR:-/tmp/uwsfm-benchmarks-$mode}
$resume || rm -rf "$work"
mkdir -p "$work"
rows=$work/rows.jsonl
touch "$rows"
[ -f "$work/started" ] || date -u '+%Y-%m-%d %H:%M UTC' >"$work/started"
# One commit's figures: a run resumed on another would mix two versions in one table.
commit=$(git rev-parse --short HEAD)$(git diff --quiet || echo '+local changes')
[ -f "$work/commit" ] || echo "$commit" >"$work/commit"
if [ "$(cat "$work/commit")" != "$commit" ]; then
  echo "run.sh: $work holds a run of $(cat "$work/commit"), this is $commit: run without --resume" >&2
  exit 1
fi
# A survey is done once all its mappers ran (its .done marker); one that was interrupted loses
# its rows and runs again whole.
finished() {
  if [ -f "$work/$1/.done" ]; then echo "[run.sh] $1: done in an earlier invocation" >&2; return 0; fi
  grep -v "\"survey\":\"$1\"" "$rows" >"$rows.kept" || true
  mv "$rows.kept" "$rows"
  rm -rf "${work:?}/$1"
  return 1
}

if [ "$mode" = quick ]; then
  presets=(easy nodules); preset_images=40; sizes=(150 300); timeout=180
  scaling_peers=uwsfm,colmap-def
  kernel_args=(--benchmark_min_time=0.05 --benchmark_filter='640|P3p|Bundle.*threads:1|PoseGraph|Spectral')
  simulator_filter=Rendered
else
  presets=(easy medium featureless turbid nodules); preset_images=300; sizes=(500 1000 2000 4000 8000 16000)
  timeout=3600; scaling_peers=uwsfm,inc-nav,colmap-def,colmap-pro
  kernel_args=(--benchmark_min_time=1); simulator_filter=.
fi

# Marks a step done, with its wall time (s) since `step_start`.
mark_done() { echo $(( $(date +%s) - step_start )) >"$work/$1/.done"; }

step_start=$(date +%s)
if ! finished kernels; then
  echo "[run.sh] kernels" >&2
  mkdir -p "$work/kernels"
  build/bin/kernels_benchmark "${kernel_args[@]}" --benchmark_out="$work/kernels/kernels.json" \
    --benchmark_out_format=json >/dev/null
  build/bin/sim_benchmark --benchmark_filter="$simulator_filter" \
    --benchmark_out="$work/kernels/simulator.json" --benchmark_out_format=json >/dev/null
  mark_done kernels
fi

for preset in "${presets[@]}"; do
  step_start=$(date +%s)
  finished "$preset" && continue
  echo "[run.sh] $preset: simulate, priors, normalize, extract, match" >&2
  survey=$work/$preset
  "$uwsfm" --threads "$threads" simulate --preset "$preset" --images "$preset_images" --out "$survey" >/dev/null
  for stage in priors normalize extract match; do
    "$uwsfm" --threads "$threads" "$stage" --workspace "$survey" >/dev/null 2>>"$work/$preset.log"
  done
  "$driver" run --workspace "$survey" --survey "$preset" --kind table --timeout "$timeout" --threads "$threads" \
    --uwsfm "$uwsfm" --rows "$rows"
  mark_done "$preset"
done

for images in "${sizes[@]}"; do
  step_start=$(date +%s)
  if ! finished "scaling-$images"; then
    echo "[run.sh] geometry-only survey of $images images" >&2
    survey=$work/scaling-$images
    "$uwsfm" simulate --preset medium --images "$images" --geometry-only --out "$survey" >/dev/null
    "$uwsfm" priors --workspace "$survey" >/dev/null
    "$driver" run --workspace "$survey" --survey "scaling-$images" --kind scaling --peers "$scaling_peers" \
      --timeout "$timeout" --threads "$threads" --uwsfm "$uwsfm" --rows "$rows"
    mark_done "scaling-$images"
  fi
  # A peer stopped at this size would be stopped at every larger one: it runs no more.
  for peer in $(grep "\"survey\":\"scaling-$images\"" "$rows" | grep '"timed_out":true' |
                sed 's/.*"peer":"\([a-z-]*\)".*/\1/'); do
    scaling_peers=$(echo ",$scaling_peers," | sed "s/,$peer,/,/; s/^,//; s/,\$//")
  done
done

minutes=0
for done_marker in "$work"/*/.done; do minutes=$(( minutes + $(cat "$done_marker") )); done
minutes=$(( minutes / 60 ))
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
memory=$(free -g | awk '/^Mem:/ {print $2}')
preamble="## All benchmarks, $mode run (\`benchmarks/run.sh$([ "$mode" = quick ] && echo ' --quick' || true) $threads\`), $(cat "$work/started")

Machine: $(nproc) cores ($cpu), $memory GiB; Debian $(cat /etc/debian_version); uwsfm at commit
$commit; $(colmap help 2>&1 | grep -m1 -o 'COLMAP [0-9.]*' || echo 'COLMAP not found');
every mapper on $threads threads, one after the other on the same database of each survey; each
peer stopped after $timeout s (uwsfm never), and one stopped at a scaling size not run at larger
ones. The whole run took $minutes minutes$($resume && echo ' (summed over the invocations that finished its steps)' || true).
Figures as measured: shortfalls against the targets are named below the tables by hand."
"$driver" table --rows "$rows" --kernels "$work/kernels/kernels.json" "$work/kernels/simulator.json" --mode "$mode" \
  --preamble "$preamble" --results benchmarks/RESULTS.md
echo "[run.sh] wrote benchmarks/RESULTS.md ($mode block); workspaces in $work" >&2
