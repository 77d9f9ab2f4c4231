#include "dense/dense_evaluation.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/error.h"
#include "core/median.h"
#include "dense/orthomosaic.h"
#include "geometry/alignment.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/geo_frame.h"
#include "io/geotiff.h"
#include "io/ground_truth.h"
#include "io/ply.h"

namespace uwsfm {
namespace {

constexpr double kCoveredWithin = 0.01;  // m: a cell counts as covered by a point this close

DemRaster ReadDem(const std::filesystem::path& path) {
  FloatRaster raster = ReadGeoTiffFloat(path);
  for (float& value : raster.values) {
    if (value == raster.nodata || !std::isfinite(value)) value = kNoData;
  }
  return {raster.grid, std::move(raster.values)};
}

// The heights of a DEM in the survey's UTM zone against the truth's terrain.
DemHeightError DemError(const DemRaster& dem, const GeoFrame& frame, const Rigid3d& truth_from_model,
                        const DemRaster& truth) {
  std::vector<double> errors;
  for (int row = 0; row < dem.grid.rows; ++row) {
    for (int col = 0; col < dem.grid.cols; ++col) {
      const float height = dem.heights[static_cast<std::size_t>(row) * dem.grid.cols + col];
      if (height == kNoData) continue;
      const Eigen::Vector2d centre = dem.grid.CellCentre(col, row);
      const Eigen::Vector3d utm(centre.x(), centre.y(), height);
      const Eigen::Vector3d point = truth_from_model * frame.WorldFromUtm(utm);
      if (const std::optional<double> true_height = truth.HeightAt(point.x(), point.y())) {
        errors.push_back(std::abs(point.z() - *true_height));
      }
    }
  }
  return {errors.size(), Percentile(errors, 0.5), Percentile(errors, 0.9)};
}

// A boulder's top in a DEM: the median of its cells' height minus the true terrain's, over the
// cells within a third of the radius of the boulder's top (truth frame, as gt_boulders.csv gives
// it); NaN where fewer than half of them have a height (the DEM lost the top).
double BoulderTopError(const DemRaster& dem, const GeoFrame& frame, const Rigid3d& truth_from_model,
                       const DemRaster& truth, const Eigen::Vector3d& top, double radius) {
  const double reach = radius / 3;
  const Eigen::Vector3d centre_utm = frame.UtmFromWorld(truth_from_model.Inverse() * top);
  const RasterGrid& grid = dem.grid;
  std::vector<double> errors;
  std::size_t cells = 0;
  const RasterGrid::CellBox box = grid.CellsAround(centre_utm.x(), centre_utm.y(), reach);
  for (int row = box.row0; row <= box.row1; ++row) {
    for (int col = box.col0; col <= box.col1; ++col) {
      const Eigen::Vector2d cell_centre = grid.CellCentre(col, row);
      if ((cell_centre - centre_utm.head<2>()).norm() > reach) continue;
      ++cells;
      const float height = dem.heights[static_cast<std::size_t>(row) * grid.cols + col];
      if (height == kNoData) continue;
      const Eigen::Vector3d point = truth_from_model * frame.WorldFromUtm(Eigen::Vector3d(cell_centre.x(), cell_centre.y(), height));
      if (const std::optional<double> true_height = truth.HeightAt(point.x(), point.y())) {
        errors.push_back(point.z() - *true_height);
      }
    }
  }
  return cells > 0 && 2 * errors.size() >= cells ? Percentile(errors, 0.5) : std::nan("");
}

// The cells of `truth`'s extent, `cell` m wide, that two or more registered images see (their
// centres on the true surface projected into the images at their true poses).
std::vector<std::uint8_t> SeenTwice(const Reconstruction& model, const std::map<std::string, Rigid3d>& poses,
                                    const DemRaster& truth, const RasterGrid& cells) {
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(cells.cols) * cells.rows, 0);
  for (const image_t image_id : model.RegisteredImageIds()) {
    const Image& image = model.GetImage(image_id);
    const auto pose = poses.find(image.name);
    if (pose == poses.end()) continue;
    const Camera& camera = model.GetCamera(image.camera_id);
    const Eigen::Vector3d centre = pose->second.InverseTranslation();
    const std::optional<double> below = truth.HeightAt(centre.x(), centre.y());
    if (!below) continue;
    // The footprint lies within the image corners' rays' reach on the seafloor (70 deg at most).
    double reach = 0;
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(camera.width, 0),
                                         Eigen::Vector2d(0, camera.height), Eigen::Vector2d(camera.width, camera.height)}) {
      const std::optional<Ray3d> ray = camera.RayFromImg(corner);
      const double tangent = ray && ray->direction.z() > 0 ? ray->direction.head<2>().norm() / ray->direction.z() : 2.75;
      reach = std::max(reach, std::min(tangent, 2.75));
    }
    reach = 1.2 * reach * (centre.z() - *below) + 0.5;  // relief and tilt
    const RasterGrid::CellBox box = cells.CellsAround(centre.x(), centre.y(), reach);
    for (int row = box.row0; row <= box.row1; ++row) {
      for (int col = box.col0; col <= box.col1; ++col) {
        const Eigen::Vector2d xy = cells.CellCentre(col, row);
        const std::optional<double> z = truth.HeightAt(xy.x(), xy.y());
        if (!z) continue;
        const std::optional<Eigen::Vector2d> pixel = camera.ImgFromPoint(pose->second * Eigen::Vector3d(xy.x(), xy.y(), *z));
        if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() >= camera.width || pixel->y() >= camera.height) continue;
        std::uint8_t& count = seen[static_cast<std::size_t>(row) * cells.cols + col];
        count = static_cast<std::uint8_t>(std::min(count + 1, 2));
      }
    }
  }
  return seen;
}

}  // namespace

