#include "geometry/plane.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>

#include "core/angles.h"
#include "core/median.h"
#include "geometry/normalized_plane.h"

namespace uwsfm {
namespace {

std::vector<int> PointsNear(const Eigen::Hyperplane<double, 3>& plane, const std::vector<Eigen::Vector3d>& points,
                            double max_distance) {
  std::vector<int> inliers;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (plane.absDistance(points[k]) <= max_distance) inliers.push_back(static_cast<int>(k));
  }
  return inliers;
}

// Least squares: through the centroid, normal along the direction of least spread.
Eigen::Hyperplane<double, 3> PlaneThrough(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& indices) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const int k : indices) centroid += points[k];
  centroid /= static_cast<double>(indices.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const int k : indices) scatter += (points[k] - centroid) * (points[k] - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);  // eigenvalues ascending
  return Eigen::Hyperplane<double, 3>(solver.eigenvectors().col(0), centroid);
}

}  // namespace

std::optional<RobustPlane> FitPlaneRobustly(const std::vector<Eigen::Vector3d>& points, double max_distance,
                                            int iterations) {
  if (points.size() < 3) return std::nullopt;
  std::mt19937 random(42);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  std::optional<RobustPlane> best;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const std::size_t a = pick(random), b = pick(random), c = pick(random);
    const Eigen::Vector3d normal = (points[b] - points[a]).cross(points[c] - points[a]);
    if (!(normal.norm() > 1e-12)) continue;  // repeated or collinear
    const Eigen::Hyperplane<double, 3> plane(normal.normalized(), points[a]);
    std::vector<int> inliers = PointsNear(plane, points, max_distance);
    if (!best || inliers.size() > best->inliers.size()) best = RobustPlane{plane, std::move(inliers)};
  }
  if (!best || best->inliers.size() < 3) return std::nullopt;
  const Eigen::Hyperplane<double, 3> refined = PlaneThrough(points, best->inliers);
  std::vector<int> inliers = PointsNear(refined, points, max_distance);
  if (inliers.size() >= best->inliers.size()) best = RobustPlane{refined, std::move(inliers)};
  return best;
}

std::optional<PlanePose> PoseFromScenePlane(const std::vector<Eigen::Vector3d>& scene_in_cam1,
                                            const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& bearing_matches,
                                            const PlanePoseOptions& options) {
  if (scene_in_cam1.size() < 3) return std::nullopt;
  std::vector<double> distances;
  for (const Eigen::Vector3d& point : scene_in_cam1) distances.push_back(point.norm());
  const double max_distance = options.plane_max_distance_ratio * Median(distances);
  const auto scene = FitPlaneRobustly(scene_in_cam1, max_distance);
  if (!scene || scene->inliers.size() < options.min_plane_inlier_ratio * scene_in_cam1.size()) return std::nullopt;
  // n^T X = d > 0 for the plane's points X in camera 1 (OpenCV's convention).
  const double signed_distance = -scene->plane.offset();
  const Eigen::Vector3d normal = signed_distance > 0 ? scene->plane.normal() : Eigen::Vector3d(-scene->plane.normal());
  const double distance = std::abs(signed_distance);
  if (distance <= max_distance) return std::nullopt;  // the camera in the plane

  NormalizedPlaneMatches on_planes;
  for (const auto& [bearing1, bearing2] : bearing_matches) on_planes.Add(bearing1, bearing2);
  if (on_planes.size() < std::max(4, options.min_matches)) return std::nullopt;
  cv::Mat inlier_mask;
  const cv::Mat H = cv::findHomography(on_planes.points1, on_planes.points2, cv::RANSAC,
                                       std::tan(options.max_error_rad), inlier_mask);
  if (H.empty()) return std::nullopt;
  const int inliers = cv::countNonZero(inlier_mask);
  if (inliers < options.min_matches) return std::nullopt;
  std::vector<cv::Mat> rotations, translations, normals;
  cv::decomposeHomographyMat(H, cv::Mat::eye(3, 3, CV_64F), rotations, translations, normals);
  std::optional<PlanePose> best;
  for (std::size_t k = 0; k < rotations.size(); ++k) {
    Eigen::Matrix3d R;
    Eigen::Vector3d t, n;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R(r, c) = rotations[k].at<double>(r, c);
      t[r] = translations[k].at<double>(r);
      n[r] = normals[k].at<double>(r);
    }
    const double angle_deg = std::acos(std::clamp(n.normalized().dot(normal), -1.0, 1.0)) * kRadToDeg;
    if (angle_deg > options.max_normal_angle_deg || (best && angle_deg >= best->normal_angle_deg)) continue;
    // The decomposition's translation is t / d: the scene's distance makes it metric.
    best = PlanePose{Rigid3d(Eigen::Quaterniond(R), t * distance), static_cast<std::size_t>(inliers), angle_deg};
  }
  return best;
}

}  // namespace uwsfm
