#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/workspace.h"
#include "pipeline/run_config.h"

namespace uwsfm {

struct RunOptions {
  Workspace workspace;
  RunConfig config;
  std::optional<std::string> from;  // redo this stage and every later one
  int threads = 0;
};

struct StageOutcome {
  std::string stage;
  enum class Status { kRan, kSkipped, kNotApplicable } status = Status::kRan;
  double seconds = 0, peak_memory_mb = 0;
  std::string summary;  // one line: what the stage did, or why it did not run
};

struct RunSummary {
  std::vector<StageOutcome> stages;
  bool NothingToDo() const;  // every stage finished before, with the same options
};

// `uwsfm run`: priors, normalize, extract, match, cluster, map, dense, eval, report and export on
// one workspace.
// A stage runs unless it finished before with the same options (WS/reports/run_state.json) and
// no stage before it ran again; a stage that did not finish resumes its own partial work (the
// images normalized, the features and pairs stored); a stage that finished with other options,
// or after an earlier stage ran again, or from `from` on, redoes all its work. Images-only
// stages do not apply to a workspace without images/ (a geometry-only survey: the database
// holds the features and matches), nor priors to one without nav.csv. The stage log (time and
// peak memory per stage) goes to WS/reports/stage_log.md. A failing stage throws and leaves the
// records of the stages before it.
RunSummary RunPipeline(const RunOptions& options, const std::function<void(const StageOutcome&)>& on_stage = {});

}  // namespace uwsfm
