#include <random>

#include <gtest/gtest.h>

#include "geometry/absolute_pose.h"
#include "geometry/triangulation.h"
#include "tests/geometry/looking_down.h"

namespace uwsfm {
namespace {

using testing::LookingDownFrom;

TEST(Triangulation, RecoversAPointFromNoisyBearings) {
  std::mt19937 random(1);
  std::normal_distribution<double> noise(0, 0.001);
  const Eigen::Vector3d point(0.3, -0.2, -5.1);
  std::vector<BearingObservation> observations;
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d centre(0.5 * k, 0.1 * k, -2.0);
    const Rigid3d cam_from_world = LookingDownFrom(centre, 0.1 * k);
    const Eigen::Vector3d bearing =
        ((cam_from_world * point).normalized() + Eigen::Vector3d(noise(random), noise(random), noise(random))).normalized();
    observations.push_back({cam_from_world, bearing});
    centres.push_back(centre);
  }
  const auto estimate = TriangulatePoint(observations);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_LT((*estimate - point).norm(), 0.02);
  for (const BearingObservation& observation : observations) {
    EXPECT_TRUE(IsInFront(observation, *estimate));
    EXPECT_LT(AngularError(observation, *estimate), 0.005);
  }
  EXPECT_NEAR(MaxTriangulationAngle(centres, point), std::acos(((point - centres[0]).normalized()).dot((point - centres[3]).normalized())), 1e-9);
  EXPECT_FALSE(TriangulatePoint({observations[0]}).has_value());
  // Behind the camera: the same rays reversed.
  BearingObservation behind = observations[0];
  behind.bearing = -behind.bearing;
  EXPECT_FALSE(IsInFront(behind, point));
}

// A track with a wrong match among its observations: the point the others agree on, without it.
TEST(Triangulation, RobustlyLeavesOutTheObservationThatDisagrees) {
  const Eigen::Vector3d point(0.3, -0.2, -5.1);
  std::vector<BearingObservation> observations;
  for (int k = 0; k < 5; ++k) {
    const Rigid3d cam_from_world = LookingDownFrom(Eigen::Vector3d(0.4 * k, 0.1 * k, -2.0), 0.1 * k);
    observations.push_back({cam_from_world, (cam_from_world * point).normalized()});
  }
  observations[2].bearing = (observations[2].bearing + Eigen::Vector3d(0.1, -0.05, 0)).normalized();  // ~6 degrees off
  const double max_error = 0.02, min_angle = 1.5 * M_PI / 180.0;
  const auto robust = TriangulateRobustly(observations, max_error, min_angle);
  ASSERT_TRUE(robust.has_value());
  EXPECT_EQ(robust->inliers, (std::vector<int>{0, 1, 3, 4}));
  EXPECT_LT((robust->xyz - point).norm(), 1e-6);
  // All of them together: the wrong one pulls the point off by centimetres.
  EXPECT_GT((*TriangulatePoint(observations) - point).norm(), 0.01);
  // Two cameras at the same place see no parallax: no point.
  EXPECT_FALSE(TriangulateRobustly({observations[0], observations[0]}, max_error, min_angle).has_value());
}

TEST(AbsolutePose, RecoversThePoseWithOutliers) {
  std::mt19937 random(2);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::normal_distribution<double> noise(0, 0.0005);
  const Rigid3d truth = LookingDownFrom(Eigen::Vector3d(2, 1, -47), 0.7);
  std::vector<Eigen::Vector3d> bearings, points;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d point(2 + 3 * uniform(random), 1 + 2.5 * uniform(random), -50 + 0.3 * uniform(random));
    points.push_back(point);
    Eigen::Vector3d bearing = (truth * point).normalized();
    if (i % 4 == 0) bearing = Eigen::Vector3d(uniform(random), uniform(random), 1.0).normalized();  // 25% outliers
    bearings.push_back((bearing + Eigen::Vector3d(noise(random), noise(random), noise(random))).normalized());
  }
  const auto pose = EstimateAbsolutePose(bearings, points, {});
  ASSERT_TRUE(pose.has_value());
  EXPECT_LT(pose->cam_from_world.rotation.angularDistance(truth.rotation), 0.002);
  EXPECT_LT((pose->cam_from_world.InverseTranslation() - truth.InverseTranslation()).norm(), 0.02);
  EXPECT_GE(pose->inliers.size(), 148u);
  for (const int i : pose->inliers) EXPECT_NE(i % 4, 0) << i;
  // Too few correspondences: no pose.
  AbsolutePoseOptions strict;
  strict.min_inliers = 500;
  EXPECT_FALSE(EstimateAbsolutePose(bearings, points, strict).has_value());
}

}  // namespace
}  // namespace uwsfm
