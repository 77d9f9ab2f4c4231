#include "core/port_housing.h"

#include <cmath>
#include <random>

#include <ceres/jet.h>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/camera.h"

namespace uwsfm {
namespace {

using Eigen::Vector3d;

// An independent tracer: Snell's law by angles (n1 sin a = n2 sin b, the refracted ray rotated
// from the normal within the plane of incidence), planes and spheres by closest approach.
Vector3d RefractByAngles(const Vector3d& direction, const Vector3d& normal, double n_from, double n_to) {
  const Vector3d axis = normal.cross(direction);
  if (axis.norm() < 1e-300) return normal;
  const double incidence = std::atan2(axis.norm(), normal.dot(direction));
  const double refraction = std::asin(n_from / n_to * std::sin(incidence));
  return Eigen::AngleAxisd(refraction, axis.normalized()) * normal;
}

Vector3d ExitOfSphere(const Vector3d& origin, const Vector3d& direction, const Vector3d& centre, double radius) {
  const Vector3d closest = origin + direction.dot(centre - origin) * direction;
  return closest + std::sqrt(radius * radius - (closest - centre).squaredNorm()) * direction;
}

Ray3d TraceByAngles(const PortHousing& housing, const Vector3d& air_direction) {
  const RefractiveIndices& n = housing.indices;
  const Vector3d a = air_direction.normalized();
  if (housing.type == PortType::kFlat) {
    const Vector3d& normal = housing.interface_normal;
    const Vector3d inner = a * (housing.interface_distance / normal.dot(a));
    const Vector3d g = RefractByAngles(a, normal, n.air, n.glass);
    const Vector3d outer = inner + g * (housing.glass_thickness / normal.dot(g));
    return {outer, RefractByAngles(g, normal, n.glass, n.water)};
  }
  const Vector3d& centre = housing.dome_centre;
  const double outer_radius = housing.dome_radius + housing.glass_thickness;
  const Vector3d inner = ExitOfSphere(Vector3d::Zero(), a, centre, housing.dome_radius);
  const Vector3d g = RefractByAngles(a, (inner - centre).normalized(), n.air, n.glass);
  const Vector3d outer = ExitOfSphere(inner, g, centre, outer_radius);
  return {outer, RefractByAngles(g, (outer - centre).normalized(), n.glass, n.water)};
}

double DistanceFromRay(const Ray3d& ray, const Vector3d& point) {
  const Vector3d offset = point - ray.origin;
  return (offset - offset.dot(ray.direction) * ray.direction).norm();
}

// A flat port tilted 2 degrees, 2 cm from the lens, 12 mm of glass.
PortHousing FlatPort() {
  PortHousing housing;
  housing.type = PortType::kFlat;
  housing.interface_normal = Eigen::AngleAxisd(2 * M_PI / 180, Vector3d(1, 0.5, 0).normalized()) * Vector3d::UnitZ();
  housing.interface_distance = 0.02;
  housing.glass_thickness = 0.012;
  return housing;
}

// A 50 mm dome (8 mm glass) whose centre is 5 mm off the entrance pupil, mostly along the axis.
PortHousing DomePort() {
  PortHousing housing;
  housing.type = PortType::kDome;
  housing.dome_centre = Vector3d(0.002, -0.001, 0.0045);
  housing.dome_radius = 0.05;
  housing.glass_thickness = 0.008;
  return housing;
}

// Directions up to `max_angle` from the optical axis.
std::vector<Vector3d> RandomDirections(double max_angle, int count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0, max_angle), azimuth(-M_PI, M_PI);
  std::vector<Vector3d> directions;
  for (int i = 0; i < count; ++i) {
    const double theta = angle(rng), phi = azimuth(rng);
    directions.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  }
  return directions;
}

TEST(PortHousing, FlatAndDomeRaysAgreeWithAnIndependentSnellTracer) {
  for (const PortHousing& housing : {FlatPort(), DomePort()}) {
    ASSERT_EQ(housing.ParamsError(), "");
    double worst = 0;
    for (const Vector3d& direction : RandomDirections(60 * M_PI / 180, 2000)) {
      const std::optional<Ray3d> ray = WaterRayOfAirDirection(housing, direction);
      ASSERT_TRUE(ray);
      const Ray3d expected = TraceByAngles(housing, direction);
      worst = std::max({worst, (ray->origin - expected.origin).norm(), (ray->direction - expected.direction).norm()});
    }
    EXPECT_LT(worst, 1e-9) << PortTypeName(housing.type);  // achieved 6e-16
  }
}

TEST(PortHousing, AirDirectionToAPointSendsItsRayThroughThePoint) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> range(0.5, 10);
  for (const PortHousing& housing : {FlatPort(), DomePort()}) {
    double worst = 0;
    for (const Vector3d& direction : RandomDirections(50 * M_PI / 180, 2000)) {
      const Vector3d point = range(rng) * direction;
      const std::optional<Vector3d> air = AirDirectionToPoint(housing, point);
      ASSERT_TRUE(air) << point.transpose();
      EXPECT_NEAR(air->norm(), 1, 1e-12);
      worst = std::max(worst, DistanceFromRay(TraceByAngles(housing, *air), point));
    }
    EXPECT_LT(worst, 1e-9) << PortTypeName(housing.type);  // metres; achieved 8e-15
  }
}

