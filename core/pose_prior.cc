#include "core/pose_prior.h"

#include "core/pose_error.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace uwsfm {

bool PositionFixesOnly(const std::map<image_t, PosePrior>& priors) {
  for (const auto& [image_id, prior] : priors) {
    if (prior.HasRotation()) return false;
  }
  return !priors.empty();
}

double CentreOffsetStds(const Rigid3d& cam_from_world, const PosePrior& prior) {
  const Eigen::Vector3d offset =
      prior.cam_from_world.rotation * (cam_from_world.InverseTranslation() - prior.CentreInWorld());
  double largest = 0;
  for (int i = 0; i < 3; ++i) {
    const double distance = std::abs(offset[i]);
    const double stds = distance == 0 ? 0 : distance / std::sqrt(prior.covariance(3 + i, 3 + i));
    if (!(stds <= largest)) largest = stds;  // a NaN is kept
  }
  return largest;
}

bool AgreesWithPrior(const Rigid3d& cam_from_world, const PosePrior& prior, double stds) {
  if (!(CentreOffsetStds(cam_from_world, prior) <= stds)) return false;
  if (!prior.HasRotation()) return true;
  const double rotation_std = std::sqrt(prior.covariance.topLeftCorner<3, 3>().diagonal().maxCoeff());
  return cam_from_world.rotation.angularDistance(prior.cam_from_world.rotation) <= stds * rotation_std;
}

Vector6d PosePriorError(const Rigid3d& cam_from_world, const Rigid3d& prior_cam_from_world) {
  return PoseError(cam_from_world.rotation, cam_from_world.translation, prior_cam_from_world.rotation,
                   prior_cam_from_world.translation);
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
