// Fusion of depth maps: consistent maps of the seafloor become one point per surface sample;
// a map that is wrong where the others are not leaves nothing of its error behind.

#include "dense/fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/geometry/looking_down.h"

namespace uwsfm {
namespace {

constexpr int kWidth = 80, kHeight = 60;

// A camera looking straight down at the plane z = 0 from `centre`, with its exact depth map.
DepthView ViewOfTheFloor(const Eigen::Vector3d& centre) {
  DepthView view;
  Eigen::Matrix3d K;
  K << 70, 0, 40, 0, 70, 30, 0, 0, 1;
  view.camera = StereoCamera(K);
  view.cam_from_world = testing::LookingDownFrom(centre, 0.0);
  view.depth.width = kWidth;
  view.depth.height = kHeight;
  view.depth.depth.assign(kWidth * kHeight, static_cast<float>(centre.z()));  // a flat floor: depth = height
  view.depth.normal.assign(kWidth * kHeight, Eigen::Vector3f(0, 0, -1));      // up, in the camera frame
  view.depth.cost.assign(kWidth * kHeight, 0.0f);
  view.colour = cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(30, 120, 200));  // BGR
  return view;
}

// Five views 0.3 m apart (a footprint of 3.4 m at 3 m); the last one's depths 10% too far over
// the left half of its image, as a map that matched the wrong texture there.
std::vector<DepthView> FiveViews() {
  std::vector<DepthView> views;
  for (int i = 0; i < 5; ++i) views.push_back(ViewOfTheFloor(Eigen::Vector3d(0.3 * i, 0.1 * (i % 2), 3.0)));
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth / 2; ++x) views[4].depth.depth[y * kWidth + x] *= 1.1f;
  }
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      if (j != i) views[i].neighbours.push_back(j);
    }
  }
  return views;
}

TEST(Fusion, ConsistentMapsGiveEachSurfaceSampleOnceAndAWrongMapLeavesNothing) {
  const std::vector<DepthView> views = FiveViews();
  FusionOptions options;
  options.threads = 2;
  const std::vector<FusedPoint> points = FuseDepthMaps(views, options);
  ASSERT_FALSE(points.empty());
  double worst_height = 0;
  int from_wrong_half = 0;
  for (const FusedPoint& point : points) {
    worst_height = std::max(worst_height, std::abs(static_cast<double>(point.xyz.z())));
    EXPECT_GE(point.views, options.min_consistent_views);
    EXPECT_NEAR(point.normal.z(), 1.0, 1e-5);  // up, in the world
    if (point.xyz.z() < -0.1) ++from_wrong_half;
  }
  EXPECT_LT(worst_height, 1e-4);  // the floor, not the wrong map's 0.3 m below it
  EXPECT_EQ(from_wrong_half, 0);
  // Once per surface sample: about one view's pixels (0.97 of them: the union seen by three or more), not
  // five times as many (every view writing what it sees).
  const double per_view = static_cast<double>(points.size()) / (kWidth * kHeight);
  std::printf("%zu points: %.2f views' pixels\n", points.size(), per_view);
  EXPECT_GT(per_view, 0.8);
  EXPECT_LT(per_view, 1.5);
  EXPECT_EQ(points.front().colour, (Eigen::Matrix<std::uint8_t, 3, 1>(200, 120, 30)));  // RGB

  // Without the other views' agreement nothing is kept: every pixel is seen by itself only.
  std::vector<DepthView> alone = {views[4]};
  alone[0].neighbours.clear();
  EXPECT_TRUE(FuseDepthMaps(alone, options).empty());
  // And the same points on one thread.
  options.threads = 1;
  const std::vector<FusedPoint> again = FuseDepthMaps(views, options);
  ASSERT_EQ(again.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(again[i].xyz, points[i].xyz);
}

// Behind a flat port, 2 m above a floor sloping 15 degrees with the views undistorted for 3 m:
// the depth maps true along each pixel's ray in water. Fused with the views' refraction the
// points lie on the floor; taken for pinholes, the same maps put them off it. Achieved: within
// 1.2e-7 m with the refraction, 0.36 mm without.
TEST(Fusion, BehindAPortThePixelsRaysInWaterPutThePointsOnTheFloor) {
  PortHousing port;
  port.type = PortType::kFlat;
  port.interface_distance = 0.02;
  port.glass_thickness = 0.015;
  Eigen::Matrix3d K;
  K << 70, 0, 40, 0, 70, 30, 0, 0, 1;
  const StereoCamera refractive = StereoCamera::Refractive(K, kWidth, kHeight, port, 3.0, 1.0, 6.0, 1);
  const Eigen::Vector3d floor_normal(std::sin(0.26), 0, std::cos(0.26));  // n . X = 0, world
  std::vector<DepthView> views;
  for (int i = 0; i < 4; ++i) {
    DepthView view = ViewOfTheFloor(Eigen::Vector3d(0.3 * i, 0.1 * (i % 2), 2.0));
    view.camera = refractive;
    const Eigen::Vector3d normal = view.cam_from_world.rotation * floor_normal;  // camera frame, facing it
    const double offset = normal.dot(view.cam_from_world.translation);          // n . X_cam = offset
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const PixelRay ray = *refractive.RayAt(x + 0.5, y + 0.5);
        const double depth = ray.origin.z() + (offset - normal.dot(ray.origin)) / normal.dot(ray.direction);
        view.depth.depth[y * kWidth + x] = static_cast<float>(depth);
        view.depth.normal[y * kWidth + x] = normal.cast<float>();
      }
    }
    for (int j = 0; j < 4; ++j) {
      if (j != i) view.neighbours.push_back(j);
    }
    views.push_back(view);
  }
  const auto worst_distance = [&](const std::vector<FusedPoint>& points) {
    double worst = 0;
    for (const FusedPoint& point : points) worst = std::max(worst, std::abs(floor_normal.dot(point.xyz.cast<double>())));
    return worst;
  };
  const std::vector<FusedPoint> refracted = FuseDepthMaps(views, {});
  for (DepthView& view : views) view.camera = StereoCamera(K);
  const std::vector<FusedPoint> pinholes = FuseDepthMaps(views, {});
  std::printf("%zu points within %.2g m of the floor; as pinholes %zu within %.2g m\n", refracted.size(),
              worst_distance(refracted), pinholes.size(), worst_distance(pinholes));
  ASSERT_GT(refracted.size(), 0.8 * kWidth * kHeight);
  EXPECT_LT(worst_distance(refracted), 2.5e-7);
  EXPECT_GT(worst_distance(pinholes), 1.5e-4);
}

}  // namespace
}  // namespace uwsfm
