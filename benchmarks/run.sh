#!/usr/bin/env bash
# Every benchmark, rerun from scratch, into benchmarks/RESULTS.md (its "full" or "quick" block):
# the kernels (Google Benchmark), then the mappers (uwsfm, uwsfm-inc, uwsfm-global, INC-NAV,
# COLMAP-DEF, COLMAP-PRO)
# on the same database of each rendered preset survey (the paper's Table 1), then the scaling
# series of geometry-only surveys. Installs what is missing (Debian's colmap for the peers,
# benchmark only) and builds Release first.
#
# Usage: benchmarks/run.sh [--quick] [--resume] [threads=all]
#   full:  presets easy, medium, featureless, turbid, nodules at ~300 images (640x480); scaling
#          500 ... 16,000 images; each peer stopped after an hour (and not run at larger sizes),
#          uwsfm never. About half a day on 2 cores.
#   quick: presets easy and nodules at their smallest (36 and 101 images); scaling 100 and 200
#          images (uwsfm's three and COLMAP-DEF only, both sizes within COLMAP-DEF's 3-minute stop on 2
#          cores, so the ratio is measured, not bounded); 3-minute stops. Under 15 minutes on 2
#          cores once built.
#   --resume: go on with an interrupted run of the same commit: the kernels and every mapper that
#          has its row are kept, a survey whose workspace is gone or half-made is simulated and
#          prepared again (same seed and threads, same database), and the mappers without a row
#          run. The full run outlasts a working session and a machine: keep the record (below).
# Environment: UWSFM_BENCHMARK_DIR (workspaces; default /tmp/uwsfm-benchmarks-MODE);
#   UWSFM_BENCHMARK_RECORD (what the table is made of: rows.jsonl, the kernels' JSON, the steps
#   done and their times, the commit and start; default benchmarks/record-MODE, a few hundred kB
#   kept in the repository beside RESULTS.md: committed, a run goes on on another machine);
#   UWSFM_BENCHMARK_RESULTS (the file whose block is rewritten; default benchmarks/RESULTS.md).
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
record=${UWSFM_BENCHMARK_RECORD:-benchmarks/record-$mode}
results=${UWSFM_BENCHMARK_RESULTS:-benchmarks/RESULTS.md}
if ! $resume; then
  rm -rf "$work" "$record/kernels" "$record/steps"
  rm -f "$record/rows.jsonl" "$record/started" "$record/commit"
fi
mkdir -p "$work" "$record/kernels" "$record/steps"
rows=$record/rows.jsonl
touch "$rows"
[ -f "$record/started" ] || date -u '+%Y-%m-%d %H:%M UTC' >"$record/started"
# One commit's figures: a run resumed on another (or in another mode, on other threads) would
# mix two versions in one table.
# The commit is the last that changed the code: the record and RESULTS.md may be committed
# between two invocations without changing what is measured.
code=(. ':(exclude)benchmarks/RESULTS.md' ':(exclude)benchmarks/record-*')
commit=$(git log -1 --format=%h -- "${code[@]}")$(git diff --quiet HEAD -- "${code[@]}" || echo '+local changes')
identity="$commit, $mode run, $threads threads"
[ -f "$record/commit" ] || echo "$identity" >"$record/commit"
if [ "$(cat "$record/commit")" != "$identity" ]; then
  echo "run.sh: $record holds a run of $(cat "$record/commit"), this is $identity: run without --resume" >&2
  exit 1
fi

if [ "$mode" = quick ]; then
  presets=(easy nodules); preset_images=40; sizes=(100 200); timeout=180
  scaling_peers=uwsfm,uwsfm-inc,uwsfm-global,colmap-def
  kernel_args=(--benchmark_min_time=0.05 --benchmark_filter='640|P3p|Bundle.*threads:1|PoseGraph|Spectral')
  simulator_filter=Rendered
else
  presets=(easy medium featureless turbid nodules); preset_images=300; sizes=(500 1000 2000 4000 8000 16000)
  timeout=3600; scaling_peers=uwsfm,uwsfm-inc,uwsfm-global,inc-nav,colmap-def,colmap-pro
  kernel_args=(--benchmark_min_time=1); simulator_filter=.
fi

# A rendered preset survey, prepared as `uwsfm run` prepares one (features of the colour-
# normalized images), into $work/$1. At most 2,048 features per image, about what SIFT finds in
# a 640x480 frame of a textured floor: the normalized frames give 8,192, which makes every
# mapper three to nine times slower and the presets alone most of a day.
prepare_preset() {
  local survey=$work/$1
  "$uwsfm" --threads "$threads" simulate --preset "$1" --images "$preset_images" --out "$survey" >/dev/null
  for stage in priors normalize "extract --use-normalized --max-features 2048" match; do
    # shellcheck disable=SC2086
    "$uwsfm" --threads "$threads" $stage --workspace "$survey" >/dev/null 2>>"$work/$1.log"
  done
}

