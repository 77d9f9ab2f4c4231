#include "io/camera_prior.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angles.h"
namespace uwsfm {
namespace {

void SetAltitude(double altitude_m, const CameraPriorOptions& options, PosePrior* prior) {
  prior->altitude_m = altitude_m;
  prior->altitude_std_m = std::max(options.min_altitude_std_m, options.altitude_std_fraction * altitude_m);
}

}  // namespace

PosePrior CameraPriorFromNav(const NavRecord& record, const Rigid3d& body_from_camera,
                             const CameraPriorOptions& options) {
  const Eigen::Vector3d position_std = record.position_std_m.value_or(options.default_position_std_m);
  const Eigen::Matrix3d position_covariance = position_std.cwiseAbs2().asDiagonal();
  PosePrior prior;
  prior.time_s = record.time_s;
  prior.fix = record.fix;
  if (!record.yaw_pitch_roll_deg) {
    // Position-only: identity rotation, infinite rotation variance (PosePrior explains why).
    const Eigen::Vector3d centre = record.position_world;
    prior.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), -centre);
    prior.covariance.setZero();
    prior.covariance.topLeftCorner<3, 3>().diagonal().setConstant(std::numeric_limits<double>::infinity());
    prior.covariance.bottomRightCorner<3, 3>() =
        position_covariance + body_from_camera.translation.squaredNorm() * Eigen::Matrix3d::Identity();
    if (record.altitude_m) SetAltitude(*record.altitude_m, options, &prior);
    return prior;
  }

  const Rigid3d world_from_body = WorldFromBody(record);
  prior.cam_from_world = body_from_camera.Inverse() * world_from_body.Inverse();
  if (record.altitude_m) {
    SetAltitude(*record.altitude_m + (prior.CentreInWorld().z() - world_from_body.translation.z()), options, &prior);
  }

  // Navigation noise n = [attitude error about body x, y, z (rad); position error (m, world)].
  const Eigen::Vector3d ypr_std = record.attitude_std_deg.value_or(options.default_attitude_std_deg) * kDegToRad;
  Matrix6d noise_covariance = Matrix6d::Zero();
  noise_covariance.diagonal() << ypr_std[2] * ypr_std[2], ypr_std[1] * ypr_std[1], ypr_std[0] * ypr_std[0],
      position_covariance.diagonal();

  // d = J n: the rotation error is the body error seen from the camera, R_cam_from_body * dtheta;
  // the centre c = p + R_world_from_body * t_body_camera moves by dp - R_wb [t]x dtheta, and d's
  // translation is that offset along the prior camera's axes.
  const Eigen::Matrix3d cam_from_body = body_from_camera.rotation.inverse().toRotationMatrix();
  const Eigen::Matrix3d cam_from_world = prior.cam_from_world.rotation.toRotationMatrix();
  Matrix6d jacobian = Matrix6d::Zero();
  jacobian.topLeftCorner<3, 3>() = cam_from_body;
  jacobian.bottomLeftCorner<3, 3>() =
      -cam_from_world * world_from_body.rotation.toRotationMatrix() * CrossProductMatrix(body_from_camera.translation);
  jacobian.bottomRightCorner<3, 3>() = cam_from_world;
  prior.covariance = jacobian * noise_covariance * jacobian.transpose();
  return prior;
}

Eigen::Vector3d PriorCentreStd(const PosePrior& prior) {
  return prior.CentreCovarianceInWorld().diagonal().cwiseSqrt();
}

Eigen::Vector3d PriorRotationStdDeg(const PosePrior& prior) {
  return prior.covariance.topLeftCorner<3, 3>().diagonal().cwiseSqrt() / kDegToRad;
}

}  // namespace uwsfm
