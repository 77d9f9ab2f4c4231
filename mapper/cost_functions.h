#pragma once

// Ceres cost functors: the reprojection error of a 3D point in a camera (every camera model,
// through the templated projection of core/camera_models.h, and through the camera's port
// where it has one: core/port_housing.h) and DESIGN.md's pose-prior term.

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera_models.h"
#include "core/port_housing.h"
#include "core/pose_error.h"
#include "core/pose_prior.h"
#include "mapper/pose_block_cost.h"
#include "pgo/drift_costs.h"
#include "pgo/navigation_drift.h"

namespace uwsfm {

// The pixel of a point in camera coordinates, through the port where the camera has one
// (housing null or NONE: the camera's own projection). The port's geometric parameters are
// housing->Params(), as constants.
template <typename Model, typename T>
bool ImgFromPointThroughPort(const T* params, const PortHousing* housing, const T* point_in_cam, T* pixel) {
  if (!housing || !housing->IsRefractive()) return ImgFromCam<Model>(params, point_in_cam, pixel);
  const std::array<double, kPortNumParams> port_value = housing->Params();
  T port[kPortNumParams];
  for (int i = 0; i < kPortNumParams; ++i) port[i] = T(port_value[i]);
  Eigen::Matrix<T, 3, 1> direction;
  if (!AirDirectionThroughPort(housing->type, port, housing->indices,
                               Eigen::Matrix<T, 3, 1>(point_in_cam[0], point_in_cam[1], point_in_cam[2]), &direction)) {
    return false;
  }
  return ImgFromCam<Model>(params, direction.data(), pixel);
}

// Parameter blocks: cam_from_world rotation as Eigen's quaternion coefficients (x, y, z, w:
// Rigid3d's storage, with ceres::EigenQuaternionManifold), its translation, the point, the
// camera parameters in COLMAP's order.
template <typename Model>
class ReprojectionCost {
 public:
  // `housing` (may be null) must outlive the cost: the adjusted reconstruction's camera's.
  ReprojectionCost(const Eigen::Vector2d& observed_px, const PortHousing* housing)
      : observed_px_(observed_px), housing_(housing) {}

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px, const PortHousing* housing = nullptr) {
    return new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 4, 3, 3, Model::kNumParams>(
        new ReprojectionCost(observed_px, housing));
  }
  // The same on one pose block, rotation then translation (pose_block_cost.h): the bundle
  // adjustment's form.
  static ceres::CostFunction* CreateOnPose(const Eigen::Vector2d& observed_px, const PortHousing* housing = nullptr) {
    return new ceres::AutoDiffCostFunction<OnPoseBlock<ReprojectionCost>, 2, 7, 3, Model::kNumParams>(
        new OnPoseBlock<ReprojectionCost>{ReprojectionCost(observed_px, housing)});
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* point, const T* params, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> cam_from_world_rotation(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> cam_from_world_translation(translation);
    const Eigen::Matrix<T, 3, 1> point_in_cam =
        cam_from_world_rotation * Eigen::Map<const Eigen::Matrix<T, 3, 1>>(point) + cam_from_world_translation;
    T pixel[2];
    if (!ImgFromPointThroughPort<Model>(params, housing_, point_in_cam.data(), pixel)) return false;  // behind
    residuals[0] = pixel[0] - T(observed_px_.x());
    residuals[1] = pixel[1] - T(observed_px_.y());
    return true;
  }

 private:
  const Eigen::Vector2d observed_px_;
  const PortHousing* housing_;
};

// The reprojection error through a port whose parameters are a block of their own (PortHousing::
// Params()' order), refined with the poses (BundleAdjustmentOptions::refine_housing); the
// indices are constants. Blocks: rotation, translation, point, camera parameters, port.
template <typename Model>
class PortReprojectionCost {
 public:
  PortReprojectionCost(const Eigen::Vector2d& observed_px, PortType type, const RefractiveIndices& indices)
      : observed_px_(observed_px), type_(type), indices_(indices) {}

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px, const PortHousing& housing) {
    return new ceres::AutoDiffCostFunction<PortReprojectionCost, 2, 4, 3, 3, Model::kNumParams, kPortNumParams>(
        new PortReprojectionCost(observed_px, housing.type, housing.indices));
  }
  // The same on one pose block (ReprojectionCost::CreateOnPose).
  static ceres::CostFunction* CreateOnPose(const Eigen::Vector2d& observed_px, const PortHousing& housing) {
    return new ceres::AutoDiffCostFunction<OnPoseBlock<PortReprojectionCost>, 2, 7, 3, Model::kNumParams, kPortNumParams>(
        new OnPoseBlock<PortReprojectionCost>{PortReprojectionCost(observed_px, housing.type, housing.indices)});
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* point, const T* params, const T* port,
                  T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> cam_from_world_rotation(rotation);
    const Eigen::Matrix<T, 3, 1> point_in_cam = cam_from_world_rotation * Eigen::Map<const Eigen::Matrix<T, 3, 1>>(point) +
                                                Eigen::Map<const Eigen::Matrix<T, 3, 1>>(translation);
    Eigen::Matrix<T, 3, 1> direction;
    if (!AirDirectionThroughPort(type_, port, indices_, point_in_cam, &direction)) return false;
    T pixel[2];
    if (!ImgFromCam<Model>(params, direction.data(), pixel)) return false;
    residuals[0] = pixel[0] - T(observed_px_.x());
    residuals[1] = pixel[1] - T(observed_px_.y());
    return true;
  }