# A geometry-only survey of ${1#scaling-} images.
prepare_scaling() {
  local survey=$work/$1
  "$uwsfm" simulate --preset medium --images "${1#scaling-}" --geometry-only --out "$survey" >/dev/null
  "$uwsfm" priors --workspace "$survey" >/dev/null
}

# has_row SURVEY PEER: the record holds that mapper's row for that survey.
has_row() { grep "\"survey\":\"$1\"" "$rows" | grep -q "\"peer\":\"$2\""; }

# survey_step NAME KIND PEERS PREPARE: the mappers of PEERS (comma-separated) that have no row
# yet run on survey NAME, prepared first by the function PREPARE where its workspace is not
# complete. steps/NAME.seconds: the preparation's time; steps/NAME.done: every mapper has its row.
survey_step() {
  local name=$1 kind=$2 peers=$3 prepare=$4 missing=() peer start
  if [ -f "$record/steps/$name.done" ]; then echo "[run.sh] $name: done in an earlier invocation" >&2; return; fi
  for peer in ${peers//,/ }; do has_row "$name" "$peer" || missing+=("$peer"); done
  if [ ${#missing[@]} -gt 0 ]; then
    if [ ! -f "$work/$name/.prepared" ]; then
      echo "[run.sh] $name: prepare the survey" >&2
      rm -rf "${work:?}/$name"
      start=$(date +%s)
      "$prepare" "$name"
      echo $(( $(date +%s) - start )) >"$record/steps/$name.seconds"
      touch "$work/$name/.prepared"
    fi
    echo "[run.sh] $name: ${missing[*]}" >&2
    "$driver" run --workspace "$work/$name" --survey "$name" --kind "$kind" --peers "$(IFS=,; echo "${missing[*]}")" \
      --timeout "$timeout" --threads "$threads" --uwsfm "$uwsfm" --rows "$rows"
  fi
  touch "$record/steps/$name.done"
}

if [ -f "$record/steps/kernels.done" ]; then
  echo "[run.sh] kernels: done in an earlier invocation" >&2
else
  echo "[run.sh] kernels" >&2
  start=$(date +%s)
  build/bin/kernels_benchmark "${kernel_args[@]}" --benchmark_out="$record/kernels/kernels.json" \
    --benchmark_out_format=json >/dev/null
  build/bin/sim_benchmark --benchmark_filter="$simulator_filter" \
    --benchmark_out="$record/kernels/simulator.json" --benchmark_out_format=json >/dev/null
  echo $(( $(date +%s) - start )) >"$record/steps/kernels.seconds"
  touch "$record/steps/kernels.done"
fi

for preset in "${presets[@]}"; do
  survey_step "$preset" table uwsfm,uwsfm-inc,uwsfm-global,inc-nav,colmap-def,colmap-pro prepare_preset
done

for images in "${sizes[@]}"; do
  survey_step "scaling-$images" scaling "$scaling_peers" prepare_scaling
  # A peer stopped at this size would be stopped at every larger one: it runs no more.
  for peer in $(grep "\"survey\":\"scaling-$images\"" "$rows" | grep '"timed_out":true' |
                sed 's/.*"peer":"\([a-z-]*\)".*/\1/'); do
    scaling_peers=$(echo ",$scaling_peers," | sed "s/,$peer,/,/; s/^,//; s/,\$//")
  done
done

# The run's work: the kernels, every survey's preparation (its last) and every mapper's run,
# summed over the invocations that made them (the models' evaluation not counted).
seconds=$(cat "$record"/steps/*.seconds | awk '{ s += $1 } END { print s + 0 }')
mapper_seconds=$(grep -o '"seconds":[0-9.]*' "$rows" | cut -d: -f2 | awk '{ s += $1 } END { print s + 0 }')
minutes=$(awk -v a="$seconds" -v b="$mapper_seconds" 'BEGIN { printf "%.0f", (a + b) / 60 }')
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
memory=$(free -g | awk '/^Mem:/ {print $2}')
# sed reads all of colmap's output: grep -m1 would close the pipe and, under pipefail, fail it.
colmap_version=$( (colmap help 2>&1 || true) | sed -n 's/.*\(COLMAP [0-9.]*\).*/\1/p' | sed -n 1p)
preamble="## All benchmarks, $mode run (\`benchmarks/run.sh$([ "$mode" = quick ] && echo ' --quick' || true) $threads\`), $(cat "$record/started")

Machine: $(nproc) cores ($cpu), $memory GiB; Debian $(cat /etc/debian_version); uwsfm at commit
$commit; ${colmap_version:-COLMAP not found};
every mapper on $threads threads, one after the other on the same database of each survey; each
peer stopped after $timeout s (uwsfm never), and one stopped at a scaling size not run at larger
ones. The run's work (kernels, preparing the surveys, the mappers) took $minutes minutes.
Figures as measured: shortfalls against the targets are named below the tables by hand."
"$driver" table --rows "$rows" --kernels "$record/kernels/kernels.json" "$record/kernels/simulator.json" \
  --mode "$mode" --preamble "$preamble" --results "$results"
echo "[run.sh] wrote $results ($mode block); workspaces in $work, record in $record" >&2
