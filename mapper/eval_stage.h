#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "io/workspace.h"
#include "mapper/evaluation.h"

namespace uwsfm {

struct EvalOptions {
  Workspace workspace;
  // Models to evaluate side by side (any COLMAP model folder); empty: WS/sparse. A model is
  // aligned rigidly where our mapper wrote it metric (a workspace's sparse/ with that
  // workspace's reports/map.json), else by a similarity.
  std::vector<std::filesystem::path> models;
  std::optional<std::filesystem::path> ground_truth;  // default: WS/gt_poses.csv where it exists
};

struct EvalResult {
  std::vector<ModelEvaluation> rows;
  std::string table;  // Markdown
};

// `uwsfm eval`: the paper's Table 1 for each model against the navigation priors of the
// database (and the ground truth where known); writes WS/reports/eval.json.
EvalResult RunEval(const EvalOptions& options);

}  // namespace uwsfm