TEST(PortHousing, PixelsRoundTripThroughTheHousingOverTheWholeImage) {
  Camera camera;
  camera.model_id = CameraModelId::kOpenCV;
  camera.width = 1600;
  camera.height = 1200;
  camera.params = {1250, 1248, 801.5, 598.2, -0.12, 0.04, 0.0005, -0.0003};
  for (const PortHousing& housing : {FlatPort(), DomePort()}) {
    double worst = 0;
    int pixels = 0;
    for (double x = 0.5; x < camera.width; x += 40) {
      for (double y = 0.5; y < camera.height; y += 40) {
        const Eigen::Vector2d pixel(x, y);
        const std::optional<Vector3d> air = camera.CamFromImg(pixel);
        ASSERT_TRUE(air);
        const std::optional<Ray3d> ray = WaterRayOfAirDirection(housing, *air);
        ASSERT_TRUE(ray);
        for (const double range : {1.0, 3.0, 8.0}) {
          const std::optional<Vector3d> back = AirDirectionToPoint(housing, ray->origin + range * ray->direction);
          ASSERT_TRUE(back);
          const std::optional<Eigen::Vector2d> reprojected = camera.ImgFromCam(*back);
          ASSERT_TRUE(reprojected);
          worst = std::max(worst, (*reprojected - pixel).norm());
          ++pixels;
        }
      }
    }
    EXPECT_EQ(pixels, 40 * 30 * 3);
    EXPECT_LT(worst, 1e-6) << PortTypeName(housing.type);  // px; achieved 1.2e-9 (the undistortion's)
  }
}

TEST(PortHousing, IndicesAllOneLeaveTheBareCamera) {
  for (PortHousing housing : {FlatPort(), DomePort()}) {
    housing.indices = {1, 1, 1};
    for (const Vector3d& direction : RandomDirections(60 * M_PI / 180, 200)) {
      const std::optional<Ray3d> ray = WaterRayOfAirDirection(housing, direction);
      ASSERT_TRUE(ray);
      EXPECT_LT((ray->direction - direction).norm(), 1e-12);
      EXPECT_LT(DistanceFromRay({Vector3d::Zero(), direction}, ray->origin), 1e-12);
      const std::optional<Vector3d> air = AirDirectionToPoint(housing, 4 * direction);
      ASSERT_TRUE(air);
      EXPECT_LT((*air - direction).norm(), 1e-12);
    }
  }
}

TEST(PortHousing, ACentredDomeKeepsTheCameraCentralAndAFlatPortDoesNot) {
  PortHousing dome = DomePort();
  dome.dome_centre.setZero();
  PortHousing flat = FlatPort();
  flat.interface_normal = Vector3d::UnitZ();
  for (const Vector3d& direction : RandomDirections(60 * M_PI / 180, 200)) {
    const std::optional<Ray3d> through_dome = WaterRayOfAirDirection(dome, direction);
    ASSERT_TRUE(through_dome);
    EXPECT_LT((through_dome->direction - direction).norm(), 1e-12);
  }
  // Behind a flat port, rays at 30 degrees in air leave at the smaller angle of Snell's law, from
  // origins off the central ray: two pixels' rays no longer meet at the camera centre.
  const Vector3d oblique(std::sin(M_PI / 6), 0, std::cos(M_PI / 6));
  const std::optional<Ray3d> ray = WaterRayOfAirDirection(flat, oblique);
  ASSERT_TRUE(ray);
  EXPECT_NEAR(std::asin(ray->direction.x()), std::asin(std::sin(M_PI / 6) / 1.334), 1e-12);
  EXPECT_GT(DistanceFromRay({Vector3d::Zero(), ray->direction}, ray->origin), 1e-3);
}

