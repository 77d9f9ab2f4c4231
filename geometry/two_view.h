#pragma once

#include "core/camera.h"
#include "core/feature_types.h"

namespace uwsfm {

struct TwoViewOptions {
  // Inlier threshold: each observation's distance from the point its match triangulates to, as
  // an angle of this many pixels at the focal length. 2.83 px is COLMAP's 4 px on the Sampson
  // error, which a match's error shares between its two observations (4 / sqrt(2)).
  double max_error_px = 2.83;
  double confidence = 0.999;
  int max_iterations = 5000;
  int min_inliers = 15;             // fewer: the pair is not verified
  double min_inlier_ratio = 0.25;   // nor with a smaller share of the matches (chance agreement)
  // A homography that explains this share of the essential matrix's inliers means a plane (the
  // flat seafloor) or, with no parallax, a pure rotation.
  double planar_inlier_ratio = 0.8;
  double min_parallax_deg = 1.0;    // median triangulation angle below which a pair is a pure rotation
};

// Geometric verification on bearing vectors, so any camera model (fisheye too) needs no
// undistortion: OpenGV's 5-point relative pose (Nister) in RANSAC with an angular threshold,
// refined non-linearly on its inliers, plus a homography (OpenCV RANSAC) on the normalized
// image plane, since a flat seafloor is the normal case. Returns COLMAP's configuration, E, F and
// H (F and H for the cameras' pinhole part, in pixels), the relative pose with unit translation
// and the essential matrix's inliers; kDegenerate with no inliers where verification fails.
// Deterministic: RANSAC is seeded.
TwoViewGeometry EstimateTwoViewGeometry(const Camera& camera1, const FeatureKeypoints& keypoints1,
                                        const Camera& camera2, const FeatureKeypoints& keypoints2,
                                        const FeatureMatches& matches, const TwoViewOptions& options);

}  // namespace uwsfm
