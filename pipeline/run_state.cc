#include "pipeline/run_state.h"

#include <fstream>
#include <sstream>

#include <spdlog/fmt/fmt.h>

#include "core/logging.h"
#include "io/atomic_file.h"
#include "pipeline/run_config.h"

namespace uwsfm {
namespace {

std::filesystem::path StatePath(const Workspace& workspace) { return workspace.Reports() / "run_state.json"; }

}  // namespace

RunState ReadRunState(const Workspace& workspace) {
  RunState state;
  std::ifstream in(StatePath(workspace));
  if (!in) return state;
  try {
    const nlohmann::json json = nlohmann::json::parse(in);
    for (const auto& [stage, record] : json.at("stages").items()) {
      state.stages[stage] = {record.at("config"), record.at("finished").get<std::string>(),
                             record.at("seconds").get<double>(), record.at("peak_memory_mb").get<double>(),
                             record.at("summary").get<std::string>()};
    }
  } catch (const std::exception& error) {
    // Written atomically, so only a hand-edited file gets here: every stage runs again.
    spdlog::warn("run: {}: unreadable ({}), every stage runs again", StatePath(workspace).string(), error.what());
    state.stages.clear();
  }
  return state;
}

void WriteRunState(const Workspace& workspace, const RunState& state) {
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, record] : state.stages) {
    stages[stage] = {{"config", record.config},
                     {"finished", record.finished},
                     {"seconds", record.seconds},
                     {"peak_memory_mb", record.peak_memory_mb},
                     {"summary", record.summary}};
  }
  std::filesystem::create_directories(workspace.Reports());
  WriteFileAtomically(StatePath(workspace), nlohmann::json{{"stages", stages}}.dump(2) + "\n");
}

void WriteStageLog(const Workspace& workspace, const RunState& state) {
  std::ostringstream log;
  log << "| stage | finished (UTC) | time (s) | peak memory (MB) | summary |\n|---|---|---:|---:|---|\n";
  for (const std::string_view stage : kRunStages) {
    const auto record = state.stages.find(std::string(stage));
    if (record == state.stages.end()) continue;
    log << fmt::format("| {} | {} | {:.1f} | {:.0f} | {} |\n", stage, record->second.finished, record->second.seconds,
                       record->second.peak_memory_mb, record->second.summary);
  }
  WriteFileAtomically(workspace.Reports() / "stage_log.md", log.str());
}

}  // namespace uwsfm
