// PatchMatch stereo on views rendered of a textured plane (flat, and slanted as a slope is) and
// of a flat seafloor with a block on it, against the true depths and normals.

#include "dense/patch_match.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include "core/median.h"
#include "tests/geometry/looking_down.h"

namespace uwsfm {
namespace {

// Grey texture of the seafloor at (x, y) m: sinusoids of 5-25 cm in several directions.
double Texture(double x, double y) {
  static const double kWaves[][4] = {{0.05, 0.3, 1.0, 0.0}, {0.07, 1.9, 0.8, 1.0}, {0.11, 0.9, 0.7, 2.0},
                                     {0.17, 2.6, 0.6, 0.5}, {0.23, 1.3, 0.5, 1.5}, {0.09, 2.2, 0.6, 2.5}};
  double value = 0.5;
  for (const auto& [wavelength, angle, amplitude, phase] : kWaves) {
    value += 0.06 * amplitude * std::sin(2 * M_PI * (std::cos(angle) * x + std::sin(angle) * y) / wavelength + phase);
  }
  return value;
}

struct Plane {
  Eigen::Vector3d normal;  // world frame, unit
  double offset;           // normal . X = offset
};

// A camera at `centre`, looking straight down (image x east, y south).
StereoView LookingDown(const Eigen::Vector3d& centre, const StereoCamera& camera) {
  StereoView view;
  view.camera = camera;
  view.cam_from_world = testing::LookingDownFrom(centre, 0.0);
  return view;
}

// The ray (camera frame) a view's pixel (u, v) really sees along, by which it is rendered.
using TrueRay = std::function<PixelRay(double u, double v)>;

// Where a ray from `centre` along `ray` (world frame) meets a plane: the distance in units of
// `ray` (the depth, for a ray of camera z 1).
double RayToPlane(const Plane& plane, const Eigen::Vector3d& centre, const Eigen::Vector3d& ray) {
  return (plane.offset - plane.normal.dot(centre)) / plane.normal.dot(ray);
}

// A scene as a ray meets it: the depth along the ray (camera z 1) of the surface it hits.
using Scene = std::function<double(const Eigen::Vector3d& centre, const Eigen::Vector3d& ray)>;

Scene PlaneScene(const Plane& plane) {
  return [plane](const Eigen::Vector3d& centre, const Eigen::Vector3d& ray) { return RayToPlane(plane, centre, ray); };
}

// The view's image of the scene (3x3 samples per pixel), and the true depth per pixel.
std::vector<double> Render(const Scene& scene, int width, int height, const TrueRay& true_ray, StereoView* view) {
  view->image = cv::Mat(height, width, CV_32F);
  std::vector<double> depths(static_cast<std::size_t>(width) * height);
  const Rigid3d world_from_cam = view->cam_from_world.Inverse();
  const auto depth_at = [&](double u, double v, Eigen::Vector3d* point) {
    const PixelRay ray = true_ray(u, v);
    const Eigen::Vector3d origin = world_from_cam * ray.origin, direction = world_from_cam.rotation * ray.direction;
    const double along = scene(origin, direction);
    *point = origin + along * direction;
    return ray.origin.z() + along;  // direction.z is 1
  };
  Eigen::Vector3d point;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double sum = 0;
      for (int sy = 0; sy < 3; ++sy) {
        for (int sx = 0; sx < 3; ++sx) {
          depth_at(x + (sx + 0.5) / 3, y + (sy + 0.5) / 3, &point);
          sum += Texture(point.x(), point.y());
        }
      }
      view->image.at<float>(y, x) = static_cast<float>(sum / 9);
      depths[static_cast<std::size_t>(y) * width + x] = depth_at(x + 0.5, y + 0.5, &point);
    }
  }
  return depths;
}

