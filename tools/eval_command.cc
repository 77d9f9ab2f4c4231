#include <cstdio>
#include <memory>

#include "dense/dense_evaluation.h"
#include "mapper/eval_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddEvalCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<EvalOptions>();
  auto workspace = std::make_shared<std::string>();
  auto models = std::make_shared<std::vector<std::string>>();
  auto truth = std::make_shared<std::string>();
  app.add_option("--workspace", *workspace, "survey workspace (its database holds the navigation priors)")->required();
  app.add_option("--model", *models, "COLMAP model folder to evaluate (repeatable; default WS/sparse)");
  app.add_option("--gt", *truth, "ground-truth poses (gt_poses.csv; default WS/gt_poses.csv where it exists)");
  return [options, workspace, models, truth, &global] {
    (void)global;
    options->workspace.root = *workspace;
    for (const std::string& model : *models) options->models.emplace_back(model);
    if (!truth->empty()) options->ground_truth = *truth;
    const EvalResult result = RunEval(*options);
    std::printf("%s", result.table.c_str());
    std::printf("wrote %s\n", (options->workspace.Reports() / "eval.json").c_str());
    if (const std::optional<DenseEvaluation> dense = RunDenseEval(options->workspace)) {
      std::printf("%s\nwrote %s\n", DenseEvaluationLine(*dense).c_str(),
                  (options->workspace.Reports() / "dense_eval.json").c_str());
    }
    return 0;
  };
}

}  // namespace uwsfm::tools