 private:
  const Eigen::Vector2d observed_px_;
  const PortType type_;
  const RefractiveIndices indices_;
};

// A refined port's block: a flat port's normal on the unit sphere and its distance free, a
// dome's centre free; the glass thickness (and a dome's radius) held.
inline ceres::Manifold* PortManifold(PortType type) {
  if (type == PortType::kFlat) {
    return new ceres::ProductManifold<ceres::SphereManifold<3>, ceres::SubsetManifold>(ceres::SphereManifold<3>(),
                                                                                       ceres::SubsetManifold(2, {1}));
  }
  return new ceres::SubsetManifold(kPortNumParams, {3, 4});
}

// The pixel of a point in the camera (through its port where it has one), and where asked its
// 2x3 derivative with respect to that point: automatic differentiation through the camera model
// (and the port) only, 3 derivative dimensions.
template <typename Model>
bool ImgFromCamWithJacobian(const double* params, const PortHousing* housing, const Eigen::Vector3d& point_in_cam,
                            Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 3, Eigen::RowMajor>* jacobian) {
  if (!jacobian) return ImgFromPointThroughPort<Model>(params, housing, point_in_cam.data(), pixel->data());
  using Jet = ceres::Jet<double, 3>;
  const Jet point[3] = {Jet(point_in_cam.x(), 0), Jet(point_in_cam.y(), 1), Jet(point_in_cam.z(), 2)};
  Jet jet_params[Model::kNumParams];
  for (int i = 0; i < Model::kNumParams; ++i) jet_params[i] = Jet(params[i]);
  Jet jet_pixel[2];
  if (!ImgFromPointThroughPort<Model>(jet_params, housing, point, jet_pixel)) return false;
  *pixel = Eigen::Vector2d(jet_pixel[0].a, jet_pixel[1].a);
  jacobian->row(0) = jet_pixel[0].v.transpose();
  jacobian->row(1) = jet_pixel[1].v.transpose();
  return true;
}

// Eigen's q * X for quaternion coefficients (x, y, z, w) = (v, w), X + 2w (v x X) + 2 v x (v x X),
// and its derivatives with respect to X (the rotation matrix, for a unit q) and to the
// coefficients: the expression autodiff differentiated.
inline Eigen::Matrix3d CrossMatrix(const Eigen::Vector3d& a) {
  Eigen::Matrix3d cross;
  cross << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return cross;
}
inline Eigen::Vector3d RotatePoint(const double* rotation, const Eigen::Vector3d& point) {
  const Eigen::Map<const Eigen::Vector3d> v(rotation);
  const Eigen::Vector3d v_x_point = v.cross(point);
  return point + 2 * rotation[3] * v_x_point + 2 * v.cross(v_x_point);
}
inline Eigen::Matrix3d RotatePointByPoint(const double* rotation) {
  const Eigen::Matrix3d v_cross = CrossMatrix(Eigen::Map<const Eigen::Vector3d>(rotation));
  return Eigen::Matrix3d::Identity() + 2 * rotation[3] * v_cross + 2 * v_cross * v_cross;
}
inline Eigen::Matrix<double, 3, 4> RotatePointByRotation(const double* rotation, const Eigen::Vector3d& point) {
  const Eigen::Map<const Eigen::Vector3d> v(rotation);
  Eigen::Matrix<double, 3, 4> jacobian;
  jacobian.leftCols<3>() = -2 * rotation[3] * CrossMatrix(point) +
                           2 * (v * point.transpose() + v.dot(point) * Eigen::Matrix3d::Identity() -
                                2 * point * v.transpose());
  jacobian.col(3) = 2 * v.cross(point);
  return jacobian;
}

