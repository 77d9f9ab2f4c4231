#include "core/rigid3.h"

#include <random>

#include <gtest/gtest.h>

#include "core/sim3.h"

namespace uwsfm {
namespace {

Rigid3d RandomRigid(std::mt19937& random) {
  std::normal_distribution<double> normal;
  return Rigid3d(Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random)),
                 Eigen::Vector3d(normal(random), normal(random), normal(random)) * 10);
}

TEST(Rigid3d, ComposeAppliesRightToLeft) {
  std::mt19937 random(1);
  const Rigid3d b_from_a = RandomRigid(random), c_from_b = RandomRigid(random);
  const Eigen::Vector3d x_a(1, -2, 3);
  EXPECT_LT(((c_from_b * b_from_a) * x_a - c_from_b * (b_from_a * x_a)).norm(), 1e-12);
}

TEST(Rigid3d, InverseUndoes) {
  std::mt19937 random(2);
  const Rigid3d b_from_a = RandomRigid(random);
  const Eigen::Vector3d x(0.3, 4, -1);
  EXPECT_LT((b_from_a.Inverse() * (b_from_a * x) - x).norm(), 1e-12);
  EXPECT_LT((b_from_a * b_from_a.Inverse()).translation.norm(), 1e-12);
  // The centre of a camera is where cam_from_world sends to the origin.
  EXPECT_LT((b_from_a * b_from_a.InverseTranslation()).norm(), 1e-12);
}

TEST(Rigid3d, MatrixRoundTrip) {
  std::mt19937 random(3);
  const Rigid3d transform = RandomRigid(random);
  const Rigid3d back = Rigid3d::FromMatrix(transform.ToMatrix());
  EXPECT_LT(RotationDistance(back.rotation, transform.rotation), 1e-12);
  EXPECT_LT((back.translation - transform.translation).norm(), 1e-12);
}

TEST(Rigid3d, InterpolateSlerpsAndLerps) {
  const Rigid3d a(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0));
  const Rigid3d b(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(2, 4, 0));
  const Rigid3d mid = Interpolate(a, b, 0.5);
  EXPECT_NEAR(RotationDistance(mid.rotation, a.rotation), M_PI / 4, 1e-12);
  EXPECT_LT((mid.translation - Eigen::Vector3d(1, 2, 0)).norm(), 1e-12);
  EXPECT_LT(RotationDistance(Interpolate(a, b, 1.0).rotation, b.rotation), 1e-12);
}

TEST(Sim3d, ComposeInverseAndApply) {
  std::mt19937 random(4);
  const Rigid3d rigid = RandomRigid(random);
  const Sim3d b_from_a(2.5, rigid.rotation, rigid.translation);
  const Eigen::Vector3d x(1, 2, 3);
  EXPECT_LT((b_from_a * x - (2.5 * (rigid.rotation * x) + rigid.translation)).norm(), 1e-12);
  EXPECT_LT((b_from_a.Inverse() * (b_from_a * x) - x).norm(), 1e-12);
  const Sim3d c_from_b(0.5, Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  EXPECT_LT(((c_from_b * b_from_a) * x - c_from_b * (b_from_a * x)).norm(), 1e-12);
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  matrix.topLeftCorner<3, 3>() = 2.5 * rigid.rotation.toRotationMatrix();
  matrix.topRightCorner<3, 1>() = rigid.translation;
  const Sim3d from_matrix = Sim3d::FromMatrix(matrix);
  EXPECT_NEAR(from_matrix.scale, 2.5, 1e-12);
  EXPECT_LT((from_matrix * x - b_from_a * x).norm(), 1e-12);
}

TEST(Sim3d, TransformPoseMovesTheCameraWithTheModel) {
  std::mt19937 random(5);
  const Rigid3d cam_from_a = RandomRigid(random);
  const Rigid3d rigid = RandomRigid(random);
  const Sim3d b_from_a(3.0, rigid.rotation, rigid.translation);
  const Rigid3d cam_from_b = TransformPose(b_from_a, cam_from_a);
  // A point seen by the camera keeps its direction in the camera frame.
  const Eigen::Vector3d x_a(0.5, -1, 4);
  const Eigen::Vector3d seen_before = (cam_from_a * x_a).normalized();
  const Eigen::Vector3d seen_after = (cam_from_b * (b_from_a * x_a)).normalized();
  EXPECT_LT((seen_before - seen_after).norm(), 1e-12);
  EXPECT_LT((cam_from_b.InverseTranslation() - b_from_a * cam_from_a.InverseTranslation()).norm(), 1e-12);
}

}  // namespace
}  // namespace uwsfm
