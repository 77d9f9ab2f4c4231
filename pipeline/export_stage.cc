#include "pipeline/export_stage.h"

#include <algorithm>

#include <spdlog/fmt/fmt.h>

#include "core/error.h"
#include "core/logging.h"
#include "io/calibration.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "io/ground_truth.h"
#include "io/ply.h"
#include "pipeline/point_colors.h"
#include "pipeline/raster_products.h"
#include "pipeline/trajectory_export.h"
#include "pipeline/undistorted_workspace.h"

namespace uwsfm {
namespace {

const std::vector<std::string> kFormats{"colmap", "ply", "trajectory", "openmvs", "geotiff"};

}  // namespace

ExportSummary RunExport(const Workspace& workspace, const ExportOptions& options, int threads) {
  for (const std::string& format : options.formats) {
    if (std::find(kFormats.begin(), kFormats.end(), format) == kFormats.end()) {
      throw InputError("export format '" + format + "': unknown (colmap, ply, trajectory, openmvs, geotiff)");
    }
  }
  if (!HasModel(workspace.Sparse())) {
    throw InputError(workspace.Sparse().string() + ": no model (run map first)");
  }
  Reconstruction model = ReadModel(workspace.Sparse());
  const std::filesystem::path out = workspace.root / "export";
  std::filesystem::create_directories(out);
  const std::optional<std::filesystem::path> image_root = workspace.ProductImages();
  const auto wants = [&](const char* format) {
    return std::find(options.formats.begin(), options.formats.end(), format) != options.formats.end();
  };
  std::optional<GeodeticOrigin> origin;
  if (std::filesystem::exists(workspace.Database())) origin = Database(workspace.Database().string()).ReadWorldOrigin();

  ExportSummary summary;
  std::vector<std::string> notes;
  if (wants("colmap")) {
    if (options.colmap_binary) WriteModelBinary(out / "colmap", model);
    else WriteModelText(out / "colmap", model);
    summary.written.push_back("export/colmap");
    for (const auto& [id, camera] : model.Cameras()) {
      if (!camera.housing.IsRefractive()) continue;
      notes.push_back("COLMAP 3.8 has no refractive models: its cameras are the ones inside the ports, "
                      "whose housings are in export/colmap/port_housings.txt");
      break;
    }
  }
  if (wants("ply")) {
    if (image_root) ColorPointsFromImages(*image_root, threads, &model);
    else ColorPointsByHeight(&model);
    WritePly(out / "points.ply", model);
    summary.written.push_back("export/points.ply");
  }
  if (wants("trajectory")) {
    const std::filesystem::path interpolated_csv = workspace.Sparse() / "interpolated.csv";
    const std::map<std::string, Rigid3d> interpolated = std::filesystem::exists(interpolated_csv)
                                                            ? ReadGroundTruthPoses(interpolated_csv.string())
                                                            : std::map<std::string, Rigid3d>{};
    const Rigid3d body_from_camera =
        std::filesystem::exists(workspace.RigYaml()) ? ReadRigYaml(workspace.RigYaml().string()) : Rigid3d();
    ExportTrajectory(model, interpolated, body_from_camera, origin, out);
    summary.written.push_back("export/trajectory.csv");
    if (origin) summary.written.push_back("export/trajectory.geojson");
    else notes.push_back("no geodetic origin: trajectory in local x,y,z, no GeoJSON");
  }
  if (wants("openmvs")) {
    if (image_root) {
      const std::size_t images = ExportUndistortedWorkspace(model, *image_root, options.fisheye_balance, out / "openmvs", threads);
      summary.written.push_back("export/openmvs");
      notes.push_back(fmt::format("{} undistorted images", images));
      if (std::any_of(model.Cameras().begin(), model.Cameras().end(),
                      [](const auto& entry) { return entry.second.housing.IsRefractive(); })) {
        notes.push_back("behind a port: undistorted as a central camera in water, exact at the points' median distance");
      }
    } else {
      notes.push_back("no images: no undistorted workspace");
    }
  }
  if (wants("geotiff")) {
    if (origin) {
      RasterOptions raster;
      raster.dem_cell_m = options.dem_cell_m;
      raster.orthomosaic_cell_m = options.orthomosaic_cell_m;
      raster.max_raster_side = options.max_raster_side;
      const RasterReport report = ExportRasters(model, *origin, image_root, raster, out, threads);
      summary.written.push_back("export/dem.tif");
      notes.push_back(fmt::format("DEM {}x{} cells of {:.3f} m (EPSG:{})", report.dem.cols, report.dem.rows,
                                  report.dem.cell, report.dem.epsg));
      if (image_root) {
        summary.written.push_back("export/orthomosaic.tif");
        notes.push_back(fmt::format("orthomosaic {}x{} cells of {:.4f} m", report.orthomosaic.cols,
                                    report.orthomosaic.rows, report.orthomosaic.cell));
      } else {
        notes.push_back("no images: no orthomosaic");
      }
    } else {
      notes.push_back("no geodetic origin (navigation in x,y,z): no GeoTIFF");
    }
  }
  summary.summary = fmt::format("{}", fmt::join(summary.written, ", "));
  if (!notes.empty()) summary.summary += fmt::format(" ({})", fmt::join(notes, "; "));
  return summary;
}

}  // namespace uwsfm
