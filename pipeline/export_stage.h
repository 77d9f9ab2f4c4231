#pragma once

#include <string>

#include "io/workspace.h"
#include "pipeline/run_config.h"

namespace uwsfm {

struct ExportSummary {
  std::vector<std::string> written;  // paths relative to the workspace
  std::string summary;               // one line
};

// `uwsfm export`: the model of WS/sparse/ as the products of options.formats, in WS/export/:
// colmap/ (the COLMAP model, text or binary), points.ply (the sparse points coloured from the
// images, or by height without images), trajectory.csv and trajectory.geojson (the vehicle's
// track from the model, lat/lon/depth and yaw/pitch/roll, images posed only by the pose graph
// flagged), openmvs/ (an undistorted PINHOLE workspace in COLMAP's image_undistorter layout),
// dem.tif and orthomosaic.tif (GeoTIFF, WGS 84 / UTM). Images are the normalized ones where
// WS/normalized/ exists. Throws InputError for an unknown format or a missing model.
ExportSummary RunExport(const Workspace& workspace, const ExportOptions& options, int threads);

}  // namespace uwsfm
