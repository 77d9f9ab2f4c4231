#pragma once

#include <filesystem>

#include "io/priors_stage.h"
#include "sim/simulation.h"
#include "tests/test_utils.h"

namespace uwsfm::testing {

// A geometry-only simulated survey with its priors in the database: what the mapper tests map.
inline void SimulateSurveyWithPriors(sim::SimulationOptions options, const std::filesystem::path& root) {
  options.geometry_only = true;
  sim::RunSimulation(options, root);
  PriorsOptions priors;
  priors.workspace.root = root;
  RunPriors(priors);
}

// A 200-image `medium` survey (five lines, one weak; two-view geometries estimated from noisy
// keypoints, a tenth of them more than 5 degrees off; navigation with a 2-degree heading bias),
// simulated once for every test process of the mapper tests (they only read it).
inline const std::filesystem::path& MediumSurvey200() {
  static const std::filesystem::path survey = BuildOnce("hierarchical-mapper-survey", [](const auto& dir) {
    sim::SimulationOptions options = sim::PresetOptions("medium");
    options.approximate_images = 200;
    SimulateSurveyWithPriors(options, dir);
  });
  return survey;
}

}  // namespace uwsfm::testing
