#pragma once

#include <map>
#include <vector>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "geometry/absolute_pose.h"
#include "mapper/correspondence_graph.h"

namespace uwsfm {

// Images a merged model holds without (enough) observations: a sub-model posed them, but at the
// pose graph's pose their tracks no longer fit (an image weakly tied to its cluster: few shared
// points, so no relative edge, so its pose-graph pose is the prior's).
struct LateRegistrationOptions {
  int below_observations = 12;            // an image with fewer is posed again
  AbsolutePoseOptions absolute_pose;      // its angular threshold from max_error_px
  double max_error_px = 12.0;             // IncrementalMapperOptions::registration_max_error_px
  // Fewer inliers than absolute_pose.min_inliers, down to this many, where the pose agrees with
  // the image's prior within prior_agreement_stds (the incremental mapper's rule).
  int min_inliers_with_prior = 12;
  double prior_agreement_stds = 3.0;
};

// Poses each such image again by P3P RANSAC on its keypoints' verified matches to the model's
// points and adds its inlier observations; returns the images posed so. The bundle adjustment
// that follows refines them with the rest.
std::vector<image_t> RegisterImagesAgain(const CorrespondenceGraph& graph, const std::map<image_t, PosePrior>& priors,
                                         const LateRegistrationOptions& options, Reconstruction* model);

}  // namespace uwsfm
