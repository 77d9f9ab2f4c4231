#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/rigid3.h"

namespace uwsfm {

struct RobustPlane {
  Eigen::Hyperplane<double, 3> plane;  // unit normal
  std::vector<int> inliers;            // indices into the points, ascending
};

// The plane that most points lie within `max_distance` of: RANSAC over triples (seeded:
// deterministic), then least squares on the inliers (the normal along the least spread).
// nullopt for fewer than three points or where no triple spans a plane.
std::optional<RobustPlane> FitPlaneRobustly(const std::vector<Eigen::Vector3d>& points, double max_distance,
                                            int iterations = 200);

struct PlanePoseOptions {
  // The scene plane: points within this fraction of their median depth belong to it, and at
  // least this share of them must (a seafloor, not a wall beside it).
  double plane_max_distance_ratio = 0.05;
  double min_plane_inlier_ratio = 0.6;
  double max_error_rad = 0.003;     // a match's homography error, as an angle
  int min_matches = 15;             // that fit the homography
  // Between the plane the homography was induced by and the scene's.
  double max_normal_angle_deg = 15.0;
};

struct PlanePose {
  Rigid3d cam2_from_cam1;       // its translation in the scene points' units
  std::size_t matches = 0;      // that fit it
  double normal_angle_deg = 0;  // between the homography's plane and the scene's
};

// The pose of camera 2 relative to camera 1 from their matches (bearing in 1, bearing in 2)
// where they lie on the plane of `scene_in_cam1` (3D points camera 1 sees, in its frame): the
// homography the plane induces is R + t n^T / d, and the scene gives its normal n and
// distance d, which picks the one physical solution of the homography's two (an essential
// matrix cannot tell them apart on a plane) and gives the translation its length. A pair whose
// matches fall outside what is already reconstructed is posed so, where the scene is flat, as
// a seafloor is. nullopt where the points span no plane or the homography's plane is not it.
std::optional<PlanePose> PoseFromScenePlane(const std::vector<Eigen::Vector3d>& scene_in_cam1,
                                            const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& bearing_matches,
                                            const PlanePoseOptions& options);

}  // namespace uwsfm
