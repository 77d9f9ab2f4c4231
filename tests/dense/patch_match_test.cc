// PatchMatch stereo on views rendered of a textured plane (flat, and slanted as a slope is),
// against the plane's true depths and normal.

#include "dense/patch_match.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// A camera 3 m above the origin's plane at `centre`, looking straight down (image x east, y south).
StereoView LookingDown(const Eigen::Vector3d& centre, const Eigen::Matrix3d& K) {
  StereoView view;
  view.K = K;
  view.cam_from_world = testing::LookingDownFrom(centre, 0.0);
  return view;
}

// The view's image of the plane (3x3 samples per pixel), and the true depth per pixel.
std::vector<double> Render(const Plane& plane, int width, int height, StereoView* view) {
  view->image = cv::Mat(height, width, CV_32F);
  std::vector<double> depths(static_cast<std::size_t>(width) * height);
  const Eigen::Matrix3d K_inv = view->K.inverse();
  const Rigid3d world_from_cam = view->cam_from_world.Inverse();
  const Eigen::Vector3d centre = world_from_cam.translation;
  const auto intersect = [&](double u, double v) {
    const Eigen::Vector3d ray_cam = K_inv * Eigen::Vector3d(u, v, 1);
    const Eigen::Vector3d ray = world_from_cam.rotation * ray_cam;
    const double lambda = (plane.offset - plane.normal.dot(centre)) / plane.normal.dot(ray);
    return std::make_pair(Eigen::Vector3d(centre + lambda * ray), lambda);  // lambda: the depth (ray_cam.z = 1)
  };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double sum = 0;
      for (int sy = 0; sy < 3; ++sy) {
        for (int sx = 0; sx < 3; ++sx) {
          const Eigen::Vector3d point = intersect(x + (sx + 0.5) / 3, y + (sy + 0.5) / 3).first;
          sum += Texture(point.x(), point.y());
        }
      }
      view->image.at<float>(y, x) = static_cast<float>(sum / 9);
      depths[static_cast<std::size_t>(y) * width + x] = intersect(x + 0.5, y + 0.5).second;
    }
  }
  return depths;
}

struct Outcome {
  DepthMap map;
  double valid_fraction = 0;       // of the pixels inside the window's border
  double median_depth_error = 0;   // relative
  double p90_depth_error = 0;
  double median_normal_error_deg = 0;
};

// The reference view 3 m above the plane and four sources 0.35-0.45 m beside it, of
// `width` x 0.75 `width` pixels (a 58-degree field of view).
Outcome MatchPlane(const Plane& plane, const DepthInitialization& initialization, int threads = 2, int width = 200,
                   PatchMatchOptions options = {}) {
  const int height = width * 3 / 4;
  Eigen::Matrix3d K;
  K << 0.9 * width, 0, width / 2.0, 0, 0.9 * width, height / 2.0, 0, 0, 1;
  StereoView reference = LookingDown({0, 0, 3}, K);
  const std::vector<double> truth = Render(plane, width, height, &reference);
  std::vector<StereoView> sources;
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(0.45, 0, 3), Eigen::Vector3d(-0.45, 0, 3),
                                        Eigen::Vector3d(0, 0.35, 3), Eigen::Vector3d(0, -0.35, 3)}) {
    sources.push_back(LookingDown(centre, K));
    Render(plane, width, height, &sources.back());
  }
  options.threads = threads;
  const DepthMap map = ComputeDepthMap(reference, sources, initialization, options);

  const Eigen::Vector3d normal_in_camera = (reference.cam_from_world.rotation * plane.normal).normalized();
  std::vector<double> depth_errors, normal_errors;
  int inside = 0;
  for (int y = options.window_radius; y < height - options.window_radius; ++y) {
    for (int x = options.window_radius; x < width - options.window_radius; ++x, ++inside) {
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
  if (depth_errors.empty()) return outcome;
  outcome.median_depth_error = Median(depth_errors);
  std::sort(depth_errors.begin(), depth_errors.end());
  outcome.p90_depth_error = depth_errors[depth_errors.size() * 9 / 10];
  outcome.median_normal_error_deg = Median(normal_errors);
  std::printf("valid %.3f, depth error median %.5f p90 %.5f, normal error median %.2f deg\n", outcome.valid_fraction,
              outcome.median_depth_error, outcome.p90_depth_error, outcome.median_normal_error_deg);
  return outcome;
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

// On smaller views (the sanitizers' builds run this too), the same map on one thread as on two.
TEST(PatchMatch, GivesTheSameMapOnAnyNumberOfThreads) {
  DepthInitialization initialization;
  initialization.min_depth = 2.0;
  initialization.max_depth = 4.5;
  const Outcome two_threads = MatchPlane({Eigen::Vector3d::UnitZ(), 0.0}, initialization, 2, 80);
  const Outcome one_thread = MatchPlane({Eigen::Vector3d::UnitZ(), 0.0}, initialization, 1, 80);
  EXPECT_GT(two_threads.valid_fraction, 0.9);
  EXPECT_EQ(one_thread.map.depth, two_threads.map.depth);
  EXPECT_EQ(one_thread.map.cost, two_threads.map.cost);
}

// A slope of 20 degrees, started on the flat plane the sparse model would fit a seafloor with:
// the normals turn to the slope in the default three sweeps. Achieved: 98.8%, depth error median
// 0.063% and 90th percentile 0.23%, normals 2.7 degrees off (four sweeps: 0.027%, 0.080%, 1.2).
TEST(PatchMatch, TurnsTheSeafloorsPlaneToASlope) {
  const Eigen::Vector3d slope = Eigen::Vector3d(std::sin(20 * M_PI / 180), 0, std::cos(20 * M_PI / 180));
  DepthInitialization initialization;
  initialization.min_depth = 2.0;
  initialization.max_depth = 4.5;
  // The reference camera looks down from 3 m: the flat plane 3 m below it, in its frame.
  initialization.plane_in_camera = Eigen::Hyperplane<double, 3>(Eigen::Vector3d(0, 0, -1), 3.0);
  const Outcome outcome = MatchPlane({slope, 0.0}, initialization);
  EXPECT_GT(outcome.valid_fraction, 0.95);
  EXPECT_LT(outcome.median_depth_error, 0.0013);
  EXPECT_LT(outcome.p90_depth_error, 0.0045);
  EXPECT_LT(outcome.median_normal_error_deg, 5.0);
}

}  // namespace
}  // namespace uwsfm
