#pragma once

#include <string>

#include "io/workspace.h"
#include "pipeline/run_config.h"

namespace uwsfm {

struct ReportSummary {
  std::size_t plots = 0;
  std::string summary;  // one line
};

// `uwsfm report`: the survey plots (SVG and PNG) and WS/reports/report.html, one self-contained
// page readable offline (the plots inline, no external reference): the map summary, the
// evaluation table (eval.json), the plots and the stage log (run_state.json), where they exist.
ReportSummary RunReport(const Workspace& workspace, const ReportOptions& options);

}  // namespace uwsfm
