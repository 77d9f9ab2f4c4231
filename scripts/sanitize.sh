#!/usr/bin/env bash
# The unit tests (and the fuzz corpus replay) under AddressSanitizer + UndefinedBehaviorSanitizer,
# in build-sanitize/. The end-to-end survey tests are left to the main suite: under the
# sanitizers they would take most of CI's time. scripts/test.sh runs this before the suite.
# Environment: UWSFM_SANITIZE_BUILD_DIR (default build-sanitize), UWSFM_JOBS (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${UWSFM_SANITIZE_BUILD_DIR:-build-sanitize}
jobs=${UWSFM_JOBS:-$(nproc)}
unit_tests=(core_test geometry_test io_test pgo_test features_test mapper_test dense_test sim_test pipeline_test fuzz_corpus_test)
# Tests of those executables that run the mappers, the matcher or the whole pipeline on surveys,
# or render many images (calibration boards), or match 400x300 views (PatchMatch's pyramid: the
# thread-count test runs its code on small views).
surveys='OnSurvey|OnSimulatedSurvey|OnSimulatedPreset|OnRealImages|RunPipeline\.|DenseStage\.|Export\.|Report\.|RenderedImages|GiveAModel|GiveAGeoreferenced|GiveOneModel|FromSimulatedBoards|FromSimulatedChArUcoBoards|CoarseToFine'

# GCC 12 at -O1 with ASan reports std::regex's std::function members as maybe uninitialized
# (false positives in libstdc++); the Release build keeps the warning.
cmake -S . -B "$build_dir" -G Ninja -DUWSFM_SANITIZE=ON -DUWSFM_BUILD_BENCHMARKS=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -Wno-maybe-uninitialized" >/dev/null
cmake --build "$build_dir" -j "$jobs" --target "${unit_tests[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
labels=$(IFS='|'; echo "^(${unit_tests[*]})\$")
cd "$build_dir"
ctest --output-on-failure -j "$jobs" --timeout 900 -L "$labels" -E "$surveys"
