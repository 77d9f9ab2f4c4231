#pragma once

#include <map>
#include <optional>

#include <Eigen/Core>

#include "core/rigid3.h"
#include "core/types.h"

namespace uwsfm {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// A camera's prior pose from navigation, with its uncertainty.
//
// The error of a pose T = cam_from_world against its prior T' is DESIGN.md's 6-vector
//   d(T, T') = [2 * vec(q_rel) ; t_rel]  of  T_rel = T' * inverse(T)  (prior-camera from camera),
// i.e. the small rotation (radians, about the prior camera's axes) and the camera-centre
// offset R' * (c - c') (metres, along the prior camera's axes). `covariance` is the 6x6
// covariance of that vector.
//
// Position-only priors (navigation without attitude) hold an identity rotation and infinite
// rotation variance: d's rotation part then carries no information, and with R' = I its
// translation part is the centre offset c - c' along the world axes, so one residual serves both.
struct PosePrior {
  Rigid3d cam_from_world;
  Matrix6d covariance = Matrix6d::Identity();
  // The camera's height above the seafloor (m, along the world's up axis) from the vehicle's
  // altimeter (DVL), where the navigation has one: a metric measurement independent of the
  // position fixes, which holds a model's scale far better than metre-level fixes can.
  std::optional<double> altitude_m;
  double altitude_std_m = 0.1;
  // When the navigation took it (s), where nav.csv has times: the order along the track in which
  // a drifting navigation's errors are correlated (without times, the images' id order).
  std::optional<double> time_s;
  // An absolute position fix (USBL, GPS): its error is independent of the navigation's drift.
  bool fix = false;

  bool HasRotation() const { return std::isfinite(covariance(0, 0)); }
  Eigen::Vector3d CentreInWorld() const { return cam_from_world.InverseTranslation(); }
  // The centre's covariance along the world's axes (the translation block is along the camera's).
  Eigen::Matrix3d CentreCovarianceInWorld() const {
    const Eigen::Matrix3d prior_from_world = cam_from_world.rotation.toRotationMatrix();
    return prior_from_world.transpose() * covariance.bottomRightCorner<3, 3>() * prior_from_world;
  }
};

// Whether there are priors and none has an attitude: position fixes alone (EXIF GPS).
bool PositionFixesOnly(const std::map<image_t, PosePrior>& priors);

// How far a pose's centre is from its prior's, in the prior's standard deviations: the largest
// over the prior's axes (an axis of infinite variance counts 0, one of zero variance infinity
// unless the offset is 0; NaN where the pose is).
double CentreOffsetStds(const Rigid3d& cam_from_world, const PosePrior& prior);

// Whether a pose lies within `stds` standard deviations of its prior: the centre along each of
// the prior's axes, and the rotation where the prior has one.
bool AgreesWithPrior(const Rigid3d& cam_from_world, const PosePrior& prior, double stds);

// d(T, T') as defined above.
Vector6d PosePriorError(const Rigid3d& cam_from_world, const Rigid3d& prior_cam_from_world);

// Upper-triangular S with S^T S = inverse(covariance), so that ||S d||^2 is the Mahalanobis
// cost. Rows and columns with infinite variance get zero weight.
Matrix6d SqrtInformation(const Matrix6d& covariance);

}  // namespace uwsfm
