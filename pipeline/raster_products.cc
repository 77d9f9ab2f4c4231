#include "pipeline/raster_products.h"

#include <algorithm>
#include <cmath>

#include <gdal_alg.h>
#include <opencv2/imgproc.hpp>

#include "io/geo_frame.h"

namespace uwsfm {
namespace {

std::vector<float> InterpolateDem(const std::vector<Eigen::Vector3d>& utm_points, const RasterGrid& grid,
                                  int fill_cells, int min_patch_points) {
  std::vector<double> x, y, z;
  for (const Eigen::Vector3d& point : utm_points) {
    x.push_back(point.x());
    y.push_back(point.y());
    z.push_back(point.z());
  }
  GDALGridLinearOptions linear{};
  linear.nSizeOfStructure = sizeof(linear);
  linear.dfRadius = 0;  // outside every triangle: no data
  linear.dfNoDataValue = kNoData;
  std::vector<float> dem(static_cast<std::size_t>(grid.cols) * grid.rows, kNoData);
  // North first (row 0 at the top): GDAL's grid steps from its "min" to its "max" y.
  const double south = grid.north - grid.rows * grid.cell, east = grid.west + grid.cols * grid.cell;
  if (GDALGridCreate(GGA_Linear, &linear, static_cast<GUInt32>(x.size()), x.data(), y.data(), z.data(), grid.west,
                     east, grid.north, south, grid.cols, grid.rows, GDT_Float32, dem.data(), nullptr,
                     nullptr) != CE_None) {
    throw std::runtime_error(std::string("GDAL grid interpolation failed: ") + CPLGetLastErrorMsg());
  }
  // Only near the points: a triangle across an unsurveyed gap is no measurement.
  cv::Mat near(grid.rows, grid.cols, CV_8U, cv::Scalar(0));
  std::vector<cv::Point> point_cells;
  for (const Eigen::Vector3d& point : utm_points) {
    if (const std::optional<std::size_t> cell = grid.CellIndex(point.x(), point.y())) {
      point_cells.emplace_back(static_cast<int>(*cell % grid.cols), static_cast<int>(*cell / grid.cols));
      near.at<std::uint8_t>(point_cells.back()) = 255;
    }
  }
  cv::dilate(near, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * fill_cells + 1, 2 * fill_cells + 1}));
  // The patches a few stray points hold on their own are left out.
  cv::Mat patches;
  const int num_patches = cv::connectedComponents(near, patches, 8, CV_32S);
  std::vector<int> points_in(num_patches, 0);
  for (const cv::Point& cell : point_cells) ++points_in[patches.at<int>(cell)];
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      const int patch = patches.at<int>(row, col);
      if (patch == 0 || points_in[patch] < min_patch_points) dem[static_cast<std::size_t>(row) * grid.cols + col] = kNoData;
    }
  }
  return dem;
}

}  // namespace

RasterReport ExportRasters(const Reconstruction& model, const GeodeticOrigin& origin,
                           const std::optional<std::filesystem::path>& image_root, const RasterOptions& options,
                           const std::filesystem::path& directory, int threads) {
  const GeoFrame frame(origin);
  std::vector<Eigen::Vector3d> utm_points;
  utm_points.reserve(model.Points3D().size());
  for (const auto& [point3D_id, point] : model.Points3D()) utm_points.push_back(frame.UtmFromWorld(point.xyz));
  if (utm_points.size() < 3) throw std::runtime_error("geotiff: fewer than 3 points in the model");
  Eigen::Vector3d low = utm_points.front(), high = utm_points.front();
  for (const Eigen::Vector3d& point : utm_points) low = low.cwiseMin(point), high = high.cwiseMax(point);
  const double spacing = std::sqrt((high.x() - low.x()) * (high.y() - low.y()) / utm_points.size());
  RasterReport report;
  report.dem = GridOver(low.x(), high.x(), low.y(), high.y(), options.dem_cell_m > 0 ? options.dem_cell_m : 2 * spacing,
                        options.max_raster_side, frame.UtmEpsg());
  const std::vector<float> dem = InterpolateDem(utm_points, report.dem, options.fill_cells, options.min_patch_points);
  report.dem_cells = std::count_if(dem.begin(), dem.end(), [](float value) { return value != kNoData; });
  std::filesystem::create_directories(directory);
  WriteGeoTiffFloat(directory / "dem.tif", report.dem, dem, kNoData);
  if (!image_root) return report;

  OrthomosaicOptions orthomosaic = options.orthomosaic;
  orthomosaic.cell_m = options.orthomosaic_cell_m;
  orthomosaic.max_raster_side = options.max_raster_side;
  const Orthomosaic rendered = RenderOrthomosaic(model, frame, {report.dem, dem}, *image_root, orthomosaic, threads);
  report.orthomosaic = rendered.grid;
  report.orthomosaic_cells = rendered.cells;
  WriteGeoTiffRgba(directory / "orthomosaic.tif", rendered.grid, rendered.rgba);
  return report;
}

}  // namespace uwsfm
