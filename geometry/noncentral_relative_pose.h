#pragma once

#include <optional>
#include <vector>

#include "core/port_housing.h"
#include "core/rigid3.h"

namespace uwsfm {

struct NonCentralRelativePoseOptions {
  double max_error_rad = 0.0034;  // each observation's angle from the point its match triangulates to
  double confidence = 0.999;
  int max_iterations = 5000;
  int min_inliers = 15;
};

struct NonCentralRelativePose {
  Rigid3d cam2_from_cam1;    // metric: the rays' origins fix the scale, if weakly
  std::vector<int> inliers;  // into the ray lists
};

// The relative pose of two cameras behind ports from matched rays (camera frames; origin on the
// outer glass, direction in water): OpenGV's generalized 17-point solver (Li, Hartley and Kim)
// in seeded RANSAC, each ray its own camera of a generalized camera, then OpenGV's non-linear
// refinement on the inliers and their re-selection. nullopt below min_inliers.
std::optional<NonCentralRelativePose> EstimateNonCentralRelativePose(const std::vector<Ray3d>& rays1,
                                                                     const std::vector<Ray3d>& rays2,
                                                                     const NonCentralRelativePoseOptions& options);

}  // namespace uwsfm
