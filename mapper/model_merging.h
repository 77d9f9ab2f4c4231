#pragma once

#include <map>
#include <set>
#include <vector>

#include "core/reconstruction.h"
#include "pgo/pose_graph.h"

namespace uwsfm {

// Every image pair that shares at least min_shared_points 3D points in a sub-model, with the
// sub-model's relative pose: the relative edges of the pose graph (one per sub-model and pair).
std::vector<RelativePoseEdge> RelativeEdges(const std::vector<const Reconstruction*>& sub_models,
                                            int min_shared_points);

struct MergeOptions {
  double max_reprojection_error_px = 4.0;
  double min_triangulation_angle_deg = 1.5;
};

// One model from the sub-models: each image registered in any of them, at `poses` (the pose
// graph's), and the sub-models' tracks merged through their feature observations (union-find on
// image and keypoint), re-triangulated with those poses on bearings. Observations that do not
// fit (behind the camera, reprojecting worse than the threshold) leave their track, which is
// triangulated again without them.
Reconstruction MergeSubModels(const std::vector<const Reconstruction*>& sub_models,
                              const std::map<image_t, Rigid3d>& poses, const MergeOptions& options);

}  // namespace uwsfm
