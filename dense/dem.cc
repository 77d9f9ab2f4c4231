#include "dense/dem.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

#include <opencv2/imgcodecs.hpp>

#include "geometry/plane.h"
#include "io/atomic_file.h"

namespace uwsfm {

RasterGrid GridOver(double west, double east, double south, double north, double cell, int max_side, int epsg) {
  cell = std::max({cell, (east - west) / max_side, (north - south) / max_side, 1e-4});
  RasterGrid grid;
  grid.cell = cell;
  grid.west = std::floor(west / cell) * cell;
  grid.north = std::ceil(north / cell) * cell;
  grid.cols = std::max(1, static_cast<int>(std::ceil((east - grid.west) / cell)));
  grid.rows = std::max(1, static_cast<int>(std::ceil((grid.north - south) / cell)));
  grid.epsg = epsg;
  return grid;
}

std::optional<double> DemRaster::HeightAt(double easting, double northing) const {
  const double x = (easting - grid.west) / grid.cell - 0.5, y = (grid.north - northing) / grid.cell - 0.5;
  const int col = static_cast<int>(std::floor(x)), row = static_cast<int>(std::floor(y));
  double sum = 0, weights = 0;
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const int c = std::clamp(col + dx, 0, grid.cols - 1), r = std::clamp(row + dy, 0, grid.rows - 1);
      const float value = heights[static_cast<std::size_t>(r) * grid.cols + c];
      if (value == kNoData) continue;
      const double weight = (dx ? x - col : 1 - (x - col)) * (dy ? y - row : 1 - (y - row));
      sum += weight * value;
      weights += weight;
    }
  }
  if (weights < 1e-6) return std::nullopt;
  return sum / weights;
}

Eigen::Vector3d DemRaster::NormalAt(double easting, double northing) const {
  const double h = 0.5 * grid.cell;
  const auto east = HeightAt(easting + h, northing), west = HeightAt(easting - h, northing);
  const auto north = HeightAt(easting, northing + h), south = HeightAt(easting, northing - h);
  if (!east || !west || !north || !south) return Eigen::Vector3d::UnitZ();
  return Eigen::Vector3d(-(*east - *west) / (2 * h), -(*north - *south) / (2 * h), 1).normalized();
}

std::size_t DemRaster::Cells() const {
  return static_cast<std::size_t>(std::count_if(heights.begin(), heights.end(), [](float h) { return h != kNoData; }));
}

DemAccumulator::DemAccumulator(const RasterGrid& grid)
    : grid_(grid), sums_(static_cast<std::size_t>(grid.cols) * grid.rows, 0.0), counts_(sums_.size(), 0) {}

void DemAccumulator::Add(const Eigen::Vector3d& point) {
  const std::optional<std::size_t> cell = grid_.CellIndex(point.x(), point.y());
  if (!cell) return;
  sums_[*cell] += point.z();
  ++counts_[*cell];
}

DemRaster DemAccumulator::Dem(int min_points) const {
  DemRaster dem{grid_, std::vector<float>(sums_.size(), kNoData)};
  for (std::size_t cell = 0; cell < sums_.size(); ++cell) {
    if (counts_[cell] >= min_points) dem.heights[cell] = static_cast<float>(sums_[cell] / counts_[cell]);
  }
  return dem;
}

DemFrame UtmDemFrame(const GeoFrame& frame) {
  return {[frame](const Eigen::Vector3d& world) { return frame.UtmFromWorld(world); }, frame.UtmEpsg()};
}

std::optional<DemFrame> SeafloorDemFrame(const Reconstruction& model) {
  std::vector<Eigen::Vector3d> points;
  for (const auto& [id, point] : model.Points3D()) points.push_back(point.xyz);
  if (points.size() < 3) return std::nullopt;
  Eigen::Vector3d low = points.front(), high = points.front();
  for (const Eigen::Vector3d& point : points) low = low.cwiseMin(point), high = high.cwiseMax(point);
  const std::optional<RobustPlane> plane = FitPlaneRobustly(points, 0.02 * (high - low).norm());
  if (!plane) return std::nullopt;
  Eigen::Vector3d up = plane->plane.normal();
  Eigen::Vector3d cameras = Eigen::Vector3d::Zero();
  const std::vector<image_t> image_ids = model.RegisteredImageIds();
  for (const image_t image_id : image_ids) cameras += model.GetImage(image_id).CentreInWorld() / image_ids.size();
  if (plane->plane.signedDistance(cameras) < 0) up = -up;
  Eigen::Vector3d x_axis = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(up) * up;
  if (x_axis.norm() < 0.1) x_axis = Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(up) * up;
  x_axis.normalize();
  Eigen::Matrix3d dem_from_world;
  dem_from_world << x_axis.transpose(), up.cross(x_axis).transpose(), up.transpose();
  const Eigen::Vector3d origin = plane->plane.projection(Eigen::Vector3d::Zero());
  return DemFrame{[dem_from_world, origin](const Eigen::Vector3d& world) { return Eigen::Vector3d(dem_from_world * (world - origin)); },
                  0};
}

void WriteShadedRelief(const std::filesystem::path& path, const DemRaster& dem) {
  const RasterGrid& grid = dem.grid;
  cv::Mat shaded(grid.rows, grid.cols, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  const Eigen::Vector3d sun = Eigen::Vector3d(-1, 1, std::sqrt(2.0)).normalized();  // north-west, 45 deg up
  const auto height = [&](int row, int col) {
    return dem.heights[static_cast<std::size_t>(std::clamp(row, 0, grid.rows - 1)) * grid.cols +
                       std::clamp(col, 0, grid.cols - 1)];
  };
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      const float centre = height(row, col);
      if (centre == kNoData) continue;
      // Central differences, one-sided beside a cell without a height.
      const auto value = [&](int r, int c) {
        const float h = height(r, c);
        return h == kNoData ? centre : h;
      };
      const double dz_east = (value(row, col + 1) - value(row, col - 1)) / (2 * grid.cell);
      const double dz_north = (value(row - 1, col) - value(row + 1, col)) / (2 * grid.cell);
      const Eigen::Vector3d normal = Eigen::Vector3d(-dz_east, -dz_north, 1).normalized();
      const auto grey = static_cast<std::uint8_t>(std::lround(255 * std::clamp(normal.dot(sun), 0.0, 1.0)));
      shaded.at<cv::Vec4b>(row, col) = {grey, grey, grey, 255};
    }
  }
  std::vector<std::uint8_t> bytes;
  cv::imencode(".png", shaded, bytes);
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace uwsfm
