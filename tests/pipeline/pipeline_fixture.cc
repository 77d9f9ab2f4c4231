#include "tests/pipeline/pipeline_fixture.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <stdexcept>

#include "pipeline/run_pipeline.h"
#include "sim/simulation.h"

namespace uwsfm::testing {
namespace {

// Named after this binary's build time: a rebuilt test never reads an older build's survey.
std::filesystem::path FixtureDir() {
  const auto built = std::filesystem::last_write_time("/proc/self/exe").time_since_epoch().count();
  return std::filesystem::temp_directory_path() / ("uwsfm-pipeline-fixture-" + std::to_string(built));
}

}  // namespace

const Workspace& RunSurvey() {
  static const Workspace workspace = [] {
    const std::filesystem::path dir = FixtureDir();
    const std::filesystem::path lock_path = dir.string() + ".lock";
    const int lock = open(lock_path.c_str(), O_CREAT | O_RDWR, 0644);
    if (lock < 0 || flock(lock, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + lock_path.string());
    const std::filesystem::path done = dir / "fixture-complete";
    if (!std::filesystem::exists(done)) {
      std::filesystem::remove_all(dir);
      sim::SimulationOptions simulation = sim::PresetOptions("easy");
      simulation.width = 320;
      simulation.height = 240;
      simulation.approximate_images = 40;
      sim::RunSimulation(simulation, dir);
      RunOptions run;
      run.workspace.root = dir;
      run.threads = 2;
      RunPipeline(run);
      std::FILE* marker = std::fopen(done.c_str(), "w");
      if (marker) std::fclose(marker);
    }
    flock(lock, LOCK_UN);
    close(lock);
    return Workspace{dir};
  }();
  return workspace;
}

Workspace CopyOfRunSurvey(const std::filesystem::path& directory) {
  std::filesystem::copy(RunSurvey().root, directory,
                        std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  return Workspace{directory};
}

}  // namespace uwsfm::testing
