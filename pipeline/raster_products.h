#pragma once

#include <filesystem>
#include <optional>

#include "core/reconstruction.h"
#include "io/database.h"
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
  // An orthomosaic cell blends its best views (at most blend_views): the most nadir one, and the
  // others less the more oblique they are (to 0 at blend_band more of tan(off-nadir angle)) and
  // the nearer their image's border (within feather_px): seams between images fade. Views more
  // oblique than max_incidence_deg to the DEM's surface are left out.
  int blend_views = 3;
  double blend_band = 0.1;
  double feather_px = 32;
  double max_incidence_deg = 60;
  int band_cells = 1 << 21;  // cells whose views are held at once (in rows; 24 bytes a view)
};

struct RasterReport {
  RasterGrid dem, orthomosaic;
  std::size_t dem_cells = 0, orthomosaic_cells = 0;  // with a value
};

// Geo-referenced products in the origin's UTM zone (WGS 84), north up: dem.tif, the sparse
// points' heights (ellipsoidal, m: -depth) interpolated linearly on their Delaunay
// triangulation (GDAL's grid), kept only near the points; and, where `image_root` is given,
// orthomosaic.tif: every DEM cell coloured from the registered images that see it, the one whose
// centre is nearest above it (the most nadir view) first, blended across seams (RasterOptions).
// Images are read in parallel, once per band of rows they are seen in.
RasterReport ExportRasters(const Reconstruction& model, const GeodeticOrigin& origin,
                           const std::optional<std::filesystem::path>& image_root, const RasterOptions& options,
                           const std::filesystem::path& directory, int threads);

}  // namespace uwsfm
