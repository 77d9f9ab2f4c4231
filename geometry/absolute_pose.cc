#include "geometry/absolute_pose.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry/local_optimization.h"

#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/NoncentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/methods.hpp>
#include <opengv/sac/Ransac.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>

namespace uwsfm {
namespace {

using Problem = opengv::sac_problems::absolute_pose::AbsolutePoseSacProblem;

// RANSAC with the minimal solver (seeded: deterministic), then a non-linear refinement on the
// inliers and their re-selection, for a central or a non-central adapter alike.
std::optional<AbsolutePose> RansacAndRefine(opengv::absolute_pose::AbsoluteAdapterBase& adapter,
                                            Problem::algorithm_t solver, std::size_t num_points,
                                            const AbsolutePoseOptions& options) {
  opengv::sac::Ransac<Problem> ransac;
  ransac.sac_model_ = std::make_shared<Problem>(adapter, solver, /*randomSeed=*/false);
  // OpenGV scores a 2D-3D match by its one observation's 1 - cos against the projected point.
  ransac.threshold_ = 1.0 - std::cos(options.max_error_rad);
  ransac.max_iterations_ = options.max_iterations;
  ransac.probability_ = options.confidence;
  if (!ransac.computeModel() || static_cast<int>(ransac.inliers_.size()) < options.min_inliers) return std::nullopt;

  // OpenGV returns [R t] with R the camera's orientation in the world and t its centre.
  opengv::transformation_t world_from_cam = ransac.model_coefficients_;
  std::vector<int> inliers = ransac.inliers_;
  std::vector<int> all(num_points);
  std::iota(all.begin(), all.end(), 0);
  LocallyOptimize(
      &world_from_cam, &inliers, 3,
      [&](const opengv::transformation_t& model, const std::vector<int>& indices) {
        adapter.sett(model.col(3));
        adapter.setR(model.leftCols<3>());
        return opengv::absolute_pose::optimize_nonlinear(adapter, indices);
      },
      [&](const opengv::transformation_t& model) {
        std::vector<double> distances;
        ransac.sac_model_->getSelectedDistancesToModel(model, all, distances);
        return IndicesBelow(distances, ransac.threshold_);
      });
  if (static_cast<int>(inliers.size()) < options.min_inliers || inliers.size() < options.min_inlier_ratio * num_points) {
    return std::nullopt;
  }
  const Eigen::Matrix3d R = world_from_cam.leftCols<3>();
  const Eigen::Vector3d centre = world_from_cam.col(3);
  AbsolutePose pose;
  pose.cam_from_world = Rigid3d(Eigen::Quaterniond(R.transpose()), -(R.transpose() * centre));
  pose.inliers = std::move(inliers);
  return pose;
}

}  // namespace

std::optional<AbsolutePose> EstimateAbsolutePose(const std::vector<Eigen::Vector3d>& bearings,
                                                 const std::vector<Eigen::Vector3d>& points,
                                                 const AbsolutePoseOptions& options) {
  if (bearings.size() != points.size() || static_cast<int>(points.size()) < std::max(options.min_inliers, 4)) {
    return std::nullopt;
  }
  const opengv::bearingVectors_t f(bearings.begin(), bearings.end());
  const opengv::points_t p(points.begin(), points.end());
  opengv::absolute_pose::CentralAbsoluteAdapter adapter(f, p);
  return RansacAndRefine(adapter, Problem::KNEIP, points.size(), options);
}

std::optional<AbsolutePose> EstimateNonCentralAbsolutePose(const std::vector<Ray3d>& rays,
                                                           const std::vector<Eigen::Vector3d>& points,
                                                           const AbsolutePoseOptions& options) {
  if (rays.size() != points.size() || static_cast<int>(points.size()) < std::max(options.min_inliers, 4)) {
    return std::nullopt;
  }
  // Each ray is a "camera" of OpenGV's generalized camera: offset at its origin, unrotated.
  opengv::bearingVectors_t f;
  opengv::translations_t offsets;
  opengv::absolute_pose::NoncentralAbsoluteAdapter::camCorrespondences_t correspondences;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    f.push_back(rays[i].direction);
    offsets.push_back(rays[i].origin);
    correspondences.push_back(static_cast<int>(i));
  }
  const opengv::rotations_t rotations(rays.size(), Eigen::Matrix3d::Identity());
  const opengv::points_t p(points.begin(), points.end());
  opengv::absolute_pose::NoncentralAbsoluteAdapter adapter(f, correspondences, p, offsets, rotations);
  return RansacAndRefine(adapter, Problem::GP3P, points.size(), options);
}

std::optional<AbsolutePose> EstimateAbsolutePoseFromRays(const std::vector<Ray3d>& rays,
                                                         const std::vector<Eigen::Vector3d>& points,
                                                         const AbsolutePoseOptions& options) {
  const bool central = std::all_of(rays.begin(), rays.end(), [](const Ray3d& ray) { return ray.origin.isZero(0); });
  if (!central) return EstimateNonCentralAbsolutePose(rays, points, options);
  std::vector<Eigen::Vector3d> bearings;
  bearings.reserve(rays.size());
  for (const Ray3d& ray : rays) bearings.push_back(ray.direction);
  return EstimateAbsolutePose(bearings, points, options);
}

}  // namespace uwsfm
