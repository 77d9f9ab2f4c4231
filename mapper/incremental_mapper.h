#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "geometry/absolute_pose.h"
#include "geometry/plane.h"
#include "mapper/bundle_adjustment.h"
#include "mapper/prior_alignment.h"
#include "mapper/track_completion.h"

namespace uwsfm {

class Database;

struct IncrementalMapperOptions {
  int min_initial_inliers = 100;          // verified matches of the initial pair
  double min_initial_angle_deg = 4.0;     // its median triangulation angle
  // Where no pair has both, both are halved this often (COLMAP relaxes its initialization so):
  // hovering, panning or weakly textured real surveys seldom have such a pair.
  int initial_relaxations = 2;
  AbsolutePoseOptions absolute_pose;      // min_inliers 30 (6: the paper's COLMAP-PRO); its angular
                                          // threshold comes from registration_max_error_px
  // P3P RANSAC's inlier threshold (COLMAP's abs_pose_max_error): wider than the filter's
  // max_reprojection_error_px, for cameras whose calibration is still being refined; the local
  // BA and the filter that follow it drop what does not fit.
  double registration_max_error_px = 12.0;
  // An image whose prior is in the model's frame registers on as few as this many inliers where
  // the pose lies within prior_agreement_stds of the prior (0: never fewer than absolute_pose's).
  int min_inliers_with_prior = 12;
  double prior_agreement_stds = 3.0;
  int max_registration_trials = 3;        // an image that fails is tried again later, this often
  // Where no image registers by P3P, one that shares at least this many verified matches with
  // a registered image (a part of the scene the two alone see: frames along a line, a weak turn)
  // is posed from that pair and the plane of the scene the registered image sees, the seafloor
  // (0: never; the model stops there, as COLMAP's does).
  int plane_bridge_min_inliers = 30;
  PlanePoseOptions plane_bridge;  // its max_error_rad comes from registration_max_error_px
  double min_triangulation_angle_deg = 1.5;
  // A new point's observations, and a new observation of a point, are taken within this angle
  // (COLMAP's create/continue_max_angle_error): wide, since the poses and a guessed calibration
  // are not yet refined; the bundle adjustment follows and the filter keeps max_reprojection_error_px.
  double create_max_angle_error_deg = 2.0;
  double max_reprojection_error_px = 4.0;
  // After each global BA, pairs sharing fewer than this fraction of their verified matches as
  // 3D points are triangulated again, at most this many times each.
  double retriangulation_min_ratio = 0.2;
  int max_retriangulation_trials = 2;
  // A feature matched in only two images (one match each way) makes a point, once the initial
  // pair is in, only where the two images share fewer than this many points otherwise: there it
  // is what holds them together (frames along a line, the edge of an overlap); elsewhere it
  // constrains nothing but that pair's relative pose, never grows into a track, and is a fifth of
  // a seafloor survey's observations. 0: never (COLMAP's ignore_two_view_tracks).
  int two_view_tracks_below_shared = 15;
  // After each local and global BA the tracks of the images adjusted are completed and merged at
  // the new poses (its threshold as max_reprojection_error_px).
  TrackCompletionOptions track_completion;
  int local_ba_images = 6;                // the new image and its most covisible neighbours
  int local_ba_max_iterations = 25;       // a local BA starts near its optimum
  double local_ba_function_tolerance = 1e-4;  // and the next refines it again (global BAs along the way too)
  double global_ba_growth = 0.1;          // global BA each time the model grew by this fraction
  BundleAdjustmentOptions bundle_adjustment;
  PriorAlignmentOptions prior_alignment;  // priors without attitude: when the model enters the world frame
  // RunIncrementalModels: the mapper starts again on the images its models left, for at most
  // max_models models of at least min_model_images each (a seed that grows no further is left
  // out, three tries per model).
  int max_models = 10;
  int min_model_images = 3;
  int threads = 0;
};

struct IncrementalMapperReport {
  std::size_t num_images = 0, registered = 0, points = 0;
  double mean_track_length = 0, mean_reprojection_error_px = 0;
  std::size_t merged_tracks = 0;          // points found to be one and merged
  std::size_t completed_observations = 0; // observations added to existing tracks by completion
  std::vector<std::string> unregistered;  // named
  std::map<std::string, double> seconds;  // per phase (load, initialize, next_image, register, ...)
};

// Navigation-aided incremental SfM (the paper's INC-NAV and the engine of every cluster): the
// model starts in the world frame and at metric scale (first camera at its prior, the second
// from the two-view pose with the unit translation scaled by the prior baseline, or by the
// altimeter: the first camera's altitude over the points about its nadir), images are
// registered by P3P RANSAC on bearings, points triangulated on bearings, and bundle adjustment
// with the pose-prior term holds frame and scale. Without priors it builds a model up to a
// similarity; with priors that have no attitude (EXIF GPS) it starts so too and moves into the
// world frame once its images span enough of their priors (PriorAlignmentOptions), which then
// hold it. `images` restricts it to a subset (a cluster job); empty: all. With `rig`, the
// priors follow its mounting, refined where options.bundle_adjustment asks for it.
Reconstruction RunIncrementalMapper(const Database& database, const std::map<image_t, PosePrior>& priors,
                                    const std::vector<image_t>& images, const IncrementalMapperOptions& options,
                                    IncrementalMapperReport* report, RigExtrinsic* rig = nullptr);

}  // namespace uwsfm
