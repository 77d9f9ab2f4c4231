#include "core/pose_prior.h"

#include <limits>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

TEST(PosePrior, ErrorIsZeroAtThePriorAndSmallAngleOtherwise) {
  const Rigid3d prior(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
                      Eigen::Vector3d(1, 2, 3));
  EXPECT_LT(PosePriorError(prior, prior).norm(), 1e-15);
  // Rotate the camera by 0.01 rad about its own x axis: d's rotation part is that rotation seen
  // from the prior camera (here the same frame), its translation the centre offset in that frame.
  const Rigid3d turned(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())) * prior.rotation,
                       Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())) * prior.translation);
  const Vector6d error = PosePriorError(turned, prior);
  EXPECT_NEAR(std::abs(error[0]), 2 * std::sin(0.005), 1e-12);
  EXPECT_NEAR(error.segment<2>(1).norm(), 0, 1e-12);
  EXPECT_NEAR(error.tail<3>().norm(), 0, 1e-12);  // same centre
  // Move the centre by 0.5 m along world x: the translation part is R' * (c - c').
  Rigid3d moved = prior;
  moved.translation -= prior.rotation * Eigen::Vector3d(0.5, 0, 0);
  const Vector6d moved_error = PosePriorError(moved, prior);
  EXPECT_LT((moved_error.tail<3>() - prior.rotation * Eigen::Vector3d(0.5, 0, 0)).norm(), 1e-12);
}

TEST(PosePrior, SqrtInformationWhitens) {
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
  const Matrix6d covariance = a * a.transpose() + Matrix6d::Identity();
  const Matrix6d s = SqrtInformation(covariance);
  EXPECT_LT((s.transpose() * s * covariance - Matrix6d::Identity()).norm(), 1e-9);
  EXPECT_LT(s.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 1e-12);
}

TEST(PosePrior, InfiniteVarianceCarriesNoWeight) {
  Matrix6d covariance = Matrix6d::Identity() * 4.0;
  covariance.topLeftCorner<3, 3>().diagonal().setConstant(std::numeric_limits<double>::infinity());
  const Matrix6d s = SqrtInformation(covariance);
  EXPECT_EQ(s.topRows<3>().norm(), 0.0);
  EXPECT_EQ(s.leftCols<3>().norm(), 0.0);
  EXPECT_LT((s.bottomRightCorner<3, 3>() - Eigen::Matrix3d::Identity() * 0.5).norm(), 1e-12);
  PosePrior prior;
  prior.covariance = covariance;
  EXPECT_FALSE(prior.HasRotation());
}

TEST(PosePrior, RejectsCovarianceThatIsNotPositiveDefinite) {
  Matrix6d covariance = Matrix6d::Identity();
  covariance(2, 2) = -1;
  EXPECT_THROW(SqrtInformation(covariance), std::invalid_argument);
}

}  // namespace
}  // namespace uwsfm
