// Simulator speed: rendered images per second at 640x480 (target: at least 10 on this 2-core
// machine, all threads) and the time to write a 10,000-image geometry-only survey (target:
// under a minute). Run: build/bin/sim_benchmark --benchmark_min_time=1

#include <benchmark/benchmark.h>

#include <filesystem>
#include <thread>

#include "sim/simulation.h"

namespace {

using uwsfm::sim::PresetOptions;
using uwsfm::sim::RunSimulation;

std::filesystem::path ScratchFolder(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("uwsfm_bench_" + name);
}

void BM_RenderedSurvey640x480(benchmark::State& state) {
  auto options = PresetOptions("easy");
  options.approximate_images = 60;
  options.threads = static_cast<int>(state.range(0));
  const auto folder = ScratchFolder("rendered");
  std::size_t images = 0;
  for (auto _ : state) images += RunSimulation(options, folder).num_images;
  state.counters["images_per_s"] = benchmark::Counter(static_cast<double>(images), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(folder);
}
BENCHMARK(BM_RenderedSurvey640x480)->Arg(1)->Arg(0)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

void BM_GeometryOnlySurvey(benchmark::State& state) {
  auto options = PresetOptions("easy");
  options.geometry_only = true;
  options.approximate_images = static_cast<int>(state.range(0));
  const auto folder = ScratchFolder("geometry");
  std::size_t images = 0;
  for (auto _ : state) images += RunSimulation(options, folder).num_images;
  state.counters["images_per_s"] = benchmark::Counter(static_cast<double>(images), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(folder);
}
BENCHMARK(BM_GeometryOnlySurvey)->Arg(1000)->Arg(10000)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