// A flat seafloor (z = 0) with a block of `side` x `side` m, `height` m high, centred on the
// origin (a ray meets the box first if at all: the slab method).
Scene BlockScene(double side, double height) {
  return [side, height](const Eigen::Vector3d& centre, const Eigen::Vector3d& ray) {
    const Eigen::Vector3d low(-side / 2, -side / 2, 0), high(side / 2, side / 2, height);
    double enter = -1e300, leave = 1e300;
    for (int axis = 0; axis < 3; ++axis) {
      const double t1 = (low[axis] - centre[axis]) / ray[axis], t2 = (high[axis] - centre[axis]) / ray[axis];
      enter = std::max(enter, std::min(t1, t2));
      leave = std::min(leave, std::max(t1, t2));
    }
    return enter <= leave && leave > 0 ? enter : RayToPlane({Eigen::Vector3d::UnitZ(), 0.0}, centre, ray);
  };
}

struct Outcome {
  DepthMap map;
  double valid_fraction = 0;       // of the pixels measured
  double accurate_fraction = 0;    // of the same: those within 0.5% of the true depth
  double median_depth_error = 0;   // relative
  double p90_depth_error = 0;
  double median_normal_error_deg = 0;
};

// `measured(depths, x, y)`: whether pixel (x, y) of the true depth map counts.
using MeasuredPixel = std::function<bool(const std::vector<double>& depths, int x, int y)>;

// The views' pinhole: `width` x 0.75 `width` pixels, a 58-degree field of view.
Eigen::Matrix3d Intrinsics(int width) {
  Eigen::Matrix3d K;
  K << 0.9 * width, 0, width / 2.0, 0, 0.9 * width, (width * 3 / 4) / 2.0, 0, 0, 1;
  return K;
}

// How the views see: by default central pinholes; behind a port, rendered along the rays traced
// through it and matched with the camera given (its tables, or the pinhole alone).
struct Optics {
  std::function<StereoCamera(int width)> matched;
  std::function<TrueRay(int width)> rendered;
};

// The reference view at `altitude` m above the origin and four sources 0.35-0.45 m beside it,
// of `width` pixels across, against the scene's true depths and `normal` (world frame) over the
// pixels inside the window's border that `measured` picks.
Outcome MatchScene(const Scene& scene, const Eigen::Vector3d& normal, const DepthInitialization& initialization,
                   int threads, int width, PatchMatchOptions options, const MeasuredPixel& measured,
                   const Optics& optics = {}, double altitude = 3.0) {
  const int height = width * 3 / 4;
  const Eigen::Matrix3d K = Intrinsics(width);
  const StereoCamera camera = optics.matched ? optics.matched(width) : StereoCamera(K);
  const TrueRay true_ray = optics.rendered ? optics.rendered(width) : [K_inv = K.inverse()](double u, double v) {
    return PixelRay{Eigen::Vector3d::Zero(), K_inv * Eigen::Vector3d(u, v, 1)};
  };
  StereoView reference = LookingDown({0, 0, altitude}, camera);
  const std::vector<double> truth = Render(scene, width, height, true_ray, &reference);
  std::vector<StereoView> sources;
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(0.45, 0, altitude), Eigen::Vector3d(-0.45, 0, altitude),
                                        Eigen::Vector3d(0, 0.35, altitude), Eigen::Vector3d(0, -0.35, altitude)}) {
    sources.push_back(LookingDown(centre, camera));
    Render(scene, width, height, true_ray, &sources.back());
  }
  options.threads = threads;
  const DepthMap map = ComputeDepthMap(reference, sources, initialization, options);

  const Eigen::Vector3d normal_in_camera = (reference.cam_from_world.rotation * normal).normalized();
  std::vector<double> depth_errors, normal_errors;
  int inside = 0;
  for (int y = options.window_radius; y < height - options.window_radius; ++y) {
    for (int x = options.window_radius; x < width - options.window_radius; ++x) {
      if (!measured(truth, x, y)) continue;
      ++inside;
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      if (!(map.depth[i] > 0)) continue;
      depth_errors.push_back(std::abs(map.depth[i] - truth[i]) / truth[i]);
      const double cosine = std::abs(map.normal[i].cast<double>().dot(normal_in_camera));
      normal_errors.push_back(std::acos(std::min(cosine, 1.0)) * 180 / M_PI);
    }
  }
  Outcome outcome;
  outcome.map = map;
  outcome.valid_fraction = static_cast<double>(depth_errors.size()) / inside;
  outcome.accurate_fraction =
      static_cast<double>(std::count_if(depth_errors.begin(), depth_errors.end(), [](double e) { return e < 0.005; })) / inside;
  if (depth_errors.empty()) return outcome;
  outcome.median_depth_error = Median(depth_errors);
  std::sort(depth_errors.begin(), depth_errors.end());
  outcome.p90_depth_error = depth_errors[depth_errors.size() * 9 / 10];
  outcome.median_normal_error_deg = Median(normal_errors);
  std::printf("valid %.3f, within 0.5%% %.3f, depth error median %.5f p90 %.5f, normal error median %.2f deg\n", outcome.valid_fraction,
              outcome.accurate_fraction, outcome.median_depth_error, outcome.p90_depth_error, outcome.median_normal_error_deg);
  return outcome;
}

