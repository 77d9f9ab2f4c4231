#pragma once

#include <cstdint>
#include <filesystem>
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

struct OrthomosaicOptions {
  double cell_m = 0;           // 0: the images' median ground sampling distance
  int max_raster_side = 8000;  // cells; a larger raster gets coarser cells
  // A cell blends its best views (at most blend_views): the most nadir one, and the others less
  // the more oblique they are (to 0 at blend_band more of tan(off-nadir angle)) and the nearer
  // their image's border (within feather_px): seams between images fade. Views more oblique than
  // max_incidence_deg to the DEM's surface are left out.
  int blend_views = 3;
  double blend_band = 0.1;
  double feather_px = 32;
  double max_incidence_deg = 60;
  int band_cells = 1 << 21;  // cells whose views are held at once (in rows; 24 bytes a view)
};

struct Orthomosaic {
  RasterGrid grid;
  std::vector<std::uint8_t> rgba;  // row-major (alpha 0: no data)
  std::size_t cells = 0;           // with a colour
};

// Every cell of the DEM's extent coloured from the registered images that see its point on the
// DEM, the one whose centre is nearest above it (the most nadir view) first, blended across seams
// (OrthomosaicOptions): on a DEM of the dense cloud, a true orthomosaic. Images are read from
// `image_root` in parallel, once per band of rows they are seen in.
Orthomosaic RenderOrthomosaic(const Reconstruction& model, const GeoFrame& frame, const DemRaster& dem,
                              const std::filesystem::path& image_root, const OrthomosaicOptions& options, int threads);

}  // namespace uwsfm
