#include "geometry/two_view.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/median.h"
#include "geometry/normalized_plane.h"
#include "geometry/relative_pose_refinement.h"

#include <opencv2/calib3d.hpp>
#include <opengv/relative_pose/CentralRelativeAdapter.hpp>
#include <opengv/relative_pose/methods.hpp>
#include <opengv/sac/Ransac.hpp>
#include <opengv/sac_problems/relative_pose/CentralRelativePoseSacProblem.hpp>

namespace uwsfm {
namespace {


// The pinhole part of a camera: focal lengths and principal point.
Eigen::Matrix3d PinholeMatrix(const Camera& camera) {
  return VisitCameraModel(camera.model_id, [&](auto model) {
    using Model = decltype(model);
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    K(0, 0) = camera.params[Model::kFxIdx];
    K(1, 1) = camera.params[Model::kFyIdx];
    K(0, 2) = camera.params[Model::kCxIdx];
    K(1, 2) = camera.params[Model::kCyIdx];
    return K;
  });
}

// Angle (rad) at which two rays from centres 0 and c meet at the point they triangulate to.
double TriangulationAngle(const Eigen::Vector3d& f1, const Eigen::Vector3d& f2_in_1, const Eigen::Vector3d& c2_in_1) {
  // Midpoint triangulation: closest points of the two rays.
  const double a = f1.dot(f1), b = f1.dot(f2_in_1), c = f2_in_1.dot(f2_in_1);
  const double d = f1.dot(c2_in_1), e = f2_in_1.dot(c2_in_1);
  const double denominator = a * c - b * b;
  if (std::abs(denominator) < 1e-12) return 0.0;
  const double s = (c * d - b * e) / denominator;
  const Eigen::Vector3d point = s * f1;
  const Eigen::Vector3d ray1 = point, ray2 = point - c2_in_1;
  return std::acos(std::clamp(ray1.normalized().dot(ray2.normalized()), -1.0, 1.0));
}

}  // namespace

TwoViewGeometry EstimateTwoViewGeometry(const Camera& camera1, const FeatureKeypoints& keypoints1,
                                        const Camera& camera2, const FeatureKeypoints& keypoints2,
                                        const FeatureMatches& matches, const TwoViewOptions& options) {
  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kDegenerate;
  opengv::bearingVectors_t bearings1, bearings2;
  FeatureMatches usable;
  for (const FeatureMatch& match : matches) {
    const FeatureKeypoint& k1 = keypoints1.at(match.point2D_idx1);
    const FeatureKeypoint& k2 = keypoints2.at(match.point2D_idx2);
    // Behind a port, the rays' directions in water as a central camera's bearings: their origins
    // lie within centimetres of the centre, a small fraction of the error RANSAC allows at
    // metres' range, and the bundle adjustment projects through the port.
    const auto f1 = camera1.RayFromImg(Eigen::Vector2d(k1.x, k1.y));
    const auto f2 = camera2.RayFromImg(Eigen::Vector2d(k2.x, k2.y));
    if (!f1 || !f2) continue;
    bearings1.push_back(f1->direction);
    bearings2.push_back(f2->direction);
    usable.push_back(match);
  }
  if (static_cast<int>(usable.size()) < std::max(options.min_inliers, 5)) return geometry;

  const double focal = 0.5 * (camera1.MeanFocalLength() + camera2.MeanFocalLength());
  const double max_angle = std::atan(options.max_error_px / focal);

  // OpenGV's relative pose maps camera 2 into camera 1: f1 ~ R f2 + t (cam1_from_cam2).
  opengv::relative_pose::CentralRelativeAdapter adapter(bearings1, bearings2);
  using Problem = opengv::sac_problems::relative_pose::CentralRelativePoseSacProblem;
  opengv::sac::Ransac<Problem> ransac;
  ransac.sac_model_ = std::make_shared<Problem>(adapter, Problem::NISTER, /*randomSeed=*/false);
  // OpenGV scores a match by the sum of its two observations' (1 - cos) against the point it
  // triangulates to: twice one observation's, so that each may be max_error_px from it.
  ransac.threshold_ = 2.0 * (1.0 - std::cos(max_angle));
  ransac.max_iterations_ = options.max_iterations;
  ransac.probability_ = options.confidence;
  if (!ransac.computeModel() || static_cast<int>(ransac.inliers_.size()) < options.min_inliers) return geometry;

  opengv::transformation_t cam1_from_cam2;
  std::vector<int> inliers;
  RefineRelativePose(adapter, ransac, usable.size(), &cam1_from_cam2, &inliers);
  if (static_cast<int>(inliers.size()) < options.min_inliers ||
      inliers.size() < options.min_inlier_ratio * usable.size()) {
    return geometry;
  }

  const Eigen::Matrix3d R12 = cam1_from_cam2.leftCols<3>();
  const Eigen::Vector3d t12 = cam1_from_cam2.col(3).normalized();
  geometry.cam2_from_cam1 = Rigid3d(Eigen::Quaterniond(R12.transpose()), -(R12.transpose() * t12));
  geometry.E = EssentialMatrix(geometry.cam2_from_cam1);
  const Eigen::Matrix3d K1 = PinholeMatrix(camera1), K2 = PinholeMatrix(camera2);
  geometry.F = K2.inverse().transpose() * geometry.E * K1.inverse();
  for (const int i : inliers) geometry.inlier_matches.push_back(usable[i]);

  // Homography on the normalized image plane of the inliers' bearings in front of both cameras.
  NormalizedPlaneMatches on_planes;
  for (const int i : inliers) on_planes.Add(bearings1[i], bearings2[i]);
  int homography_inliers = 0;
  if (on_planes.size() >= 4) {
    cv::Mat inlier_mask;
    const cv::Mat H = cv::findHomography(on_planes.points1, on_planes.points2, cv::RANSAC, std::tan(max_angle),
                                         inlier_mask, options.max_iterations, options.confidence);
    if (!H.empty()) {
      homography_inliers = cv::countNonZero(inlier_mask);
      Eigen::Matrix3d H_normalized;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) H_normalized(r, c) = H.at<double>(r, c);
      }
      geometry.H = K2 * H_normalized * K1.inverse();
    }
  }

  geometry.config = TwoViewGeometry::kCalibrated;
  if (homography_inliers >= options.planar_inlier_ratio * inliers.size()) {
    // A plane or a pure rotation: tell them apart by the parallax.
    std::vector<double> angles;
    const Eigen::Vector3d c2_in_1 = cam1_from_cam2.col(3).normalized();
    for (const int i : inliers) angles.push_back(TriangulationAngle(bearings1[i], R12 * bearings2[i], c2_in_1));
    const double median_deg = Median(angles) * kRadToDeg;
    geometry.config = median_deg < options.min_parallax_deg ? TwoViewGeometry::kPanoramic : TwoViewGeometry::kPlanar;
  }
  return geometry;
}

}  // namespace uwsfm