Outcome MatchPlane(const Plane& plane, const DepthInitialization& initialization, int threads = 2, int width = 200,
                   PatchMatchOptions options = {}) {
  return MatchScene(PlaneScene(plane), plane.normal, initialization, threads, width, options,
                    [](const std::vector<double>&, int, int) { return true; });
}

// Started at random in a range of 2-4.5 m (no plane known): the depths found by propagation,
// in four sweeps (one more than the default, which starts on the sparse model's plane).
// Achieved: 98.8% of the pixels, depth error median 0.014% and 90th percentile 0.039% of the
// depth, normals 0.65 degrees off (bounds about 2x).
TEST(PatchMatch, FindsTheDepthsAndNormalOfAFlatSeafloorFromRandomStarts) {
  DepthInitialization initialization;
  initialization.min_depth = 2.0;
  initialization.max_depth = 4.5;
  PatchMatchOptions options;
  options.iterations = 4;
  const Outcome outcome = MatchPlane({Eigen::Vector3d::UnitZ(), 0.0}, initialization, 2, 200, options);
  EXPECT_GT(outcome.valid_fraction, 0.95);
  EXPECT_LT(outcome.median_depth_error, 0.0003);
  EXPECT_LT(outcome.p90_depth_error, 0.0008);
  EXPECT_LT(outcome.median_normal_error_deg, 1.2);
}

// On smaller views (the sanitizers' builds run this too), the same map on one thread as on two,
// on one level and coarse to fine (a 3x3 window, so that 80x60 halves to 40x30).
TEST(PatchMatch, GivesTheSameMapOnAnyNumberOfThreads) {
  DepthInitialization initialization;
  initialization.min_depth = 2.0;
  initialization.max_depth = 4.5;
  PatchMatchOptions two_levels;
  two_levels.window_radius = 1;
  two_levels.window_step = 1;
  two_levels.coarsest_side = 40;
  for (const PatchMatchOptions& options : {PatchMatchOptions(), two_levels}) {
    const Outcome two_threads = MatchPlane({Eigen::Vector3d::UnitZ(), 0.0}, initialization, 2, 80, options);
    const Outcome one_thread = MatchPlane({Eigen::Vector3d::UnitZ(), 0.0}, initialization, 1, 80, options);
    EXPECT_GT(two_threads.valid_fraction, 0.9);
    EXPECT_EQ(one_thread.map.depth, two_threads.map.depth);
    EXPECT_EQ(one_thread.map.cost, two_threads.map.cost);
  }
}

// A slope of 20 degrees through the origin.
Plane Slope() { return {Eigen::Vector3d(std::sin(20 * M_PI / 180), 0, std::cos(20 * M_PI / 180)), 0.0}; }

// The reference view's search range, and the flat floor 3 m below it (in its frame) to start on,
// as the sparse model would fit a seafloor.
DepthInitialization StartedOnTheFlatFloor() {
  DepthInitialization initialization;
  initialization.min_depth = 2.0;
  initialization.max_depth = 4.5;
  initialization.plane_in_camera = Eigen::Hyperplane<double, 3>(Eigen::Vector3d(0, 0, -1), 3.0);
  return initialization;
}

