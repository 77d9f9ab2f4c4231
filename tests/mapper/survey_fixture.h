#pragma once

#include <filesystem>

#include "io/priors_stage.h"
#include "sim/simulation.h"

namespace uwsfm::testing {

// A geometry-only simulated survey with its priors in the database: what the mapper tests map.
inline void SimulateSurveyWithPriors(sim::SimulationOptions options, const std::filesystem::path& root) {
  options.geometry_only = true;
  sim::RunSimulation(options, root);
  PriorsOptions priors;
  priors.workspace.root = root;
  RunPriors(priors);
}

}  // namespace uwsfm::testing
