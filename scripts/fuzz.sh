#!/usr/bin/env bash
# Fuzzes the readers of user files with libFuzzer (clang, AddressSanitizer, UBSan) in build-fuzz/:
# nav.csv, camera.yaml, rig.yaml, the COLMAP text and binary models and the database.
# Usage: scripts/fuzz.sh [seconds per target=600] [target...]   (targets: fuzz/fuzz_targets.cc)
# Each target starts from its seeds in tests/fuzz_corpus/<target>/ and grows its own corpus in
# build-fuzz/corpus/<target>/; a crashing input lands in build-fuzz/crashes/<target>/ and the
# script fails. Add it to tests/fuzz_corpus/<target>/ once fixed: fuzz_corpus_test replays it.
# Environment: UWSFM_JOBS (targets fuzzed at once, default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(nav_csv camera_yaml rig_yaml colmap_text_model colmap_binary_model database)
jobs=${UWSFM_JOBS:-$(nproc)}
build_dir=build-fuzz

scripts/packages.sh clang libclang-rt-14-dev
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DUWSFM_FUZZ=ON -DUWSFM_BUILD_TESTS=OFF \
  -DUWSFM_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build_dir" -j "$jobs" --target "${targets[@]/#/fuzz_}"

fuzz_one() {
  local target=$1 corpus="$build_dir/corpus/$1" crashes="$build_dir/crashes/$1/"
  mkdir -p "$corpus" "$crashes"
  cp -n tests/fuzz_corpus/"$target"/* "$corpus"/
  local status=0
  "$build_dir/bin/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix="$crashes" -print_final_stats=1 "$corpus" >"$build_dir/fuzz_$target.log" 2>&1 || status=$?
  echo "fuzz: $target: $(grep -E '^stat::number_of_executed_units' "$build_dir/fuzz_$target.log" | awk '{print $2}') inputs in ${seconds} s," \
    "corpus $(find "$corpus" -type f | wc -l) files, exit $status (log: $build_dir/fuzz_$target.log)" >&2
  return $status
}

failed=0
running=0
for target in "${targets[@]}"; do
  fuzz_one "$target" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
done
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
[ "$failed" -eq 0 ] || { echo "fuzz: a target failed; its crash inputs are in $build_dir/crashes/" >&2; exit 1; }
