#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/pose_prior.h"
#include "core/types.h"

namespace uwsfm {

// A relative rotation of two images from their verified two-view geometry: the rotation of
// cam2_from_cam1, i.e. R2 * R1^T for cam_from_world rotations R.
struct RelativeRotation {
  image_t image_id1 = 0, image_id2 = 0;
  Eigen::Quaterniond cam2_from_cam1 = Eigen::Quaterniond::Identity();
};

struct RotationAveragingOptions {
  // The standard deviation of a verified pair's relative rotation, against the priors' (on
  // simulated surveys estimated pairs are 0.4 degrees off, median; more at the edge of overlap).
  double relative_rotation_std_deg = 1.0;
  // Cauchy scale of an edge's residual (its angle): an edge this far off weighs half.
  double loss_scale_deg = 2.0;
  // After the robust solve an edge still this far from the averaged rotations is an outlier: it
  // is left out and the rotations solved again without it.
  double outlier_threshold_deg = 5.0;
  // An edge between two images with attitude priors that disagrees with the priors' relative
  // rotation by more than this many of their combined standard deviations (and at least
  // min_prior_disagreement_deg) is left out before anything is solved.
  double prior_disagreement_stds = 3.0;
  double min_prior_disagreement_deg = 5.0;
  bool use_priors = true;  // the attitude priors also as soft terms, weighted by their covariance
  int max_iterations = 100;
  int threads = 0;
};

struct RotationAveragingReport {
  std::size_t vertices = 0, edges = 0;
  std::vector<std::pair<image_t, image_t>> rejected_by_priors;  // before solving
  std::vector<std::pair<image_t, image_t>> outliers;            // after the robust solve
  std::size_t unreached = 0;  // images no edge connects to the largest component nor a prior places
  double seconds = 0;
  std::string message;
};

// Absolute cam_from_world rotations of the images the edges connect, from the relative ones
// (the first step of a global SfM): edges that contradict the attitude priors are left out; a
// chordal least-squares solve (anchored at the priors, or at the image with the most edges)
// starts the rotations, a Cauchy-robust solve on the quaternion manifold refines them with the
// priors as soft terms, and the edges that still disagree are left out and the solve repeated.
// Only the images that the priors or the anchor reach through edges are returned; without
// priors the rotations are up to one global rotation (the anchor keeps identity).
std::map<image_t, Eigen::Quaterniond> AverageRotations(const std::vector<RelativeRotation>& edges,
                                                       const std::map<image_t, PosePrior>& priors,
                                                       const RotationAveragingOptions& options,
                                                       RotationAveragingReport* report = nullptr);

}  // namespace uwsfm
