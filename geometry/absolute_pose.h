#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/port_housing.h"
#include "core/rigid3.h"

namespace uwsfm {

struct AbsolutePoseOptions {
  double max_error_rad = 0.01;   // angular inlier threshold (4 px at a 400 px focal length)
  double confidence = 0.9999;
  int max_iterations = 10000;
  int min_inliers = 30;          // COLMAP's default; 6 reproduces the paper's COLMAP-PRO setting
  double min_inlier_ratio = 0.25;
};

struct AbsolutePose {
  Rigid3d cam_from_world;
  std::vector<int> inliers;  // indices into the correspondences
};

// Camera pose from 2D-3D correspondences given as bearings (any camera model): OpenGV's Kneip
// P3P in RANSAC (seeded: deterministic), then a non-linear refinement on the inliers and their
// re-selection. nullopt with too few inliers.
std::optional<AbsolutePose> EstimateAbsolutePose(const std::vector<Eigen::Vector3d>& bearings,
                                                 const std::vector<Eigen::Vector3d>& points,
                                                 const AbsolutePoseOptions& options);

// The same for a camera behind a port, whose pixels see along rays with origins (camera frame:
// Camera::RayFromImg): OpenGV's generalized P3P (GP3P) in RANSAC, then the non-linear refinement
// of the generalized camera; errors are the angles between the rays and the directions from
// their origins to the points.
std::optional<AbsolutePose> EstimateNonCentralAbsolutePose(const std::vector<Ray3d>& rays,
                                                           const std::vector<Eigen::Vector3d>& points,
                                                           const AbsolutePoseOptions& options);

// The pose from the rays a camera sees its points along (Camera::RayFromImg): the central solver
// on their directions where every ray starts at the camera centre, the non-central one where a
// port moves their origins.
std::optional<AbsolutePose> EstimateAbsolutePoseFromRays(const std::vector<Ray3d>& rays,
                                                         const std::vector<Eigen::Vector3d>& points,
                                                         const AbsolutePoseOptions& options);

}  // namespace uwsfm
