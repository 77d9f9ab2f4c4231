#include "tests/pipeline/pipeline_fixture.h"

#include "pipeline/run_pipeline.h"
#include "sim/simulation.h"
#include "tests/test_utils.h"

namespace uwsfm::testing {

const Workspace& RunSurvey() {
  static const Workspace workspace{BuildOnce("pipeline-fixture", [](const std::filesystem::path& dir) {
    sim::SimulationOptions simulation = sim::PresetOptions("easy");
    simulation.width = 320;
    simulation.height = 240;
    simulation.approximate_images = 40;
    sim::RunSimulation(simulation, dir);
    RunOptions run;
    run.workspace.root = dir;
    run.threads = 2;
    RunPipeline(run);
  })};
  return workspace;
}

Workspace CopyOfRunSurvey(const std::filesystem::path& directory) {
  std::filesystem::copy(RunSurvey().root, directory,
                        std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  return Workspace{directory};
}

}  // namespace uwsfm::testing
