#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/pose_prior.h"
#include "core/types.h"

namespace uwsfm {

// One scene point's observations: each image and the unit bearing of its keypoint (camera frame).
using BearingTrack = std::vector<std::pair<image_t, Eigen::Vector3d>>;

struct GlobalPositioningOptions {
  // An observation's residual is the chord between its bearing and the direction from the
  // camera to the point, in units of this standard deviation (rad; 2 mrad: a pixel at f = 500).
  double bearing_std = 2e-3;
  // Its Cauchy scale (0.05: about 3 degrees). The solve starts with the loss 20 times wider (the
  // navigation's centres are decimetres off: degrees at a few metres' altitude), then narrows it.
  double loss_scale = 0.05;
  int max_iterations = 100;
  // Ceres' relative cost decrease to stop at: the bundle adjustment after it refines the
  // poses, so the positions need only be close enough to triangulate from (on 988 images:
  // 2.5 s at 1e-3 against 9.4 s at 1e-6, the same model to 0.1 mm).
  double function_tolerance = 1e-3;
  // The reduced camera system (3 per centre) is solved dense below this many cameras, sparse
  // (SuiteSparse) from there: a cluster's or a weak area's is small.
  int dense_below_cameras = 200;
  int threads = 0;
};

struct GlobalPositioningReport {
  std::size_t cameras = 0, points = 0, observations = 0;
  double seconds = 0;
  std::string message;
};

struct GlobalPositions {
  std::map<image_t, Eigen::Vector3d> centres;              // world frame, m
  std::vector<std::optional<Eigen::Vector3d>> points;      // per track; none where it was left out
};

// Camera centres and points together from the bearings of the tracks at known rotations (the
// second step of a global SfM): every observation's world bearing R_i^T f should point from the
// camera's centre to the point. Started at `initial_centres` (the navigation's, not at random:
// bearings alone of a nadir survey over a flat floor leave the problem ill-conditioned) with the
// points triangulated there, Cauchy-robust, and the priors' positions as soft terms weighted by
// their covariance, which give the frame and the scale: at least two cameras need a prior.
// A track with fewer than two observations in cameras of `rotations` is left out.
GlobalPositions PositionGlobally(const std::map<image_t, Eigen::Quaterniond>& cams_from_world,
                                 const std::vector<BearingTrack>& tracks, const std::map<image_t, PosePrior>& priors,
                                 const std::map<image_t, Eigen::Vector3d>& initial_centres,
                                 const GlobalPositioningOptions& options, GlobalPositioningReport* report = nullptr);

}  // namespace uwsfm
