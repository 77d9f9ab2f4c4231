#pragma once

#include <set>

#include "core/reconstruction.h"

namespace uwsfm {

// Removes the observations that reproject worse than max_error_px and the points left with
// less parallax than min_angle_deg, among the points `images` observe (every point where
// empty). Returns the observations removed.
std::size_t FilterObservations(double max_error_px, double min_angle_deg, const std::set<image_t>& images,
                               Reconstruction* reconstruction);

}  // namespace uwsfm
