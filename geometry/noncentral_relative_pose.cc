#include "geometry/noncentral_relative_pose.h"

#include <cmath>

#include "geometry/relative_pose_refinement.h"

#include <opengv/relative_pose/NoncentralRelativeAdapter.hpp>
#include <opengv/relative_pose/methods.hpp>
#include <opengv/sac/Ransac.hpp>
#include <opengv/sac_problems/relative_pose/NoncentralRelativePoseSacProblem.hpp>

namespace uwsfm {

std::optional<NonCentralRelativePose> EstimateNonCentralRelativePose(const std::vector<Ray3d>& rays1,
                                                                     const std::vector<Ray3d>& rays2,
                                                                     const NonCentralRelativePoseOptions& options) {
  const std::size_t n = rays1.size();
  if (rays2.size() != n || static_cast<int>(n) < std::max(options.min_inliers, 17)) return std::nullopt;
  // Camera 1's rays are OpenGV's cameras 0..n-1, camera 2's n..2n-1: offsets at the origins.
  opengv::bearingVectors_t f1, f2;
  opengv::translations_t offsets;
  opengv::relative_pose::NoncentralRelativeAdapter::camCorrespondences_t cameras1, cameras2;
  for (std::size_t i = 0; i < n; ++i) {
    f1.push_back(rays1[i].direction);
    f2.push_back(rays2[i].direction);
    offsets.push_back(rays1[i].origin);
    cameras1.push_back(static_cast<int>(i));
    cameras2.push_back(static_cast<int>(n + i));
  }
  for (const Ray3d& ray : rays2) offsets.push_back(ray.origin);
  const opengv::rotations_t rotations(2 * n, Eigen::Matrix3d::Identity());
  opengv::relative_pose::NoncentralRelativeAdapter adapter(f1, f2, cameras1, cameras2, offsets, rotations);

  using Problem = opengv::sac_problems::relative_pose::NoncentralRelativePoseSacProblem;
  opengv::sac::Ransac<Problem> ransac;
  ransac.sac_model_ = std::make_shared<Problem>(adapter, Problem::SEVENTEENPT, /*asCentral=*/false, /*randomSeed=*/false);
  // As the central problem: the sum of the two observations' (1 - cos).
  ransac.threshold_ = 2.0 * (1.0 - std::cos(options.max_error_rad));
  ransac.max_iterations_ = options.max_iterations;
  ransac.probability_ = options.confidence;
  if (!ransac.computeModel() || static_cast<int>(ransac.inliers_.size()) < options.min_inliers) return std::nullopt;

  opengv::transformation_t cam1_from_cam2;
  std::vector<int> inliers;
  RefineRelativePose(adapter, ransac, n, &cam1_from_cam2, &inliers);
  if (static_cast<int>(inliers.size()) < options.min_inliers) return std::nullopt;
  const Eigen::Matrix3d R12 = cam1_from_cam2.leftCols<3>();
  const Eigen::Vector3d t12 = cam1_from_cam2.col(3);
  NonCentralRelativePose pose;
  pose.cam2_from_cam1 = Rigid3d(Eigen::Quaterniond(R12.transpose()), -(R12.transpose() * t12));
  pose.inliers = std::move(inliers);
  return pose;
}

}  // namespace uwsfm
