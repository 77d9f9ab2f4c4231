#include "core/pose_prior.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace uwsfm {

Vector6d PosePriorError(const Rigid3d& cam_from_world, const Rigid3d& prior_cam_from_world) {
  const Rigid3d prior_from_cam = prior_cam_from_world * cam_from_world.Inverse();
  Eigen::Quaterniond rotation = prior_from_cam.rotation;
  if (rotation.w() < 0) rotation.coeffs() *= -1;  // q and -q are the same rotation
  Vector6d error;
  error.head<3>() = 2.0 * rotation.vec();
  error.tail<3>() = prior_from_cam.translation;
  return error;
}

Matrix6d SqrtInformation(const Matrix6d& covariance) {
  // Keep the components with finite variance; the others carry no information.
  int kept[6];
  int num_kept = 0;
  for (int i = 0; i < 6; ++i) {
    if (std::isfinite(covariance(i, i))) kept[num_kept++] = i;
  }
  Eigen::MatrixXd finite(num_kept, num_kept);
  for (int r = 0; r < num_kept; ++r) {
    for (int c = 0; c < num_kept; ++c) finite(r, c) = covariance(kept[r], kept[c]);
  }
  Matrix6d sqrt_information = Matrix6d::Zero();
  if (num_kept == 0) return sqrt_information;
  const Eigen::MatrixXd information = finite.inverse();
  const Eigen::LLT<Eigen::MatrixXd> llt(information);
  if (llt.info() != Eigen::Success || !information.allFinite()) {
    throw std::invalid_argument("pose prior covariance is not positive definite");
  }
  const Eigen::MatrixXd upper = llt.matrixU();
  for (int r = 0; r < num_kept; ++r) {
    for (int c = 0; c < num_kept; ++c) sqrt_information(kept[r], kept[c]) = upper(r, c);
  }
  return sqrt_information;
}

}  // namespace uwsfm
