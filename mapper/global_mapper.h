#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "mapper/bundle_adjustment.h"
#include "mapper/correspondence_graph.h"
#include "mapper/late_registration.h"
#include "mapper/model_merging.h"
#include "mapper/track_completion.h"
#include "mapper/track_selection.h"
#include "pgo/global_positioning.h"
#include "pgo/rotation_averaging.h"

namespace uwsfm {

class Database;

// When a global result is taken (GlobalMapperReport::check): otherwise the caller falls back to
// the incremental mapper.
struct GlobalResultCheck {
  // Registered images against those with a verified pair in the set: the incremental mapper
  // registers all of a connected survey.
  double min_registered_fraction = 0.9;
  double max_mean_reprojection_error_px = 1.5;  // a sound model is at 0.3-0.8 px (4 px filter)
  // The median over the registered images of their centre's offset from the prior, in the
  // prior's standard deviations (its largest axis): the navigation's own error is about 1.
  double max_median_prior_offset_stds = 3.0;
};

struct GlobalMapperOptions {
  int min_pair_inliers = kMinTrackPairInliers;  // verified pairs used for rotations and tracks
  RotationAveragingOptions rotation_averaging;
  GlobalPositioningOptions positioning;
  // Global positioning on the longest tracks, until every image has this many (its cost is a
  // bundle adjustment's of that size); every track is triangulated after it.
  int positioning_tracks_per_image = 50;
  // The first triangulation at the positioned poses keeps observations within this error (the
  // poses are centimetres off); the bundle adjustment follows and `triangulation`'s threshold
  // filters, re-triangulates and completes the tracks at the adjusted poses.
  double initial_max_error_px = 12.0;
  MergeOptions triangulation;
  // A feature matched in two images only keeps its point only where the two share fewer points
  // otherwise (IncrementalMapperOptions::two_view_tracks_below_shared; 0: never).
  int two_view_tracks_below_shared = 15;
  TrackCompletionOptions track_completion;
  BundleAdjustmentOptions bundle_adjustment;  // the map stage sets it from the incremental mapper's
  TrackSelectionOptions ba_tracks;            // a large set's adjustments on a subset of its tracks
  // The first adjustment (at the positioned poses, to a tolerance of 1e-3) on a selection of the
  // tracks that holds every pose (SelectTracks, ba_tracks' cells), the other points triangulated
  // again at its poses: the final one adjusts them all.
  bool first_ba_on_selected_tracks = true;
  // The last adjustment of every point and pose. A cluster's may be left out, where the merged
  // model's global BA adjusts them all again (HierarchicalMapperOptions::cluster_final_ba).
  bool final_ba = true;
  // It stops at this relative cost change (HierarchicalMapperOptions::global_ba_function_tolerance
  // says why).
  double final_ba_function_tolerance = 1e-5;
  // An image left with fewer observations after the first adjustment is posed again on its
  // matches to the points (its rotation or centre was wrong); one still below
  // min_image_observations at the end is deregistered (the incremental mapper's min_inliers_with_prior).
  LateRegistrationOptions late_registration;
  int min_image_observations = 12;
  GlobalResultCheck check;
  int threads = 0;
};

struct GlobalMapperReport {
  std::size_t num_images = 0, connected = 0, registered = 0, points = 0;
  std::size_t pairs = 0, tracks = 0, positioning_tracks = 0, completed_observations = 0, registered_again = 0;
  double mean_track_length = 0, mean_reprojection_error_px = 0, median_prior_offset_stds = 0;
  RotationAveragingReport rotations;
  GlobalPositioningReport positioning;
  bool passed = false;
  std::string failure;  // why the check failed: empty where it passed
  std::vector<std::string> unregistered;  // named
  std::map<std::string, double> seconds;  // per phase
};

// Global SfM seeded by the navigation on a set of images (a cluster, a revisit area, a survey;
// empty: all): relative rotations from the verified two-view geometries (those contradicting the
// attitude priors left out), rotation averaging with the priors as soft terms, global
// positioning of centres and points from the tracks' bearings started at the navigation's
// centres (the priors give frame and scale), tracks of the verified matches triangulated there,
// and bundle adjustment with the priors, filtered, re-triangulated and completed before the
// final one. Needs attitude and position priors: without, or where the solve fails, it returns
// what it has with report->passed false and the reason in report->failure. With `rig`, the
// priors follow its mounting (as in the incremental mapper).
Reconstruction RunGlobalMapper(const Database& database, const std::map<image_t, PosePrior>& priors,
                               const std::vector<image_t>& images, const GlobalMapperOptions& options,
                               GlobalMapperReport* report, RigExtrinsic* rig = nullptr);

// The check of a result against GlobalResultCheck: sets report->passed and report->failure.
void CheckGlobalResult(const Reconstruction& model, const std::map<image_t, PosePrior>& priors,
                       const GlobalResultCheck& check, GlobalMapperReport* report);

}  // namespace uwsfm
