#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace uwsfm::tools {

// Options every sub-command shares.
struct GlobalOptions {
  std::string log_level = "info";
  int threads = 0;  // 0: all hardware threads
};

// A sub-command registers its options on `app` and returns the function that runs it (after
// parsing), which returns the process exit code.
using CommandRunner = std::function<int()>;

CommandRunner AddPriorsCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddSimulateCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddNormalizeCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddExtractCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddMatchCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddClusterCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddMapCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddLocalSfmCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddDenseCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddEvalCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddReportCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddExportCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddRunCommand(CLI::App& app, const GlobalOptions& global);
CommandRunner AddCalibrateCommand(CLI::App& app, const GlobalOptions& global);

}  // namespace uwsfm::tools