// The reprojection error with the intrinsics held fixed (the usual case), its Jacobians by the
// chain rule: the camera model's derivative (above) times the point's with respect to the
// rotation, the translation and the 3D point. ReprojectionCost's values and derivatives at a
// fraction of its autodiff's cost, which carried 10 derivative dimensions through the rotation
// and the distortion (residuals and Jacobians were 62% of a local adjustment's time). It holds
// only its observation and a pointer to the intrinsics, which must outlive it (they are the
// adjusted reconstruction's camera): one object per observation of a global adjustment.
// Its pose is one block, rotation then translation (pose_block_cost.h), as the bundle adjustment
// adds it.
template <typename Model>
class FixedCameraReprojectionCost : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  FixedCameraReprojectionCost(const Eigen::Vector2d& observed_px, const double* params,
                              const PortHousing* housing = nullptr)
      : observed_px_(observed_px), params_(params), housing_(housing) {}

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px, const double* params,
                                     const PortHousing* housing = nullptr) {
    return new FixedCameraReprojectionCost(observed_px, params, housing);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* rotation = parameters[0];
    const Eigen::Map<const Eigen::Vector3d> point(parameters[1]);
    const Eigen::Vector3d point_in_cam = RotatePoint(rotation, point) + Eigen::Map<const Eigen::Vector3d>(rotation + 4);
    Eigen::Vector2d pixel;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> by_point_in_cam;
    if (!ImgFromCamWithJacobian<Model>(params_, housing_, point_in_cam, &pixel, jacobians ? &by_point_in_cam : nullptr)) {
      return false;  // behind the camera
    }
    Eigen::Map<Eigen::Vector2d>{residuals} = pixel - observed_px_;
    if (jacobians) {
      using Jacobian7 = Eigen::Matrix<double, 2, 7, Eigen::RowMajor>;
      using Jacobian3 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
      if (jacobians[0]) {
        Eigen::Map<Jacobian7> by_pose{jacobians[0]};
        by_pose.leftCols<4>() = by_point_in_cam * RotatePointByRotation(rotation, point);
        by_pose.rightCols<3>() = by_point_in_cam;
      }
      if (jacobians[1]) Eigen::Map<Jacobian3>{jacobians[1]} = by_point_in_cam * RotatePointByPoint(rotation);
    }
    return true;
  }

 private:
  const Eigen::Vector2d observed_px_;
  const double* params_;
  const PortHousing* housing_;
};

// The same with the pose held too (an image held constant in a local bundle adjustment): the
// point is the only parameter block.
template <typename Model>
class FixedPoseReprojectionCost : public ceres::SizedCostFunction<2, 3> {
 public:
  FixedPoseReprojectionCost(const Eigen::Vector2d& observed_px, const Rigid3d& cam_from_world, const double* params,
                            const PortHousing* housing = nullptr)
      : observed_px_(observed_px),
        rotation_(RotatePointByPoint(cam_from_world.rotation.coeffs().data())),
        translation_(cam_from_world.translation),
        params_(params),
        housing_(housing) {}

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px, const Rigid3d& cam_from_world,
                                     const double* params, const PortHousing* housing = nullptr) {
    return new FixedPoseReprojectionCost(observed_px, cam_from_world, params, housing);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Vector3d point_in_cam = rotation_ * Eigen::Map<const Eigen::Vector3d>(parameters[0]) + translation_;
    const bool derivatives = jacobians && jacobians[0];
    Eigen::Vector2d pixel;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> by_point_in_cam;
    if (!ImgFromCamWithJacobian<Model>(params_, housing_, point_in_cam, &pixel, derivatives ? &by_point_in_cam : nullptr)) {
      return false;
    }
    Eigen::Map<Eigen::Vector2d>{residuals} = pixel - observed_px_;
    if (derivatives) Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>{jacobians[0]} = by_point_in_cam * rotation_;
    return true;
  }

 private:
  const Eigen::Vector2d observed_px_;
  const Eigen::Matrix3d rotation_;
  const Eigen::Vector3d translation_;
  const double* params_;
  const PortHousing* housing_;
};

