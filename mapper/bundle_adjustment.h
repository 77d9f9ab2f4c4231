#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "pgo/navigation_drift.h"

namespace ceres {
class LossFunction;
}

namespace uwsfm {

// The focal length an uncalibrated camera started from: read from EXIF, or guessed from the
// image size.
struct FocalLengthPrior {
  double focal_length_px = 0;
  bool from_exif = false;
};

struct BundleAdjustmentOptions {
  enum class Loss { kTrivial, kHuber, kCauchy };
  Loss loss = Loss::kCauchy;     // robust loss on the reprojection residuals
  double loss_scale_px = 1.0;
  bool use_pose_priors = true;   // DESIGN.md's pose-prior term, where an image has a prior
  // How the priors' position errors are modelled where the whole model is adjusted (not in a
  // local adjustment, whose held images fix the frame): as a drift along the track by default.
  NavigationErrorModel navigation_error;
  // The altimeter term (PosePrior::altitude_m): each camera's height above the points it sees
  // in its altimeter's footprint (InAltimeterFootprint, `altitude_cone_deg` wide), against the
  // DVL's altitude (AltitudeCost). It is what holds a model's scale to a fraction of a percent
  // (with priors only).
  bool use_altitude_priors = true;
  double altitude_cone_deg = 30.0;
  double max_altitude_deviation = 0.1;  // a reading this far (relative) from the model's height is a dropout
  // Intrinsics refinement per parameter group (off: the calibration is trusted).
  bool refine_focal_length = false;
  bool refine_principal_point = false;
  bool refine_extra_params = false;
  // A refined focal length is held to its prior (FocalLengthPriorCost) with this relative
  // standard deviation: EXIF's focal length (and sensor size or 35 mm equivalent) is good to a
  // few percent, COLMAP's guess of 1.2 x the larger image side to some tens.
  double exif_focal_length_std = 0.1;
  double guessed_focal_length_std = 0.3;
  std::map<camera_t, FocalLengthPrior> focal_length_priors;  // by camera; set by the map stage
  // The camera's mounting on the vehicle (rig.yaml, from a CAD drawing) as one block shared by
  // every image with a 6-DoF prior, refined by global bundle adjustment (see RigExtrinsic).
  bool refine_body_from_camera = false;
  // A camera behind a port: its interface distance and normal (flat) or its decentring (dome)
  // refined with the poses (`uwsfm map --refine-housing`: in the final, global adjustment); the
  // glass thickness and the refractive indices are held.
  bool refine_housing = false;
  double rig_rotation_std_deg = 2.0;   // how far the mounting may be from its nominal value,
  double rig_translation_std_m = 0.05;  // which holds the directions the survey cannot see
  // The keypoints' noise (px, per coordinate) against which the priors are weighed: the
  // reprojection residuals are in pixels and the priors whitened by their stds, so a prior counts
  // sigma^2 times as much as an observation. 0: estimated from the adjustment's residuals
  // (ReprojectionStd's robust median, at most 1 px), where it carries priors.
  double reprojection_std_px = 0;
  int max_iterations = 100;
  double function_tolerance = 1e-6;
  // Levenberg-Marquardt's first trust region: its damping starts at this inverse times the
  // normal equations' diagonal (Ceres' default). Larger where the adjustment starts near its
  // optimum, so that its steps are near Gauss-Newton's sooner.
  double initial_trust_region_radius = 1e4;
  // The reduced camera system's solver, by the number of variable poses: dense Schur below
  // dense_below_images, sparse Schur (SuiteSparse's Cholesky) up to iterative_from_images, and
  // from there ITERATIVE_SCHUR (conjugate gradients, SCHUR_JACOBI preconditioner; 0: never).
  int dense_below_images = 50;
  int iterative_from_images = 0;
  int threads = 0;               // 0: all hardware threads
};

// The camera's mounting on the vehicle: the priors were made with `nominal` (rig.yaml);
// `refined` starts there and is bundle adjustment's estimate.
struct RigExtrinsic {
  Rigid3d nominal;
  Rigid3d refined;
};

struct BundleAdjustmentReport {
  double initial_cost = 0, final_cost = 0;  // Ceres' cost (half the sum of squared residuals)
  int iterations = 0;
  double seconds = 0;
  std::size_t residuals = 0;
  bool converged = false;
  bool gauge_fixed = false;  // no priors: the first image and one coordinate of the second held
  // Where the priors were taken under the drift model: the drift's parameters, and the
  // altimeter's std as estimated from its readings against the model (where it had enough).
  std::optional<DriftParameters> drift;
  std::optional<double> altimeter_std_m;
  std::size_t navigation_jumps = 0;  // where the position drift started again (NavigationJumps)
  double dvl_scale_error = 0, dvl_heading_bias_deg = 0;  // dead reckoning's, as adjusted
  double reprojection_std_px = 0;  // the keypoints' noise the priors were weighed against (0: no priors)
  double rescaled_by = 1.0;  // the whole model scaled to the altimeter's scale before the solve
  std::string message;
};

// Whether a point at `ray` from a camera (world frame) is in its altimeter's footprint: below
// it, within altitude * tan(cone) of its nadir horizontally. A cylinder, not the cone itself:
// a cone's rim takes in the valleys and leaves out the hills, and the mean height of what it
// takes in, held to the reading, would keep the model too small (0.7% over the flat-port
// survey's relief of +-1.5 m at 3 m).
bool InAltimeterFootprint(const Eigen::Vector3d& ray, double altitude_m, double cone_deg);

// Refines the registered images' poses, the 3D points and (by option) the intrinsics. With
// priors, no gauge is fixed: the priors hold the frame and the scale. Without (a survey without
// navigation) the gauge is fixed as COLMAP does: the first image's pose and the largest
// coordinate of the second image's translation. Images in `constant_images` keep their pose.
// With `variable_images` (local BA around a new image) only the points those images observe are
// adjusted, and every other image observing them is held constant. With `rig`, the priors are
// taken relative to its current mounting, which is refined where options ask for it (not in a
// local adjustment). With `points` (sorted ids), only those points and their observations are
// in the problem: a global adjustment on a subset of the tracks, or points refined at held poses.
BundleAdjustmentReport RunBundleAdjustment(const BundleAdjustmentOptions& options,
                                           const std::map<image_t, PosePrior>& priors,
                                           Reconstruction* reconstruction,
                                           const std::set<image_t>& constant_images = {},
                                           const std::set<image_t>* variable_images = nullptr,
                                           RigExtrinsic* rig = nullptr,
                                           const std::vector<point3D_t>* points = nullptr);

// The robust loss of the reprojection residuals under the options (null: none), the caller's to
// delete.
ceres::LossFunction* NewReprojectionLoss(const BundleAdjustmentOptions& options);

}  // namespace uwsfm
