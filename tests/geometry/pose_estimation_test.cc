#include <chrono>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "geometry/absolute_pose.h"
#include "geometry/noncentral_relative_pose.h"
#include "geometry/triangulation.h"
#include "geometry/two_view.h"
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

// A flat port 2 cm in front of the lens with 12 mm of glass: rays whose origins spread over
// centimetres of glass.
PortHousing FlatPort() {
  PortHousing housing;
  housing.type = PortType::kFlat;
  housing.interface_distance = 0.02;
  housing.glass_thickness = 0.012;
  return housing;
}

// The ray in water along which a camera behind the port sees a point (camera frame).
Ray3d RayTo(const PortHousing& housing, const Rigid3d& cam_from_world, const Eigen::Vector3d& point) {
  return *WaterRayOfAirDirection(housing, *AirDirectionToPoint(housing, cam_from_world * point));
}

TEST(Triangulation, RaysFromBehindAFlatPortMeetWhereTheirCentralApproximationDoesNot) {
  const PortHousing housing = FlatPort();
  const Eigen::Vector3d point(0.9, -0.6, -3.2);
  std::vector<BearingObservation> rays, central;
  for (int k = 0; k < 4; ++k) {
    const Rigid3d cam_from_world = LookingDownFrom(Eigen::Vector3d(0.6 * k, 0.2 * k, 0), 0.1 * k);
    const Ray3d ray = RayTo(housing, cam_from_world, point);
    rays.push_back({cam_from_world, ray.direction, ray.origin});
    central.push_back({cam_from_world, ray.direction});  // the origins dropped
    EXPECT_TRUE(IsInFront(rays.back(), point));
    EXPECT_LT(AngularError(rays.back(), point), 1e-12);
  }
  EXPECT_LT((*TriangulatePoint(rays) - point).norm(), 1e-9);  // achieved 2e-16 m
  EXPECT_GT((*TriangulatePoint(central) - point).norm(), 0.003);  // 7.2 mm
  const auto robust = TriangulateRobustly(rays, 1e-3, 2 * M_PI / 180);
  ASSERT_TRUE(robust);
  EXPECT_EQ(robust->inliers.size(), 4u);
}

TEST(AbsolutePose, NonCentralRecoversThePoseBehindAFlatPortWithOutliers) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::normal_distribution<double> noise(0, 0.0002);  // 0.25 px at a 1250 px focal length
  const PortHousing housing = FlatPort();
  const Rigid3d truth = LookingDownFrom(Eigen::Vector3d(2, 1, 0), 0.7);
  std::vector<Ray3d> rays;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d point(2 + 1.5 * uniform(random), 1 + 1.2 * uniform(random), -3 + 0.5 * uniform(random));
    points.push_back(point);
    Ray3d ray = RayTo(housing, truth, point);
    if (i % 4 == 0) ray = *WaterRayOfAirDirection(housing, Eigen::Vector3d(uniform(random), uniform(random), 2));
    ray.direction = (ray.direction + Eigen::Vector3d(noise(random), noise(random), noise(random))).normalized();
    rays.push_back(ray);
  }
  const auto pose = EstimateNonCentralAbsolutePose(rays, points, {});
  ASSERT_TRUE(pose.has_value());
  const double centre_error = (pose->cam_from_world.InverseTranslation() - truth.InverseTranslation()).norm();
  EXPECT_LT(pose->cam_from_world.rotation.angularDistance(truth.rotation), 0.001);  // achieved 5e-4 rad
  EXPECT_LT(centre_error, 0.003);  // achieved 1.6 mm
  // The same rays as a central camera's (origins dropped): 8.7 mm.
  std::vector<Eigen::Vector3d> directions;
  for (const Ray3d& ray : rays) directions.push_back(ray.direction);
  const auto central = EstimateAbsolutePose(directions, points, {});
  ASSERT_TRUE(central.has_value());
  EXPECT_GT((central->cam_from_world.InverseTranslation() - truth.InverseTranslation()).norm(), 2 * centre_error);
  EXPECT_GE(pose->inliers.size(), 148u);
  for (const int i : pose->inliers) EXPECT_NE(i % 4, 0) << i;
  AbsolutePoseOptions strict;
  strict.min_inliers = 500;
  EXPECT_FALSE(EstimateNonCentralAbsolutePose(rays, points, strict).has_value());
}