std::optional<DenseEvaluation> EvaluateDense(const Workspace& workspace) {
  const std::filesystem::path cloud = workspace.Dense() / "points.ply";
  if (!std::filesystem::exists(workspace.GroundTruthTerrain()) || !std::filesystem::exists(cloud) ||
      !std::filesystem::exists(workspace.GroundTruth()) || !HasModel(workspace.Sparse())) {
    return std::nullopt;
  }
  const Reconstruction model = ReadModel(workspace.Sparse());
  const std::map<std::string, Rigid3d> poses = ReadGroundTruthPoses(workspace.GroundTruth().string());
  std::vector<Eigen::Vector3d> model_centres, true_centres;
  for (const image_t image_id : model.RegisteredImageIds()) {
    const Image& image = model.GetImage(image_id);
    if (const auto pose = poses.find(image.name); pose != poses.end()) {
      model_centres.push_back(image.CentreInWorld());
      true_centres.push_back(pose->second.InverseTranslation());
    }
  }
  const std::optional<Rigid3d> truth_from_model = EstimateRigid3d(model_centres, true_centres);
  const std::optional<Sim3d> truth_from_shape = EstimateSim3d(model_centres, true_centres);
  if (!truth_from_model || !truth_from_shape) return std::nullopt;
  const DemRaster truth = ReadDem(workspace.GroundTruthTerrain());

  DenseEvaluation evaluation;
  std::optional<DemRaster> dense_dem;
  if (std::filesystem::exists(workspace.Dense() / "dem.tif")) dense_dem = ReadDem(workspace.Dense() / "dem.tif");
  evaluation.completeness_cell_m = dense_dem ? 0.5 * dense_dem->grid.cell : 0.02;
  const RasterGrid& extent = truth.grid;
  const RasterGrid cells = GridOver(extent.west, extent.west + extent.cols * extent.cell,
                                    extent.north - extent.rows * extent.cell, extent.north,
                                    evaluation.completeness_cell_m, 20000, 0);
  const std::vector<std::uint8_t> seen = SeenTwice(model, poses, truth, cells);
  std::vector<std::uint8_t> covered(seen.size(), 0);
  std::vector<double> distances, shape_distances;
  const auto distance_to_truth = [&](const Eigen::Vector3d& point) -> std::optional<double> {
    const std::optional<double> height = truth.HeightAt(point.x(), point.y());
    if (!height) return std::nullopt;
    return std::abs(point.z() - *height) * truth.NormalAt(point.x(), point.y()).z();
  };
  ForEachPlyVertex(cloud, [&](const Eigen::Vector3f& xyz) {
    const std::optional<double> distance = distance_to_truth(*truth_from_model * xyz.cast<double>());
    if (distance) distances.push_back(*distance);
    // Coverage after the similarity: the sparse model's scale error (0.3% puts a floor 3 m
    // below the cameras 9 mm off) is not the cloud's gap.
    const Eigen::Vector3d point = *truth_from_shape * xyz.cast<double>();
    const std::optional<double> shape_distance = distance_to_truth(point);
    if (!shape_distance) return;
    shape_distances.push_back(*shape_distance);
    const std::optional<std::size_t> cell = cells.CellIndex(point.x(), point.y());
    if (*shape_distance <= kCoveredWithin && cell) covered[*cell] = 1;
  });
  evaluation.points = distances.size();
  evaluation.median_distance_m = Percentile(distances, 0.5);
  evaluation.p90_distance_m = Percentile(distances, 0.9);
  evaluation.shape_median_distance_m = Percentile(shape_distances, 0.5);
  std::size_t seen_twice = 0, covered_cells = 0;
  for (std::size_t cell = 0; cell < seen.size(); ++cell) {
    if (seen[cell] < 2) continue;
    ++seen_twice;
    covered_cells += covered[cell];
  }
  evaluation.completeness = seen_twice > 0 ? static_cast<double>(covered_cells) / seen_twice : 0;

  std::optional<GeoFrame> frame;
  if (const std::optional<GeodeticOrigin> origin = ReadWorkspaceOrigin(workspace)) frame.emplace(*origin);
  if (frame && dense_dem) evaluation.dense_dem = DemError(*dense_dem, *frame, *truth_from_model, truth);
  if (frame && std::filesystem::exists(workspace.root / "export" / "dem.tif")) {
    evaluation.sparse_dem = DemError(ReadDem(workspace.root / "export" / "dem.tif"), *frame, *truth_from_model, truth);
  }

  // The boulders whose top two images see: the dense DEM's heights on the top against the true
  // terrain's there.
  if (frame && dense_dem && std::filesystem::exists(workspace.GroundTruthBoulders())) {
    std::ifstream in(workspace.GroundTruthBoulders());
    std::string line;
    std::getline(in, line);  // header
    std::vector<double> errors;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      double x, y, radius, height, top_z;
      char comma;
      if (!(fields >> x >> comma >> y >> comma >> radius >> comma >> height >> comma >> top_z)) {
        throw InputError(workspace.GroundTruthBoulders().string() + ": malformed line '" + line + "'");
      }
      const std::optional<std::size_t> cell = cells.CellIndex(x, y);
      if (!cell || seen[*cell] < 2) continue;
      const double error = BoulderTopError(*dense_dem, *frame, *truth_from_model, truth, Eigen::Vector3d(x, y, top_z), radius);
      evaluation.boulder_tops.push_back({x, y, radius, error});
      errors.push_back(std::isfinite(error) ? std::abs(error) : 1.0);  // a missing top: 1 m off
      evaluation.boulders_within_2cm += errors.back() <= 0.02;
    }
    evaluation.boulders = errors.size();
    evaluation.boulder_median_error_m = Percentile(errors, 0.5);
  }
  return evaluation;
}

