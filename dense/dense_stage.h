#pragma once

#include <string>
#include <vector>

#include "dense/fusion.h"
#include "dense/orthomosaic.h"
#include "dense/patch_match.h"
#include "dense/source_views.h"
#include "io/workspace.h"

namespace uwsfm {

// `uwsfm dense`: a depth map per registered image, their fusion into one dense cloud, and the
// DEM and the true orthomosaic on it, all in WS/dense/.
struct DenseOptions {
  Workspace workspace;
  // The longer side of the views the depth maps are computed at, px (0: the images' own size).
  int max_image_size = 640;
  // The undistorted views' field of view (dense/undistortion.h's UndistortedCamera).
  double fisheye_balance = 0.0;
  SourceViewOptions sources;
  PatchMatchOptions patch_match;
  FusionOptions fusion;
  // Each depth map searches the depths of the sparse points its image sees, widened by this
  // fraction either side; their plane (when at least this share of them lie within 5% of their
  // median depth of it: a seafloor) is where every pixel starts.
  double depth_margin = 0.25;
  double min_plane_inliers = 0.6;
  int min_sparse_points = 20;  // an image seeing fewer has no depth map
  // The DEM's cell, m (0: 4x the depth maps' median ground sampling distance), and the fused
  // points a cell needs for a height.
  double dem_cell_m = 0;
  int dem_min_points = 3;
  bool orthomosaic = true;
  OrthomosaicOptions orthomosaic_options;  // its cell: the images' ground sampling distance
  // `uwsfm run` computes the dense products for surveys of at most this many registered images
  // (0: never); larger ones by `uwsfm dense`.
  int run_max_images = 500;
  bool overwrite = false;  // recompute depth maps an earlier run kept
  int threads = 0;
};

struct DenseSummary {
  std::size_t images = 0, computed = 0, already_done = 0;
  std::vector<std::string> failed;  // "name: why", without a depth map
  double valid_fraction = 0;        // of the depth maps' pixels with a depth (mean)
  double seconds_per_image = 0;     // per depth map computed
  double gsd_m = 0;                 // of the depth maps (median)
  std::size_t points = 0;           // in WS/dense/points.ply
  RasterGrid dem, orthomosaic;      // empty without a geodetic origin
  std::size_t dem_cells = 0, orthomosaic_cells = 0;
};

// Depth maps (WS/dense/depth_maps/<image>.dmap, each written whole or not at all; a resumed
// run keeps those of the same camera and pose), computed one image at a time on all threads
// against its source views in the sparse model (WS/sparse), from the colour-normalized images
// where they exist; then the geometrically consistent points (WS/dense/points.ply, with normals
// and colours), streamed: the depth maps held at once are those of the views being fused and
// their neighbours. WS/dense/dem.tif (the mean height of the points in each cell) and
// shaded_relief.png: with a geodetic origin (the database's) in the survey's UTM zone, and
// orthomosaic.tif on that DEM; without one in the seafloor's own frame (the sparse points' plane). Cameras
// behind a port are undistorted as central cameras in water at the points' median distance.
// Throws InputError without a model or images.
DenseSummary RunDense(const DenseOptions& options);

}  // namespace uwsfm
