#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "pipeline/run_pipeline.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddRunCommand(CLI::App& app, const GlobalOptions& global) {
  auto workspace = std::make_shared<std::string>();
  auto config_path = std::make_shared<std::string>();
  auto from = std::make_shared<std::string>();
  auto print_config = std::make_shared<bool>(false);
  app.add_option("--workspace", *workspace, "survey workspace (images/, nav.csv, camera.yaml, rig.yaml)");
  app.add_option("--config", *config_path, "JSON file of options by stage (every key optional; see --print-config)");
  app.add_option("--from", *from, "redo this stage and every later one: priors, normalize, extract, match, cluster, map, "
                                  "dense, eval, report or export");
  app.add_flag("--print-config", *print_config, "print the effective config (defaults and --config) and exit");
  return [=, &global] {
    RunOptions options;
    if (!config_path->empty()) options.config = ReadRunConfig(*config_path);
    if (*print_config) {
      std::printf("%s\n", RunConfigToJson(options.config).dump(2).c_str());
      return 0;
    }
    if (workspace->empty()) throw InputError("run: --workspace is required");
    options.workspace.root = *workspace;
    options.threads = global.threads;
    if (!from->empty()) options.from = *from;
    const RunSummary summary = RunPipeline(options, [](const StageOutcome& stage) {
      const char* status = stage.status == StageOutcome::Status::kRan        ? "done"
                           : stage.status == StageOutcome::Status::kSkipped  ? "skipped"
                                                                             : "not applicable";
      std::printf("%-9s %-14s %7.1f s %6.0f MB  %s\n", stage.stage.c_str(), status, stage.seconds,
                  stage.peak_memory_mb, stage.summary.c_str());
      std::fflush(stdout);
    });
    if (summary.NothingToDo()) {
      std::printf("run: nothing to do: every stage finished before with the same options (--from STAGE redoes)\n");
    }
    std::printf("stage log: %s\n", (options.workspace.Reports() / "stage_log.md").c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
