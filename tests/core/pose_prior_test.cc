#include "core/pose_prior.h"

#include <cmath>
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

TEST(PosePrior, CentreOffsetIsCountedInStandardDeviationsAlongThePriorsAxes) {
  // A nadir camera (its x axis along world x, its z axis down): a prior of 0.5 m along x, 2 m
  // along y, and no information on depth (infinite variance).
  PosePrior prior;
  prior.cam_from_world = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                                 Eigen::Vector3d(0, 0, 3));
  prior.covariance = Matrix6d::Identity() * 1e-4;
  prior.covariance.bottomRightCorner<3, 3>().diagonal() << 0.25, 4.0, std::numeric_limits<double>::infinity();
  const auto moved_by = [&](const Eigen::Vector3d& world_offset) {
    Rigid3d pose = prior.cam_from_world;
    pose.translation -= pose.rotation * world_offset;
    return pose;
  };
  EXPECT_NEAR(CentreOffsetStds(moved_by({1.0, 0, 0}), prior), 2.0, 1e-12);
  EXPECT_NEAR(CentreOffsetStds(moved_by({0.2, 3.0, 0}), prior), 1.5, 1e-12);
  EXPECT_NEAR(CentreOffsetStds(moved_by({0, 0, 100}), prior), 0.0, 1e-9);  // depth carries no information
  EXPECT_TRUE(AgreesWithPrior(moved_by({0, 0, 100}), prior, 3));
  EXPECT_FALSE(AgreesWithPrior(moved_by({2.0, 0, 0}), prior, 3));
  // An axis held exactly (zero variance): no offset is 0 standard deviations, any other infinitely many.
  prior.covariance(3, 3) = 0;
  EXPECT_EQ(CentreOffsetStds(prior.cam_from_world, prior), 0.0);
  EXPECT_EQ(CentreOffsetStds(moved_by({1e-6, 0, 0}), prior), std::numeric_limits<double>::infinity());
  // A broken pose agrees with nothing.
  Rigid3d broken = prior.cam_from_world;
  broken.translation.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(CentreOffsetStds(broken, prior)));
  EXPECT_FALSE(AgreesWithPrior(broken, prior, 3));
}

TEST(PosePrior, RejectsCovarianceThatIsNotPositiveDefinite) {
  Matrix6d covariance = Matrix6d::Identity();
  covariance(2, 2) = -1;
  EXPECT_THROW(SqrtInformation(covariance), std::invalid_argument);
}

}  // namespace
}  // namespace uwsfm
