#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/workspace.h"

namespace uwsfm {

struct SurveyPlot {
  std::string name;     // file stem in WS/reports/ (name.svg, name.png)
  std::string caption;  // what it shows, for the report
  std::string svg;      // the figure, for embedding
};

// The paper's top views of a mapped workspace, as SVG and PNG in WS/reports/: the trajectory
// (prior against estimate, coloured by the error against ground truth where known), the view
// graph of pairs sharing 3D points, the clusters in colours with the weak areas boxed before and
// after the revisit, the images left unregistered, a histogram of pose-graph constraints per
// image and the sparse points coloured by height. Plots whose data the workspace lacks (no
// clusters from an incremental run, no histogram) are left out.
std::vector<SurveyPlot> WriteSurveyPlots(const Workspace& workspace, int png_width);

}  // namespace uwsfm
