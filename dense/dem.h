#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/reconstruction.h"
#include "io/geo_frame.h"
#include "io/geotiff.h"

namespace uwsfm {

constexpr float kNoData = -32767.f;  // of the DEMs' cells

// A grid over [west, east] x [south, north] with cells of `cell` m, coarser where a side would
// exceed `max_side` cells.
RasterGrid GridOver(double west, double east, double south, double north, double cell, int max_side, int epsg);

// A DEM: heights (m, ellipsoidal: -depth) per cell of a north-up grid, kNoData where none.
struct DemRaster {
  RasterGrid grid;
  std::vector<float> heights;

  // Bilinear between cell centres; nullopt off the data.
  std::optional<double> HeightAt(double easting, double northing) const;
  // The upward unit normal, from central differences half a cell either side (vertical where a
  // neighbour has no height).
  Eigen::Vector3d NormalAt(double easting, double northing) const;
  std::size_t Cells() const;  // with a height
};

// A DEM gridded from a cloud streamed through it: the mean height of the points in each cell.
class DemAccumulator {
 public:
  explicit DemAccumulator(const RasterGrid& grid);
  void Add(const Eigen::Vector3d& point);  // (x, y, height) in the grid's frame; outside it: ignored
  DemRaster Dem(int min_points) const;     // cells with fewer points have no height

 private:
  RasterGrid grid_;
  std::vector<double> sums_;
  std::vector<int> counts_;
};

// Where a DEM is gridded: (x, y, height) of a world point, in a CRS (epsg 0: a local frame).
struct DemFrame {
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> from_world;
  int epsg = 0;
};

// The survey's UTM zone (easting, northing, ellipsoidal height).
DemFrame UtmDemFrame(const GeoFrame& frame);

// Without a geodetic origin (a survey without navigation, up to a similarity): the sparse
// points' plane as the ground, z towards the cameras, x along the world's x projected on it.
std::optional<DemFrame> SeafloorDemFrame(const Reconstruction& model);

// The DEM's hill shading (sun from the north-west, 45 degrees up) as a grey PNG, transparent
// where the DEM has no height.
void WriteShadedRelief(const std::filesystem::path& path, const DemRaster& dem);

}  // namespace uwsfm
