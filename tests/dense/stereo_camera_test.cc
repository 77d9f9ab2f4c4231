// The camera of a dense view behind a port: its tables against rays traced through the port,
// over the image and over ranges inside and beyond the ones they were sampled for.

#include "dense/stereo_camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace uwsfm {
namespace {

constexpr int kImageWidth = 640, kImageHeight = 480;
constexpr double kRange = 3.0;  // where the undistorted pinhole is exact

Eigen::Matrix3d Intrinsics() {
  Eigen::Matrix3d K;
  K << 560, 0, 320, 0, 560, 240, 0, 0, 1;
  return K;
}

PortHousing FlatPort() {  // the simulator's, its normal tilted 2 degrees
  PortHousing housing;
  housing.type = PortType::kFlat;
  housing.interface_normal = Eigen::Vector3d(std::sin(0.035), 0, std::cos(0.035));
  housing.interface_distance = 0.02;
  housing.glass_thickness = 0.015;
  return housing;
}

PortHousing DecentredDome() {  // 5 mm off the entrance pupil, as issue #26's target
  PortHousing housing;
  housing.type = PortType::kDome;
  housing.dome_centre = Eigen::Vector3d(0.004, -0.002, 0.0025);
  housing.dome_radius = 0.05;
  housing.glass_thickness = 0.008;
  return housing;
}

// The true ray in water of pixel (u, v) of the undistorted image: the one through the point the
// pinhole sees there at kRange.
Ray3d TracedRay(const PortHousing& housing, double u, double v) {
  const Eigen::Vector3d at_range = kRange * (Intrinsics().inverse() * Eigen::Vector3d(u, v, 1)).normalized();
  const std::optional<Eigen::Vector3d> air = AirDirectionToPoint(housing, at_range);
  EXPECT_TRUE(air.has_value());
  const std::optional<Ray3d> water = WaterRayOfAirDirection(housing, *air);
  EXPECT_TRUE(water.has_value());
  return *water;
}

struct Errors {
  double pixel = 0;         // of Project, px, at the ranges the tables were sampled for
  double pixel_beyond = 0;  // the same, extrapolated a quarter of the span beyond them
  double ray_metres = 0;    // of RayAt's point against the traced one at the same depth
  double pinhole = 0;       // of the pinhole alone (no refraction), px
};

// Over a grid of pixels and points 1.5-6 m along their traced rays (the tables sampled 2-5 m).
Errors Measure(const PortHousing& housing) {
  const StereoCamera camera = StereoCamera::Refractive(Intrinsics(), kImageWidth, kImageHeight, housing, kRange, 2.0, 5.0, 2);
  const StereoCamera pinhole(Intrinsics());
  Errors errors;
  for (double v = 0.5; v < kImageHeight; v += 37) {
    for (double u = 0.5; u < kImageWidth; u += 41) {
      const Ray3d traced = TracedRay(housing, u, v);
      const std::optional<PixelRay> ray = camera.RayAt(u, v);
      EXPECT_TRUE(ray.has_value());
      for (const double range : {1.5, 2.0, 2.7, 3.0, 4.1, 5.0, 6.0}) {
        const Eigen::Vector3d point = traced.origin + range * traced.direction;
        const std::optional<Eigen::Vector2d> pixel = camera.Project(point);
        EXPECT_TRUE(pixel.has_value());
        double& error = range >= 2.0 && range <= 5.0 ? errors.pixel : errors.pixel_beyond;
        error = std::max(error, (*pixel - Eigen::Vector2d(u, v)).norm());
        errors.pinhole = std::max(errors.pinhole, (*pinhole.Project(point) - Eigen::Vector2d(u, v)).norm());
        errors.ray_metres = std::max(errors.ray_metres, (ray->PointAtDepth(point.z()) - point).norm());
      }
    }
  }
  return errors;
}

TEST(StereoCamera, APinholeSeesAlongItsRaysFromTheCentre) {
  const StereoCamera camera(Intrinsics());
  EXPECT_TRUE(camera.IsCentral());
  const Eigen::Vector3d point(0.4, -0.3, 2.5);
  const Eigen::Vector2d pixel = *camera.Project(point);
  EXPECT_NEAR(pixel.x(), 320 + 560 * 0.4 / 2.5, 1e-12);
  const PixelRay ray = *camera.RayAt(pixel.x(), pixel.y());
  EXPECT_LT((ray.PointAtDepth(2.5) - point).norm(), 1e-12);
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0, 0, -1)).has_value());
}

// Measured behind the flat port: 0.00065 px at the tables' ranges, 0.011 px beyond them, the
// rays within 6.8 um, where the pinhole alone is up to 2.1 px off; behind the dome: 8e-6 px,
// 1.3e-5 px, 1.7 um, and 0.32 px.
TEST(StereoCamera, BehindAFlatPortItsTablesGiveTheTracedRaysAndPixels) {
  const Errors errors = Measure(FlatPort());
  EXPECT_LT(errors.pixel, 0.0015);
  EXPECT_LT(errors.pixel_beyond, 0.025);
  EXPECT_LT(errors.ray_metres, 1.5e-5);
  EXPECT_GT(errors.pinhole, 0.5);  // the refraction the tables are for
}

TEST(StereoCamera, BehindADecentredDomeItsTablesGiveTheTracedRaysAndPixels) {
  const Errors errors = Measure(DecentredDome());
  EXPECT_LT(errors.pixel, 2e-5);
  EXPECT_LT(errors.pixel_beyond, 3e-5);
  EXPECT_LT(errors.ray_metres, 4e-6);
  EXPECT_GT(errors.pinhole, 0.15);
}

TEST(StereoCamera, AHalvedImagesCameraSeesAtHalfTheCoordinates) {
  const StereoCamera camera = StereoCamera::Refractive(Intrinsics(), kImageWidth, kImageHeight, FlatPort(), kRange, 2.0, 5.0, 2);
  const StereoCamera half = camera.Scaled(0.5, 0.5);
  EXPECT_FALSE(half.IsCentral());
  const Eigen::Vector3d point(0.9, 0.6, 2.2);
  EXPECT_LT((*half.Project(point) - 0.5 * *camera.Project(point)).norm(), 1e-12);
  const PixelRay full_ray = *camera.RayAt(101.5, 77.5), half_ray = *half.RayAt(50.75, 38.75);
  EXPECT_LT((half_ray.PointAtDepth(2.0) - full_ray.PointAtDepth(2.0)).norm(), 1e-12);
}

TEST(StereoCamera, RefusesAHousingWithoutAPortAndRangesOutOfOrder) {
  EXPECT_THROW(StereoCamera::Refractive(Intrinsics(), kImageWidth, kImageHeight, PortHousing{}, kRange, 2.0, 5.0),
               std::invalid_argument);
  EXPECT_THROW(StereoCamera::Refractive(Intrinsics(), kImageWidth, kImageHeight, FlatPort(), kRange, 5.0, 2.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace uwsfm
