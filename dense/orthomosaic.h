#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/reconstruction.h"
#include "dense/dem.h"
#include "io/geo_frame.h"
#include "io/geotiff.h"

namespace uwsfm {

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