nlohmann::json DenseEvaluationToJson(const DenseEvaluation& evaluation) {
  nlohmann::json json{{"points", evaluation.points},
                      {"median_distance_m", evaluation.median_distance_m},
                      {"p90_distance_m", evaluation.p90_distance_m},
                      {"shape_median_distance_m", evaluation.shape_median_distance_m},
                      {"completeness", evaluation.completeness},
                      {"completeness_cell_m", evaluation.completeness_cell_m},
                      {"boulders", evaluation.boulders},
                      {"boulders_within_2cm", evaluation.boulders_within_2cm},
                      {"boulder_median_error_m", evaluation.boulder_median_error_m}};
  json["boulder_tops"] = nlohmann::json::array();
  for (const DenseEvaluation::BoulderTop& boulder : evaluation.boulder_tops) {
    json["boulder_tops"].push_back(
        {{"x", boulder.x}, {"y", boulder.y}, {"radius_m", boulder.radius}, {"error_m", boulder.error_m}});
  }
  for (const auto& [key, dem] : {std::pair{"dense_dem", evaluation.dense_dem}, std::pair{"sparse_dem", evaluation.sparse_dem}}) {
    if (dem) json[key] = {{"cells", dem->cells}, {"median_error_m", dem->median_m}, {"p90_error_m", dem->p90_m}};
  }
  return json;
}

std::optional<DenseEvaluation> RunDenseEval(const Workspace& workspace) {
  const std::optional<DenseEvaluation> evaluation = EvaluateDense(workspace);
  if (!evaluation) return std::nullopt;
  std::filesystem::create_directories(workspace.Reports());
  WriteFileAtomically(workspace.Reports() / "dense_eval.json", DenseEvaluationToJson(*evaluation).dump(2) + "\n");
  return evaluation;
}

std::string DenseEvaluationLine(const DenseEvaluation& evaluation) {
  std::string line = fmt::format(
      "dense: cloud {:.1f} mm median (p90 {:.1f} mm, shape {:.1f} mm) from the true surface, {:.0f}% complete",
      1000 * evaluation.median_distance_m, 1000 * evaluation.p90_distance_m, 1000 * evaluation.shape_median_distance_m,
      100 * evaluation.completeness);
  if (evaluation.dense_dem) {
    line += fmt::format("; DEM {:.1f} mm median", 1000 * evaluation.dense_dem->median_m);
    if (evaluation.sparse_dem) line += fmt::format(" (sparse DEM {:.1f} mm)", 1000 * evaluation.sparse_dem->median_m);
  }
  if (evaluation.boulders > 0) {
    line += fmt::format("; boulders {} of {} within 2 cm", evaluation.boulders_within_2cm, evaluation.boulders);
  }
  return line;
}

}  // namespace uwsfm
