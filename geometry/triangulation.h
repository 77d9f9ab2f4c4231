#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/rigid3.h"

namespace uwsfm {

// One observation of a point: the camera's pose and the unit bearing of the point in it.
struct BearingObservation {
  Rigid3d cam_from_world;
  Eigen::Vector3d bearing;  // unit, camera frame
};

// The point minimizing the algebraic error of all observations (linear, DLT on bearings: each
// bearing b gives b x (R X + t) = 0), so fisheye bearings need no undistortion. nullopt for
// fewer than two observations or a degenerate system.
std::optional<Eigen::Vector3d> TriangulatePoint(const std::vector<BearingObservation>& observations);

// The largest angle (rad) between the rays from any two camera centres to the point: the
// parallax a triangulation rests on.
double MaxTriangulationAngle(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& point);

// Angle (rad) between an observed bearing and the direction to the point: the angular
// reprojection error, valid for any camera model.
double AngularError(const BearingObservation& observation, const Eigen::Vector3d& point);

// Whether the point lies in front of the camera (positive depth along the bearing).
bool IsInFront(const BearingObservation& observation, const Eigen::Vector3d& point);

}  // namespace uwsfm