// Two views 0.6 m apart over a floor 1.5-4.5 m away, through the survey's deep-rated flat port
// (the lens 5 cm behind 3 cm of glass), keypoints with 0.2 px noise, a fifth of the matches
// wrong. The verification's virtual camera (the rays' directions in water as a central
// camera's bearings, EstimateTwoViewGeometry) against the generalized 17-point relative pose on
// the rays themselves. Achieved: 317 inliers both ways, every correct match and 3 wrong ones
// that lie near their epipolar curves; the relative rotation 0.46 degrees off and
// the translation's direction 1.7 degrees by the virtual camera, in 40 ms; 0.18 and 0.43 degrees
// by the generalized solver, whose scale (from the rays' centimetre offsets) is 15x off, in
// 350 ms (kernels_benchmark times both). Without the port the same scene gives 0.011 and 0.020
// degrees. Verification keeps the virtual camera: its inliers are as good, 9x sooner, and the
// bundle adjustment, through the port, takes the poses from there.
TEST(RelativePose, GeneralizedOnRaysAgainstTheVirtualCameraBehindAFlatPort) {
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 1280, 960, 833.4);
  camera.camera_id = 1;
  camera.housing.type = PortType::kFlat;
  camera.housing.interface_distance = 0.05;
  camera.housing.glass_thickness = 0.03;
  const Rigid3d cam1 = LookingDownFrom(Eigen::Vector3d(0, 0, 0), 0.0);
  const Rigid3d cam2 = LookingDownFrom(Eigen::Vector3d(0.6, 0.05, 0.02), 0.03);
  const Rigid3d truth = cam2 * cam1.Inverse();  // cam2_from_cam1
  std::mt19937 random(4);
  std::uniform_real_distribution<double> x(0, 1280), y(0, 960), depth(1.5, 4.5), unit(0, 1);
  std::normal_distribution<double> noise(0, 0.2);
  FeatureKeypoints keypoints1, keypoints2;
  FeatureMatches matches;
  std::vector<bool> correct;
  while (matches.size() < 400) {
    const std::optional<Ray3d> ray = camera.RayFromImg(Eigen::Vector2d(x(random), y(random)));
    if (!ray) continue;
    const Eigen::Vector3d point = cam1.Inverse() * (ray->origin + depth(random) * ray->direction);
    const std::optional<Eigen::Vector2d> seen1 = camera.ImgFromPoint(cam1 * point);
    const std::optional<Eigen::Vector2d> seen2 = camera.ImgFromPoint(cam2 * point);
    if (!seen1 || !seen2 || !camera.IsInImage(*seen2)) continue;
    Eigen::Vector2d pixel2 = *seen2 + Eigen::Vector2d(noise(random), noise(random));
    const bool wrong = unit(random) < 0.2;
    if (wrong) pixel2 = Eigen::Vector2d(x(random), y(random));
    const Eigen::Vector2d pixel1 = *seen1 + Eigen::Vector2d(noise(random), noise(random));
    keypoints1.push_back({static_cast<float>(pixel1.x()), static_cast<float>(pixel1.y())});
    keypoints2.push_back({static_cast<float>(pixel2.x()), static_cast<float>(pixel2.y())});
    matches.push_back({static_cast<point2D_t>(matches.size()), static_cast<point2D_t>(matches.size())});
    correct.push_back(!wrong);
  }
  const auto angle_between = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
  };
  // Wrong matches among the inliers, and correct ones left out.
  const auto inlier_errors = [&](const std::vector<int>& inliers) {
    std::vector<bool> in(matches.size(), false);
    for (const int i : inliers) in[i] = true;
    int wrong_in = 0, correct_out = 0;
    for (std::size_t i = 0; i < matches.size(); ++i) {
      wrong_in += in[i] && !correct[i];
      correct_out += !in[i] && correct[i];
    }
    return std::make_pair(wrong_in, correct_out);
  };

  auto start = std::chrono::steady_clock::now();
  const TwoViewGeometry virtual_camera = EstimateTwoViewGeometry(camera, keypoints1, camera, keypoints2, matches, {});
  const double virtual_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_NE(virtual_camera.config, TwoViewGeometry::kDegenerate);
  std::vector<int> virtual_inliers;
  for (const FeatureMatch& match : virtual_camera.inlier_matches) virtual_inliers.push_back(match.point2D_idx1);
  const double virtual_rotation = virtual_camera.cam2_from_cam1.rotation.angularDistance(truth.rotation);
  const double virtual_direction = angle_between(virtual_camera.cam2_from_cam1.translation, truth.translation);
  const auto [virtual_wrong, virtual_missed] = inlier_errors(virtual_inliers);

  std::vector<Ray3d> rays1, rays2;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    rays1.push_back(*camera.RayFromImg(Eigen::Vector2d(keypoints1[i].x, keypoints1[i].y)));
    rays2.push_back(*camera.RayFromImg(Eigen::Vector2d(keypoints2[i].x, keypoints2[i].y)));
  }
  NonCentralRelativePoseOptions options;
  options.max_error_rad = camera.AngleOfPixels(TwoViewOptions{}.max_error_px);
  start = std::chrono::steady_clock::now();
  const std::optional<NonCentralRelativePose> generalized = EstimateNonCentralRelativePose(rays1, rays2, options);
  const double generalized_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(generalized);
  const double generalized_rotation = generalized->cam2_from_cam1.rotation.angularDistance(truth.rotation);
  const double generalized_direction = angle_between(generalized->cam2_from_cam1.translation, truth.translation);
  const double scale = generalized->cam2_from_cam1.translation.norm() / truth.translation.norm();
  const auto [generalized_wrong, generalized_missed] = inlier_errors(generalized->inliers);

  std::printf("virtual camera: rotation %.4f deg, translation direction %.3f deg, %zu inliers (%d wrong, %d correct "
              "missed), %.1f ms; generalized 17-point: rotation %.4f deg, direction %.3f deg, scale %.3f, %zu inliers "
              "(%d wrong, %d missed), %.1f ms\n",
              virtual_rotation * 180 / M_PI, virtual_direction * 180 / M_PI, virtual_inliers.size(), virtual_wrong,
              virtual_missed, 1e3 * virtual_seconds, generalized_rotation * 180 / M_PI,
              generalized_direction * 180 / M_PI, scale, generalized->inliers.size(), generalized_wrong,
              generalized_missed, 1e3 * generalized_seconds);
  EXPECT_LE(virtual_wrong, 6);
  EXPECT_LE(virtual_missed, 3);
  EXPECT_LE(generalized_wrong, 6);
  EXPECT_LE(generalized_missed, 3);
  EXPECT_LT(virtual_rotation, 1.0 * M_PI / 180);
  EXPECT_LT(generalized_rotation, 0.4 * M_PI / 180);
  EXPECT_LT(generalized_rotation, virtual_rotation);  // the rays' origins carry information
}

}  // namespace
}  // namespace uwsfm
