#pragma once

#include <cstddef>
#include <vector>

#include "core/reconstruction.h"
#include "mapper/bundle_adjustment.h"

namespace uwsfm {

struct PointRefinementReport {
  std::size_t refined = 0;  // points moved to a lower cost, or already at their optimum
  std::size_t failed = 0;   // points behind a camera that sees them: left where they were
  std::size_t iterations = 0;  // summed over the points
};

// Each of `points` alone at the model's poses and intrinsics, which are held: Levenberg-Marquardt
// on its three coordinates, over its observations' reprojection residuals under the options'
// robust loss (weighted as Ceres weighs them, so the optimum is the bundle adjustment's with
// every pose held). The points are independent, so they are solved in parallel
// (options.threads), each to options.function_tolerance of its own cost, at most
// options.max_iterations steps. What a global adjustment on a subset of the tracks does with
// the rest: the same optimum as Ceres' batches of held-pose problems, without building them.
PointRefinementReport RefinePointsAlone(const BundleAdjustmentOptions& options, const std::vector<point3D_t>& points,
                                        Reconstruction* model);

}  // namespace uwsfm
