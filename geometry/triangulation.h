#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/rigid3.h"

namespace uwsfm {

// One observation of a point: the camera's pose and the ray it sees the point along, in the
// camera frame: a unit bearing from the camera centre, or from `origin` on a port's outer glass
// surface for a camera behind one (its ray in water: Camera::RayFromImg).
struct BearingObservation {
  Rigid3d cam_from_world;
  Eigen::Vector3d bearing;  // unit, camera frame
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
};

// The point minimizing the algebraic error of all observations (linear, DLT on rays: each gives
// b x (R X + t - o) = 0), so fisheye bearings need no undistortion and refracted rays no
// central approximation. nullopt for fewer than two observations or a degenerate system.
std::optional<Eigen::Vector3d> TriangulatePoint(const std::vector<BearingObservation>& observations);

// The largest angle (rad) between the rays from any two camera centres (or ray origins) to the
// point: the parallax a triangulation rests on.
double MaxTriangulationAngle(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& point);

// Angle (rad) between an observed bearing and the direction from its origin to the point: the
// angular reprojection error, valid for any camera model.
double AngularError(const BearingObservation& observation, const Eigen::Vector3d& point);

// Whether the point lies in front of the camera (positive depth along the bearing).
bool IsInFront(const BearingObservation& observation, const Eigen::Vector3d& point);

struct RobustTriangulation {
  Eigen::Vector3d xyz;
  std::vector<int> inliers;  // indices into the observations, ascending
};

// The point most observations agree on, where some may be wrong matches: every pair of
// observations with at least `min_angle_rad` of parallax proposes a point (the first
// `max_pairs` pairs in index order: deterministic), the one with the most observations in front
// within `max_error_rad` (ties: the smaller summed error) is triangulated again on those; nullopt
// where no pair has the parallax or fewer than two observations agree (COLMAP triangulates its
// tracks so, by RANSAC over pairs).
std::optional<RobustTriangulation> TriangulateRobustly(const std::vector<BearingObservation>& observations,
                                                       double max_error_rad, double min_angle_rad,
                                                       int max_pairs = 100);

}  // namespace uwsfm
