#include "io/camera_prior.h"

#include <random>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

// The camera turned 90 degrees about the body z axis (as in the paper's AUV), 0.5 m forward
// and 0.2 m below the navigation reference point.
Rigid3d PaperRig() {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                 Eigen::Vector3d(0.5, 0, 0.2));
}

NavRecord HeadingEastRecord() {
  NavRecord record;
  record.image = "a.png";
  record.position_world = Eigen::Vector3d(10, 20, -5);
  record.yaw_pitch_roll_deg = Eigen::Vector3d(90, 0, 0);
  record.position_std_m = Eigen::Vector3d(1, 2, 0.5);
  record.attitude_std_deg = Eigen::Vector3d(1, 1, 1);
  return record;
}

TEST(CameraPrior, CameraRotated90AboutBodyZ) {
  const PosePrior prior = CameraPriorFromNav(HeadingEastRecord(), PaperRig());
  const Eigen::Matrix3d world_from_cam = prior.cam_from_world.rotation.inverse().toRotationMatrix();
  // Heading east: starboard is south. Image x (camera x = body y) points south, image y
  // (camera y = -body x) points west, the optical axis down.
  EXPECT_LT((world_from_cam.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
  EXPECT_LT((world_from_cam.col(1) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((world_from_cam.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  // Centre = position + lever arm turned into the world: 0.5 m east, 0.2 m down.
  EXPECT_LT((prior.CentreInWorld() - Eigen::Vector3d(10.5, 20, -5.2)).norm(), 1e-12);
  EXPECT_LT((prior.cam_from_world.translation - Eigen::Vector3d(20, 10.5, -5.2)).norm(), 1e-12);
}

TEST(CameraPrior, AltitudeIsTheCamerasWithTheLeverArmsVerticalPart) {
  NavRecord record = HeadingEastRecord();
  EXPECT_FALSE(CameraPriorFromNav(record, PaperRig()).altitude_m.has_value());
  record.altitude_m = 3.0;
  const PosePrior prior = CameraPriorFromNav(record, PaperRig());
  ASSERT_TRUE(prior.altitude_m.has_value());
  EXPECT_NEAR(*prior.altitude_m, 2.8, 1e-12);  // the camera is 0.2 m below the reference point
  EXPECT_NEAR(prior.altitude_std_m, 0.028, 1e-12);  // 1% of the altitude
  record.yaw_pitch_roll_deg.reset();  // position-only: the lever arm's direction is unknown
  EXPECT_NEAR(*CameraPriorFromNav(record, PaperRig()).altitude_m, 3.0, 1e-12);
}

TEST(CameraPrior, StdIncludesTheLeverArm) {
  const PosePrior prior = CameraPriorFromNav(HeadingEastRecord(), PaperRig());
  const double s2 = std::pow(M_PI / 180, 2);  // (1 degree)^2
  // dc = R_wb (dtheta x t), t = (0.5, 0, 0.2): var along body x 0.04 s2, y 0.29 s2, z 0.25 s2,
  // which heading east maps to east, north and up.
  const Eigen::Vector3d expected(std::sqrt(1 + 0.04 * s2), std::sqrt(4 + 0.29 * s2), std::sqrt(0.25 + 0.25 * s2));
  EXPECT_LT((PriorCentreStd(prior) - expected).norm(), 1e-12);
  EXPECT_LT((PriorRotationStdDeg(prior) - Eigen::Vector3d(1, 1, 1)).norm(), 1e-12);
}

TEST(CameraPrior, CovarianceMatchesSampledNavigationErrors) {
  NavRecord record = HeadingEastRecord();
  record.yaw_pitch_roll_deg = Eigen::Vector3d(37, 3, -4);
  record.attitude_std_deg = Eigen::Vector3d(3, 1, 2);  // yaw, pitch, roll
  const Rigid3d rig(Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3), Eigen::Vector3d(1.5, -0.3, 0.8));
  const PosePrior prior = CameraPriorFromNav(record, rig);

  std::mt19937 random(42);
  std::normal_distribution<double> normal;
  const Rigid3d world_from_body = WorldFromBody(record);
  const Eigen::Vector3d attitude_std_rad = Eigen::Vector3d(2, 1, 3) * M_PI / 180;  // about x, y, z
  const int kSamples = 40000;
  Matrix6d sampled = Matrix6d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d dtheta(attitude_std_rad.x() * normal(random), attitude_std_rad.y() * normal(random),
                                 attitude_std_rad.z() * normal(random));
    const Eigen::Vector3d dp(normal(random), 2 * normal(random), 0.5 * normal(random));
    const Rigid3d noisy_world_from_body(
        world_from_body.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized())),
        world_from_body.translation + dp);
    const Rigid3d noisy_cam_from_world = rig.Inverse() * noisy_world_from_body.Inverse();
    const Vector6d error = PosePriorError(noisy_cam_from_world, prior.cam_from_world);
    sampled += error * error.transpose() / kSamples;
  }
  EXPECT_LT((sampled - prior.covariance).norm(), 0.03 * prior.covariance.norm());
}

TEST(CameraPrior, PositionOnlyWithoutAttitude) {
  NavRecord record = HeadingEastRecord();
  record.yaw_pitch_roll_deg.reset();
  const PosePrior prior = CameraPriorFromNav(record, PaperRig());
  EXPECT_FALSE(prior.HasRotation());
  EXPECT_LT((prior.CentreInWorld() - record.position_world).norm(), 1e-12);
  // The lever arm's direction is unknown: its length widens the position variance.
  EXPECT_NEAR(prior.covariance(3, 3), 1 + 0.29, 1e-12);
  EXPECT_NEAR(prior.covariance(5, 5), 0.25 + 0.29, 1e-12);
  EXPECT_TRUE(std::isinf(PriorRotationStdDeg(prior).x()));
}

TEST(CameraPrior, DefaultsWhereNavigationHasNoStd) {
  NavRecord record = HeadingEastRecord();
  record.position_std_m.reset();
  record.attitude_std_deg.reset();
  CameraPriorOptions options;
  options.default_position_std_m = Eigen::Vector3d(3, 3, 3);
  options.default_attitude_std_deg = Eigen::Vector3d(0.5, 0.5, 0.5);
  const PosePrior prior = CameraPriorFromNav(record, Rigid3d(), options);
  EXPECT_LT((PriorCentreStd(prior) - Eigen::Vector3d(3, 3, 3)).norm(), 1e-12);
  EXPECT_LT((PriorRotationStdDeg(prior) - Eigen::Vector3d(0.5, 0.5, 0.5)).norm(), 1e-12);
}

}  // namespace
}  // namespace uwsfm