// A slope of 20 degrees, started on the flat plane the sparse model would fit a seafloor with:
// the normals turn to the slope in the default three sweeps. Achieved: 98.8%, depth error median
// 0.063% and 90th percentile 0.23%, normals 2.7 degrees off (four sweeps: 0.027%, 0.080%, 1.2).
TEST(PatchMatch, TurnsTheSeafloorsPlaneToASlope) {
  const Outcome outcome = MatchPlane(Slope(), StartedOnTheFlatFloor());
  EXPECT_GT(outcome.valid_fraction, 0.95);
  EXPECT_LT(outcome.median_depth_error, 0.0013);
  EXPECT_LT(outcome.p90_depth_error, 0.0045);
  EXPECT_LT(outcome.median_normal_error_deg, 5.0);
}

// On views of 400x300 a pyramid of two levels matches at 200x150 first (windows spanning twice the
// floor, planes spreading twice as far a sweep), then refines each pixel in two sweeps at the
// full size: the 20-degree slope started flat, more accurately than three sweeps on one level.
// Achieved: 100% of the pixels, depth error median 0.018% and 90th percentile 0.059%, normals
// 1.2 degrees off, against 0.047%, 0.172% and 4.2 degrees on one level (bounds about 2x).
TEST(PatchMatch, CoarseToFineMatchesASlopeBetterThanOneLevel) {
  PatchMatchOptions two_levels, one_level;
  two_levels.coarsest_side = 200;
  one_level.coarsest_side = 0;
  const Outcome pyramid = MatchPlane(Slope(), StartedOnTheFlatFloor(), 2, 400, two_levels);
  const Outcome single = MatchPlane(Slope(), StartedOnTheFlatFloor(), 2, 400, one_level);
  EXPECT_GT(pyramid.valid_fraction, 0.95);
  EXPECT_LT(pyramid.median_depth_error, 0.00036);
  EXPECT_LT(pyramid.p90_depth_error, 0.0012);
  EXPECT_LT(pyramid.median_normal_error_deg, 2.4);
  EXPECT_LT(pyramid.median_depth_error, single.median_depth_error);
}

// A block 0.8 m wide and 0.3 m high on a flat seafloor (a boulder's top the seafloor's plane
// misses by 10% of the depth), in one sweep started on the floor's plane: with the sparse points
// the view sees (nine on the top, a grid on the floor) each pixel of the top also tries the plane
// through its nearest one, and nearly all of the top's pixels (those whose window lies on it)
// find its depth; without them, only what one sweep's random draws and propagation reach.
// Achieved: 100% within 0.5% of the depth with the points, 9.6% without (bounds: 95%, and 50%:
// the scene is one that the floor's plane alone does not solve).
TEST(PatchMatch, StartsReliefThePlaneMissesOnTheSparsePointsNearestInTheImage) {
  const double side = 0.8, block_height = 0.3;
  const DepthInitialization initialization = StartedOnTheFlatFloor();
  const Rigid3d cam_from_world = testing::LookingDownFrom({0, 0, 3}, 0.0);
  std::vector<Eigen::Vector3d> points;
  for (const double x : {-0.3, 0.0, 0.3}) {
    for (const double y : {-0.3, 0.0, 0.3}) points.push_back(cam_from_world * Eigen::Vector3d(x, y, block_height));
  }
  for (double x = -1.5; x <= 1.5; x += 0.5) {
    for (double y = -1.2; y <= 1.2; y += 0.4) {
      if (std::abs(x) > side / 2 + 0.1 || std::abs(y) > side / 2 + 0.1) points.push_back(cam_from_world * Eigen::Vector3d(x, y, 0));
    }
  }
  PatchMatchOptions options;
  options.iterations = 1;
  const int width = 200, margin = options.window_radius + 1;
  // The top's pixels whose window lies on the top.
  const MeasuredPixel on_top = [&](const std::vector<double>& depths, int x, int y) {
    if (x < margin || y < margin || x + margin >= width || y + margin >= width * 3 / 4) return false;
    for (const int dy : {-margin, margin}) {
      for (const int dx : {-margin, margin}) {
        const double depth = depths[static_cast<std::size_t>(y + dy) * width + x + dx];
        if (!(std::abs(depth - (3.0 - block_height)) < 1e-9)) return false;
      }
    }
    return true;
  };
  DepthInitialization with_points = initialization;
  with_points.points_in_camera = points;
  const Outcome seeded = MatchScene(BlockScene(side, block_height), Eigen::Vector3d::UnitZ(), with_points, 2, width, options, on_top);
  const Outcome unseeded = MatchScene(BlockScene(side, block_height), Eigen::Vector3d::UnitZ(), initialization, 2, width, options, on_top);
  EXPECT_GT(seeded.accurate_fraction, 0.95);
  EXPECT_LT(unseeded.accurate_fraction, 0.5);
}