// S d(T, T'), with d of core/pose_error.h.
template <typename T>
void WhitenedPriorError(const Eigen::Quaternion<T>& q, const Eigen::Matrix<T, 3, 1>& t, const Eigen::Quaternion<T>& q_prior,
                        const Eigen::Matrix<T, 3, 1>& t_prior, const Matrix6d& sqrt_information, T* residuals) {
  Eigen::Map<Eigen::Matrix<T, 6, 1>> weighted(residuals);
  weighted = sqrt_information.cast<T>() * PoseError<T>(q, t, q_prior, t_prior);
}

// || S d(T, T') ||^2 with S the square-root information of the prior's covariance.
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
    WhitenedPriorError<T>(q, t, prior_.rotation.cast<T>(), prior_.translation.cast<T>(), sqrt_information_, residuals);
    return true;
  }

 private:
  const Rigid3d prior_;
  const Matrix6d sqrt_information_;
};

// The same with the camera's mounting on the vehicle (body_from_camera, one block shared by all
// images) refined: the prior is T' = inverse(body_from_camera) * body_from_world, with the
// navigation's body_from_world fixed and the mounting a parameter.
class RigPosePriorCost {
 public:
  RigPosePriorCost(const Rigid3d& body_from_world, const Matrix6d& covariance)
      : body_from_world_(body_from_world), sqrt_information_(SqrtInformation(covariance)) {}

  static ceres::CostFunction* Create(const Rigid3d& body_from_world, const Matrix6d& covariance) {
    return new ceres::AutoDiffCostFunction<RigPosePriorCost, 6, 4, 3, 4, 3>(
        new RigPosePriorCost(body_from_world, covariance));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* body_from_camera_rotation,
                  const T* body_from_camera_translation, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation), q_rig(body_from_camera_rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation), t_rig(body_from_camera_translation);
    // inverse(rig) * body_from_world: rotation q_rig^-1 q_bw, translation q_rig^-1 (t_bw - t_rig).
    const Eigen::Quaternion<T> q_prior = q_rig.conjugate() * body_from_world_.rotation.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_prior = q_rig.conjugate() * (body_from_world_.translation.cast<T>() - t_rig);
    WhitenedPriorError<T>(q, t, q_prior, t_prior, sqrt_information_, residuals);
    return true;
  }

 private:
  const Rigid3d body_from_world_;
  const Matrix6d sqrt_information_;
};

// The pose prior of PosePriorCost less the navigation's drift at the image, with the white
// covariance of the prior (navigation_drift.h's WhiteCovariance).
class PosePriorDriftCost {
 public:
  PosePriorDriftCost(const Rigid3d& prior, const Matrix6d& covariance, const DriftKnots::Place& place)
      : prior_(prior), sqrt_information_(SqrtInformation(covariance)), place_(place) {}

  static ceres::CostFunction* Create(const Rigid3d& prior, const Matrix6d& covariance, const DriftKnots::Place& place) {
    return new ceres::AutoDiffCostFunction<PosePriorDriftCost, 6, 4, 3, 2, 2, 2>(
        new PosePriorDriftCost(prior, covariance, place));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* knot_a, const T* knot_b, const T* dead_reckoning,
                  T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const auto [q_prior, t_prior] = PriorWithoutDrift<T>(prior_, knot_a, knot_b, dead_reckoning, place_);
    WhitenedPriorError<T>(q, t, q_prior, t_prior, sqrt_information_, residuals);
    return true;
  }

 private:
  const Rigid3d prior_;
  const Matrix6d sqrt_information_;
  const DriftKnots::Place place_;
};

// The same with the camera's mounting refined (RigPosePriorCost's prior, less the drift).
class RigPosePriorDriftCost {
 public:
  RigPosePriorDriftCost(const Rigid3d& body_from_world, const Matrix6d& covariance, const DriftKnots::Place& place)
      : body_from_world_(body_from_world), sqrt_information_(SqrtInformation(covariance)), place_(place) {}

