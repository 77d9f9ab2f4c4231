#pragma once

// Ceres cost functors: the reprojection error of a 3D point in a camera (every camera model,
// through the templated projection of core/camera_models.h) and DESIGN.md's pose-prior term.

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera_models.h"
#include "core/pose_prior.h"

namespace uwsfm {

// Parameter blocks: cam_from_world rotation as Eigen's quaternion coefficients (x, y, z, w:
// Rigid3d's storage, with ceres::EigenQuaternionManifold), its translation, the point, the
// camera parameters in COLMAP's order.
template <typename Model>
class ReprojectionCost {
 public:
  explicit ReprojectionCost(const Eigen::Vector2d& observed_px) : observed_px_(observed_px) {}

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px) {
    return new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 4, 3, 3, Model::kNumParams>(
        new ReprojectionCost(observed_px));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* point, const T* params, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> cam_from_world_rotation(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> cam_from_world_translation(translation);
    const Eigen::Matrix<T, 3, 1> point_in_cam =
        cam_from_world_rotation * Eigen::Map<const Eigen::Matrix<T, 3, 1>>(point) + cam_from_world_translation;
    T pixel[2];
    if (!ImgFromCam<Model>(params, point_in_cam.data(), pixel)) return false;  // behind the camera
    residuals[0] = pixel[0] - T(observed_px_.x());
    residuals[1] = pixel[1] - T(observed_px_.y());
    return true;
  }

 private:
  const Eigen::Vector2d observed_px_;
};

// The same with the intrinsics held fixed (the usual case): they are not a parameter block, so
// the derivatives carry 10 dimensions instead of 10 + the model's parameters.
template <typename Model>
class FixedCameraReprojectionCost {
 public:
  FixedCameraReprojectionCost(const Eigen::Vector2d& observed_px, const double* params)
      : observed_px_(observed_px), params_(params, params + Model::kNumParams) {}

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px, const double* params) {
    return new ceres::AutoDiffCostFunction<FixedCameraReprojectionCost, 2, 4, 3, 3>(
        new FixedCameraReprojectionCost(observed_px, params));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* point, T* residuals) const {
    T params[Model::kNumParams];
    for (int i = 0; i < Model::kNumParams; ++i) params[i] = T(params_[i]);
    return ReprojectionCost<Model>(observed_px_)(rotation, translation, point, params, residuals);
  }

 private:
  const Eigen::Vector2d observed_px_;
  const std::vector<double> params_;
};

// || S d(T, T') ||^2 with d(T, T') = [2 vec(q_rel); t_rel], T_rel = T' * inverse(T) and S the
// square-root information of the prior's covariance (core/pose_prior.h).
class PosePriorCost {
 public:
  explicit PosePriorCost(const PosePrior& prior) : prior_(prior.cam_from_world), sqrt_information_(SqrtInformation(prior.covariance)) {}

  static ceres::CostFunction* Create(const PosePrior& prior) {
    return new ceres::AutoDiffCostFunction<PosePriorCost, 6, 4, 3>(new PosePriorCost(prior));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const Eigen::Quaternion<T> q_prior = prior_.rotation.cast<T>();
    Eigen::Quaternion<T> q_rel = q_prior * q.conjugate();
    if (q_rel.w() < T(0)) q_rel.coeffs() = -q_rel.coeffs();  // q and -q: the same rotation
    const Eigen::Matrix<T, 3, 1> t_rel = prior_.translation.cast<T>() - q_rel * t;
    Eigen::Matrix<T, 6, 1> error;
    error.template head<3>() = T(2) * q_rel.vec();
    error.template tail<3>() = t_rel;
    Eigen::Map<Eigen::Matrix<T, 6, 1>> weighted(residuals);
    weighted = sqrt_information_.cast<T>() * error;
    return true;
  }

 private:
  const Rigid3d prior_;
  const Matrix6d sqrt_information_;
};

}  // namespace uwsfm