// Behind the simulator's flat port (its normal tilted 2 degrees), views undistorted to the pinhole
// that is exact at 3 m (a survey's median range) of a 20-degree slope 1.5 m below them, matched
// in four sweeps: each pixel sees along its ray in water, up to a pixel or two off the
// pinhole's, and the views' offsets differ with the depth. Matched along those rays, the depths
// are as accurate as a central camera's; with the pinhole alone, the refraction left out biases
// them. Achieved: along the rays (median / p90) 0.020% / 0.075% of the depth, with the pinhole
// alone 0.21% / 0.37% (bounds about 2x, and the pinhole's at least five times the rays').
TEST(PatchMatch, BehindAFlatPortMatchesAlongTheRaysInWater) {
  PortHousing port;
  port.type = PortType::kFlat;
  port.interface_normal = Eigen::Vector3d(std::sin(0.035), 0, std::cos(0.035));
  port.interface_distance = 0.02;
  port.glass_thickness = 0.015;
  const double undistorted_at = 3.0, altitude = 1.5;
  Optics through_port;
  through_port.rendered = [&](int width) -> TrueRay {
    const Eigen::Matrix3d K_inv = Intrinsics(width).inverse();
    // Traced once for the five views (rendering is one view at a time).
    auto traced = std::make_shared<std::map<std::pair<double, double>, PixelRay>>();
    return [port, K_inv, undistorted_at, traced](double u, double v) {
      const auto [at, fresh] = traced->try_emplace({u, v});
      if (fresh) {
        const Eigen::Vector3d seen = undistorted_at * (K_inv * Eigen::Vector3d(u, v, 1)).normalized();
        const Ray3d water = *WaterRayOfAirDirection(port, *AirDirectionToPoint(port, seen));
        at->second = PixelRay{water.origin, water.direction / water.direction.z()};
      }
      return at->second;
    };
  };
  through_port.matched = [&](int width) {
    return StereoCamera::Refractive(Intrinsics(width), width, width * 3 / 4, port, undistorted_at, 1.0, 6.0, 2);
  };
  Optics pinhole_alone = through_port;
  pinhole_alone.matched = nullptr;
  DepthInitialization initialization;
  initialization.min_depth = 0.9;
  initialization.max_depth = 2.8;
  initialization.plane_in_camera = Eigen::Hyperplane<double, 3>(Eigen::Vector3d(0, 0, -1), altitude);
  const auto all = [](const std::vector<double>&, int, int) { return true; };
  PatchMatchOptions options;
  options.iterations = 4;
  const Outcome rays = MatchScene(PlaneScene(Slope()), Slope().normal, initialization, 2, 200, options, all, through_port, altitude);
  const Outcome pinhole = MatchScene(PlaneScene(Slope()), Slope().normal, initialization, 2, 200, options, all, pinhole_alone, altitude);
  EXPECT_GT(rays.valid_fraction, 0.95);
  EXPECT_LT(rays.median_depth_error, 0.0004);
  EXPECT_LT(rays.p90_depth_error, 0.0015);
  EXPECT_GT(pinhole.median_depth_error, 5 * rays.median_depth_error);
}

}  // namespace
}  // namespace uwsfm
