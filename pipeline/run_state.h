#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "io/workspace.h"

namespace uwsfm {

// What `uwsfm run` finished: one record per stage, written (atomically) the moment the stage
// ends, to WS/reports/run_state.json. A stage without a record did not finish (it never ran,
// failed, or the run was killed) and runs again, resuming its own partial work.
struct StageRecord {
  nlohmann::json config;  // the stage's options it ran with: other options, another run
  std::string finished;   // UTC, ISO 8601
  double seconds = 0;
  double peak_memory_mb = 0;
  std::string summary;    // one line
};

struct RunState {
  std::map<std::string, StageRecord> stages;
};

RunState ReadRunState(const Workspace& workspace);  // empty where none (or unreadable: start over)
void WriteRunState(const Workspace& workspace, const RunState& state);
// WS/reports/stage_log.md: a table of every stage's last run (time, peak memory, summary).
void WriteStageLog(const Workspace& workspace, const RunState& state);

}  // namespace uwsfm
