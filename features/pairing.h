#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/types.h"
#include "io/database.h"

namespace uwsfm {

// Which image pairs to match (one options struct per strategy, COLMAP's controllers/pairing).
struct PairingOptions {
  enum class Mode { kSpatial, kSequential, kExhaustive, kFile };
  Mode mode = Mode::kSpatial;  // spatial where priors exist (the default), else sequential
  // spatial: neighbours by prior camera centre, at most max_neighbours within radius_m. A radius
  // of 0 takes it from the footprint: 0.6 x its diagonal (twice the altitude, nav.csv's median
  // or max_altitude_m, times the tangent of the half diagonal field of view), since images
  // farther apart share too little to verify; for GPS fixes alone (no attitude, no altitude
  // above ground: no footprint) the nearest max_neighbours at any distance.
  int max_neighbours = 30;
  double radius_m = 0;
  double max_altitude_m = 10.0;
  // sequential: each image with the next `window` images in natural name order (also the fallback for
  // images without a prior in spatial mode).
  int window = 10;
  std::string pairs_file;  // file: one pair a line, "name1 name2" (COLMAP's format) or "name1,name2"
};

// Image pairs (smaller id first), sorted and unique. `priors` gives the spatial mode its
// centres; `altitude_m` (or nullopt) sets its radius.
std::vector<std::pair<image_t, image_t>> SelectPairs(const PairingOptions& options,
                                                     const std::vector<DatabaseImage>& images,
                                                     const std::map<image_t, PosePrior>& priors,
                                                     std::optional<double> median_altitude_m,
                                                     double half_diagonal_fov_rad);

PairingOptions::Mode PairingModeFromName(const std::string& name);

}  // namespace uwsfm
