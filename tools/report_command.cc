#include <cstdio>
#include <memory>

#include "pipeline/report_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddReportCommand(CLI::App& app, const GlobalOptions&) {
  auto options = std::make_shared<ReportOptions>();
  auto workspace = std::make_shared<std::string>();
  app.add_option("--workspace", *workspace, "mapped workspace")->required();
  app.add_option("--png-width", options->png_width, "width of the PNG plots, px")->capture_default_str();
  return [=] {
    const ReportSummary summary = RunReport(Workspace{*workspace}, *options);
    std::printf("report: %s\n", summary.summary.c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
