#pragma once

#include <filesystem>
#include <optional>

#include "core/reconstruction.h"
#include "io/database.h"
#include "dense/orthomosaic.h"
#include "io/geotiff.h"

namespace uwsfm {

struct RasterOptions {
  double dem_cell_m = 0;          // 0: twice the mean spacing of the sparse points
  double orthomosaic_cell_m = 0;  // 0: the images' median ground sampling distance
  int max_raster_side = 8000;     // cells; a larger raster gets coarser cells
  int fill_cells = 3;             // the DEM is kept this many cells around the sparse points, no farther
  // A patch of DEM cells (connected, once kept near the points) that holds fewer sparse points
  // than this is a stray point's, off the seafloor the survey saw: left out.
  int min_patch_points = 10;
  OrthomosaicOptions orthomosaic;  // its cell_m and max_raster_side are the two above
};

struct RasterReport {
  RasterGrid dem, orthomosaic;
  std::size_t dem_cells = 0, orthomosaic_cells = 0;  // with a value
};

// Geo-referenced products in the origin's UTM zone (WGS 84), north up: dem.tif, the sparse
// points' heights (ellipsoidal, m: -depth) interpolated linearly on their Delaunay
// triangulation (GDAL's grid), kept only near the points; and, where `image_root` is given,
// orthomosaic.tif on that DEM (dense/orthomosaic.h's RenderOrthomosaic).
RasterReport ExportRasters(const Reconstruction& model, const GeodeticOrigin& origin,
                           const std::optional<std::filesystem::path>& image_root, const RasterOptions& options,
                           const std::filesystem::path& directory, int threads);

}  // namespace uwsfm
