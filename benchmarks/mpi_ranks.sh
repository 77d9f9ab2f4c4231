#!/usr/bin/env bash
# The hierarchical mapper on 1, 2 and 4 MPI ranks (`mpirun -n K uwsfm map --mpi`) against the
# threaded run, on one geometry-only survey, one after the other. On one machine the ranks are
# simulated nodes: read the figures as the overhead of the distribution, not as a speed-up.
# Usage: benchmarks/mpi_ranks.sh [images=500] [ranks="1 2 4"]
# Environment: UWSFM_BIN (the binary), UWSFM_BENCHMARK_DIR (workspaces).
set -euo pipefail
cd "$(dirname "$0")/.."
images=${1:-500}; ranks=${2:-1 2 4}
uwsfm=${UWSFM_BIN:-"$(pwd)/build/bin/uwsfm"}
work=${UWSFM_BENCHMARK_DIR:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # mpirun as root (CI)
echo "workspace: $work"
"$uwsfm" simulate --preset medium --images "$images" --geometry-only --out "$work/survey" | tail -1
"$uwsfm" priors --workspace "$work/survey" >/dev/null
fresh() { rm -rf "$work/$1"; cp -r "$work/survey" "$work/$1"; }
seconds() { echo "$(date +%s.%N) - $1" | bc; }

fresh threads
start=$(date +%s.%N)
"$uwsfm" --threads 1 map --workspace "$work/threads" 2>"$work/threads.log" | head -1
echo "| threads (1) | $(seconds "$start") s |"
for k in $ranks; do
  fresh "ranks-$k"
  start=$(date +%s.%N)
  mpirun --oversubscribe --bind-to none -n "$k" "$uwsfm" --threads 1 map --workspace "$work/ranks-$k" --mpi \
    2>"$work/ranks-$k.log" | head -1
  echo "| $k ranks ($((k > 1 ? k - 1 : 0)) workers) | $(seconds "$start") s |"
done