  static ceres::CostFunction* Create(const Rigid3d& body_from_world, const Matrix6d& covariance,
                                     const DriftKnots::Place& place) {
    return new ceres::AutoDiffCostFunction<RigPosePriorDriftCost, 6, 4, 3, 4, 3, 2, 2, 2>(
        new RigPosePriorDriftCost(body_from_world, covariance, place));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* body_from_camera_rotation,
                  const T* body_from_camera_translation, const T* knot_a, const T* knot_b, const T* dead_reckoning,
                  T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation), q_rig(body_from_camera_rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation), t_rig(body_from_camera_translation);
    const Eigen::Quaternion<T> q_prior = q_rig.conjugate() * body_from_world_.rotation.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_prior = q_rig.conjugate() * (body_from_world_.translation.cast<T>() - t_rig);
    WhitenedPriorError<T>(q, t, q_prior, WithoutDrift<T>(q_prior, t_prior, knot_a, knot_b, dead_reckoning, place_),
                          sqrt_information_, residuals);
    return true;
  }

 private:
  const Rigid3d body_from_world_;
  const Matrix6d sqrt_information_;
  const DriftKnots::Place place_;
};

// The height of a camera above a point it sees near its nadir, against the altimeter:
// (c_z - X_z - a - d) / std with c = -R^T t. An image's n nadir points together measure its
// altitude: the caller gives std = altitude std * sqrt(n), so that they weigh like one reading,
// and each point's d = its height above their mean when the problem was built. The n terms then
// sum to n (mean height - a)^2 plus the change of the relief under the cone since then; without
// d they would also penalize the relief itself and shrink the model by its spread v over a^2
// (0.75% for the rough floor of the flat-port survey at 3 m, where the refraction turns a scale
// error into a shape error). A second residual, always zero, gives it the reprojection terms'
// two rows: Ceres' Schur eliminator is then its <2, 3, ...> specialization, not the generic
// one, and the global adjustment's linear solver a fifth to a third faster (4.1-4.8 s -> 3.3 s
// on `easy`).
class AltitudeCost {
 public:
  AltitudeCost(double altitude_m, double relief_m, double std_m)
      : altitude_m_(altitude_m), relief_m_(relief_m), std_m_(std_m) {}

  static ceres::CostFunction* Create(double altitude_m, double relief_m, double std_m) {
    return new ceres::AutoDiffCostFunction<AltitudeCost, 2, 4, 3, 3>(new AltitudeCost(altitude_m, relief_m, std_m));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* point, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const Eigen::Matrix<T, 3, 1> centre = -(q.conjugate() * t);
    residual[0] = (centre.z() - point[2] - T(altitude_m_ + relief_m_)) / T(std_m_);
    residual[1] = T(0.0);  // the Schur eliminator's row size (above)
    return true;
  }

 private:
  const double altitude_m_, relief_m_, std_m_;
};

// A camera's focal length(s) against what EXIF said (or a guess): (f - f0) / std per focal
// parameter of its model. It keeps the focal length of an uncalibrated camera where the images
// see it (many views, wide angles) and holds it where they cannot (forward motion, few images,
// where the focal length and the depths trade off against each other). Linear: an analytic
// Jacobian over the camera's whole parameter block.
class FocalLengthPriorCost : public ceres::CostFunction {
 public:
  FocalLengthPriorCost(std::vector<int> focal_indices, int num_params, double focal_length_px, double std_px)
      : focal_indices_(std::move(focal_indices)), num_params_(num_params), focal_length_px_(focal_length_px),
        std_px_(std_px) {
    set_num_residuals(static_cast<int>(focal_indices_.size()));
    mutable_parameter_block_sizes()->push_back(num_params);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    for (std::size_t r = 0; r < focal_indices_.size(); ++r) {
      residuals[r] = (parameters[0][focal_indices_[r]] - focal_length_px_) / std_px_;
    }
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + focal_indices_.size() * num_params_, 0.0);
      for (std::size_t r = 0; r < focal_indices_.size(); ++r) {
        jacobians[0][r * num_params_ + focal_indices_[r]] = 1.0 / std_px_;
      }
    }
    return true;
  }

 private:
  const std::vector<int> focal_indices_;
  const int num_params_;
  const double focal_length_px_, std_px_;
};

}  // namespace uwsfm
