#include <random>

#include <gtest/gtest.h>

#include "geometry/plane.h"
#include "tests/geometry/looking_down.h"

namespace uwsfm {
namespace {

using testing::LookingDownFrom;

TEST(Plane, RobustFitIgnoresPointsOffThePlane) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> across(-2, 2), off(0.5, 2);
  std::normal_distribution<double> noise(0, 0.005);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.1, 1).normalized();
  const Eigen::Hyperplane<double, 3> truth(normal, Eigen::Vector3d(0, 0, -3));
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 80; ++k) {
    const Eigen::Vector3d xy(across(random), across(random), -3);
    points.push_back(truth.projection(xy) + noise(random) * normal);
  }
  for (int k = 0; k < 30; ++k) points.push_back(truth.projection(Eigen::Vector3d(across(random), across(random), 0)) + off(random) * normal);
  const auto fit = FitPlaneRobustly(points, 0.03);
  ASSERT_TRUE(fit.has_value());
  EXPECT_GT(std::abs(fit->plane.normal().dot(normal)), std::cos(1.0 * M_PI / 180));
  EXPECT_EQ(fit->inliers.size(), 80u);
  EXPECT_EQ(fit->inliers.back(), 79);
  EXPECT_FALSE(FitPlaneRobustly({points[0], points[1]}, 0.03).has_value());
}

// Two cameras 3 m over a flat floor: camera 1's reconstructed points lie on one side of its
// view, the pair's matches on the other; the plane carries the scale across.
struct FloorPair {
  Rigid3d cam1_from_world = LookingDownFrom(Eigen::Vector3d(0, 0, 3), 0);
  Rigid3d cam2_from_world = LookingDownFrom(Eigen::Vector3d(1.2, 0.15, 3.05), 0.1);
  std::vector<Eigen::Vector3d> scene_in_cam1;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> matches;
  Rigid3d cam2_from_cam1() const { return cam2_from_world * cam1_from_world.Inverse(); }

  explicit FloorPair(double relief) {
    std::mt19937 random(5);
    std::uniform_real_distribution<double> left(-1.5, -0.3), right(0.3, 1.5), across(-1, 1), height(-relief, relief);
    std::normal_distribution<double> noise(0, 0.0005);
    const auto jitter = [&](const Eigen::Vector3d& v) {
      return (v + Eigen::Vector3d(noise(random), noise(random), noise(random))).normalized();
    };
    for (int k = 0; k < 60; ++k) {
      scene_in_cam1.push_back(cam1_from_world * Eigen::Vector3d(left(random), across(random), height(random)));
    }
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d floor(right(random), across(random), height(random));
      matches.push_back({jitter(cam1_from_world * floor), jitter(cam2_from_world * floor)});
    }
  }
};

TEST(Plane, PoseFromTheScenePlaneIsTheOneSolutionAtScale) {
  const FloorPair pair(0.0);
  const auto pose = PoseFromScenePlane(pair.scene_in_cam1, pair.matches, PlanePoseOptions());
  ASSERT_TRUE(pose.has_value());
  const Rigid3d truth = pair.cam2_from_cam1();
  EXPECT_LT((pose->cam2_from_cam1.translation - truth.translation).norm(), 0.02 * truth.translation.norm());
  EXPECT_LT(pose->cam2_from_cam1.rotation.angularDistance(truth.rotation), 0.5 * M_PI / 180);
  EXPECT_EQ(pose->matches, 40u);
  EXPECT_LT(pose->normal_angle_deg, 2.0);
  // No plane to carry it: a scene of rocks a metre high.
  EXPECT_FALSE(PoseFromScenePlane(FloorPair(1.0).scene_in_cam1, pair.matches, PlanePoseOptions()));
  // Matches on a plane other than the scene's: a slope of 45 degrees under the same cameras.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> on_a_slope;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d floor(0.3 + 0.03 * k, -1 + 0.05 * (k % 7) * 7 / 6.0, 0);
    const Eigen::Vector3d slope(floor.x(), floor.y(), floor.x());
    on_a_slope.push_back({(pair.cam1_from_world * slope).normalized(), (pair.cam2_from_world * slope).normalized()});
  }
  EXPECT_FALSE(PoseFromScenePlane(pair.scene_in_cam1, on_a_slope, PlanePoseOptions()));
  // Too few matches.
  PlanePoseOptions strict;
  strict.min_matches = 41;
  EXPECT_FALSE(PoseFromScenePlane(pair.scene_in_cam1, pair.matches, strict));
}

}  // namespace
}  // namespace uwsfm