TEST(PortHousing, ProjectionDerivativesMatchNumericalOnes) {
  using Jet = ceres::Jet<double, kPortNumParams + 3>;
  for (const PortHousing& housing : {FlatPort(), DomePort()}) {
    const std::array<double, kPortNumParams> params = housing.Params();
    const Vector3d point(0.7, -0.4, 2.6);
    Jet params_jet[kPortNumParams];
    for (int i = 0; i < kPortNumParams; ++i) params_jet[i] = Jet(params[i], i);
    const Eigen::Matrix<Jet, 3, 1> point_jet(Jet(point.x(), 5), Jet(point.y(), 6), Jet(point.z(), 7));
    Eigen::Matrix<Jet, 3, 1> direction_jet;
    ASSERT_TRUE(AirDirectionThroughPort(housing.type, params_jet, housing.indices, point_jet, &direction_jet));
    for (int k = 0; k < kPortNumParams + 3; ++k) {
      const auto direction_at = [&](double step) {
        std::array<double, kPortNumParams> p = params;
        Vector3d x = point;
        (k < kPortNumParams ? p[k] : x[k - kPortNumParams]) += step;
        Vector3d direction;
        EXPECT_TRUE(AirDirectionThroughPort(housing.type, p.data(), housing.indices, x, &direction));
        return direction;
      };
      const double step = 1e-6;
      const Vector3d numeric = (direction_at(step) - direction_at(-step)) / (2 * step);
      for (int axis = 0; axis < 3; ++axis) {
        EXPECT_NEAR(direction_jet[axis].v[k], numeric[axis], 1e-6 * std::max(1.0, std::abs(numeric[axis])))
            << PortTypeName(housing.type) << " parameter " << k << " axis " << axis;
        EXPECT_NEAR(direction_jet[axis].a, direction_at(0)[axis], 1e-15);
      }
    }
  }
}

TEST(PortHousing, PointsInsideOrBehindThePortHaveNoProjection) {
  const PortHousing flat = FlatPort();
  EXPECT_FALSE(AirDirectionToPoint(flat, Vector3d(0, 0, 0.025)));  // within the glass
  EXPECT_FALSE(AirDirectionToPoint(flat, Vector3d(0.3, 0, -1)));    // behind the camera
  EXPECT_FALSE(WaterRayOfAirDirection(flat, Vector3d(1, 0, -0.1)));  // away from the port
  const PortHousing dome = DomePort();
  EXPECT_FALSE(AirDirectionToPoint(dome, Vector3d(0, 0, 0.03)));  // inside the dome
}

TEST(PortHousing, ParamsErrorNamesTheFieldAtFault) {
  PortHousing flat = FlatPort();
  flat.interface_normal = Vector3d(0, 0, 2);
  EXPECT_EQ(flat.ParamsError(), "interface_normal must be a unit vector");
  flat.interface_normal = -Vector3d::UnitZ();
  EXPECT_EQ(flat.ParamsError(), "interface_normal must point along the optical axis (z > 0)");
  flat = FlatPort();
  flat.glass_thickness = -0.01;
  EXPECT_EQ(flat.ParamsError(), "glass_thickness must be >= 0 m");
  PortHousing dome = DomePort();
  dome.dome_centre = Vector3d(0, 0, 0.06);
  EXPECT_EQ(dome.ParamsError(), "dome_centre must lie within dome_radius of the camera centre");
  dome = DomePort();
  dome.indices.water = 0.5;
  EXPECT_EQ(dome.ParamsError(), "n_water must be a refractive index >= 1");
  EXPECT_EQ(PortHousing{}.ParamsError(), "");
  EXPECT_EQ(PortTypeFromName("DOME_PORT"), PortType::kDome);
  EXPECT_FALSE(PortTypeFromName("dome"));
}

}  // namespace
}  // namespace uwsfm
