// The kernels every SfM pipeline runs, each on its natural unit: SIFT and DSP-SIFT per
// megapixel, descriptor matching and 5-point RANSAC per image pair, P3P RANSAC per problem, one
// bundle-adjustment iteration per 1,000 images, pose-graph optimization per 10,000 vertices and
// spectral clustering per 10,000 images, PatchMatch stereo per image. Images come from the simulator (rendered once into the
// temp folder), the rest from seeded synthetic lawnmower surveys. Single-threaded unless the
// argument says otherwise, so figures compare across machines by core.
// Run: build/bin/kernels_benchmark (benchmarks/run.sh runs it and records its figures).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "core/median.h"
#include "core/view_graph.h"
#include "dense/patch_match.h"
#include "dense/undistortion.h"
#include "features/descriptor_matching.h"
#include "features/sift.h"
#include "geometry/absolute_pose.h"
#include "geometry/noncentral_relative_pose.h"
#include "geometry/two_view.h"
#include "io/calibration.h"
#include "mapper/bundle_adjustment.h"
#include "mapper/clustering.h"
#include "mapper/global_adjustment.h"
#include "pgo/pose_graph.h"
#include "sim/renderer.h"
#include "sim/simulation.h"
#include "sim/terrain.h"

namespace uwsfm {
namespace {

// Two consecutive images of a rendered `easy` survey at the given size, with its camera.
struct ImagePair {
  cv::Mat gray1, gray2;
  Camera camera;
};

const ImagePair& RenderedPair(int width, int height) {
  static std::map<std::pair<int, int>, ImagePair> pairs;
  auto [it, inserted] = pairs.try_emplace({width, height});
  if (!inserted) return it->second;
  sim::SimulationOptions options = sim::PresetOptions("easy");
  options.approximate_images = 12;
  options.width = width;
  options.height = height;
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("uwsfm_kernels_" + std::to_string(width) + "x" + std::to_string(height));
  if (!std::filesystem::exists(folder / "camera.yaml")) sim::RunSimulation(options, folder);
  std::vector<std::filesystem::path> images;
  for (const auto& entry : std::filesystem::directory_iterator(folder / "images")) images.push_back(entry.path());
  std::sort(images.begin(), images.end());
  it->second.gray1 = cv::imread(images.at(2).string(), cv::IMREAD_GRAYSCALE);
  it->second.gray2 = cv::imread(images.at(3).string(), cv::IMREAD_GRAYSCALE);
  it->second.camera = ReadCameraYaml((folder / "camera.yaml").string());
  return it->second;
}

void RunSift(benchmark::State& state, bool domain_size_pooling) {
  const ImagePair& pair = RenderedPair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  SiftOptions options;
  options.domain_size_pooling = domain_size_pooling;
  std::size_t features = 0;
  for (auto _ : state) {
    FeatureKeypoints keypoints;
    FeatureDescriptors descriptors;
    ExtractSift(pair.gray1, cv::Mat(), options, &keypoints, &descriptors);
    features = keypoints.size();
  }
  const double megapixels = pair.gray1.total() / 1e6;
  state.counters["features"] = static_cast<double>(features);
  state.counters["s_per_Mpx"] =
      benchmark::Counter(megapixels * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_Sift(benchmark::State& state) { RunSift(state, false); }
void BM_DspSift(benchmark::State& state) { RunSift(state, true); }
BENCHMARK(BM_Sift)->Args({640, 480})->Args({1600, 1200})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DspSift)->Args({640, 480})->Args({1600, 1200})->Unit(benchmark::kMillisecond)->UseRealTime();

// The features of a rendered pair (computed once per size).
struct PairFeatures {
  FeatureKeypoints keypoints1, keypoints2;
  DescriptorMatrix descriptors1, descriptors2;
  FeatureMatches matches;
};

const PairFeatures& Features(int width, int height) {
  static std::map<std::pair<int, int>, PairFeatures> cache;
  auto [it, inserted] = cache.try_emplace({width, height});
  if (!inserted) return it->second;
  const ImagePair& pair = RenderedPair(width, height);
  FeatureDescriptors descriptors1, descriptors2;
  ExtractSift(pair.gray1, cv::Mat(), SiftOptions(), &it->second.keypoints1, &descriptors1);
  ExtractSift(pair.gray2, cv::Mat(), SiftOptions(), &it->second.keypoints2, &descriptors2);
  it->second.descriptors1 = NormalizedDescriptors(descriptors1);
  it->second.descriptors2 = NormalizedDescriptors(descriptors2);
  it->second.matches = MatchDescriptors(it->second.descriptors1, it->second.descriptors2, DescriptorMatchOptions());
  return it->second;
}

void BM_MatchDescriptorsPerPair(benchmark::State& state) {
  const PairFeatures& features = Features(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  DescriptorMatchOptions options;
  options.method = state.range(2) ? DescriptorMatchOptions::Method::kFlann : DescriptorMatchOptions::Method::kExact;
  std::size_t matches = 0;
  for (auto _ : state) matches = MatchDescriptors(features.descriptors1, features.descriptors2, options).size();
  state.counters["features"] = static_cast<double>(features.keypoints1.size());
  state.counters["matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_MatchDescriptorsPerPair)
    ->ArgNames({"w", "h", "flann"})
    ->Args({640, 480, 0})
    ->Args({1600, 1200, 0})
    ->Args({1600, 1200, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Geometric verification of one pair's putative matches: the 5-point essential matrix in
// RANSAC (with the homography test and the parallax check of the match stage).
void BM_FivePointRansacPerPair(benchmark::State& state) {
  const PairFeatures& features = Features(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Camera& camera = RenderedPair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))).camera;
  std::size_t inliers = 0;
  for (auto _ : state) {
    inliers = EstimateTwoViewGeometry(camera, features.keypoints1, camera, features.keypoints2, features.matches,
                                      TwoViewOptions())
                  .inlier_matches.size();
  }
  state.counters["matches"] = static_cast<double>(features.matches.size());
  state.counters["inliers"] = static_cast<double>(inliers);
}
BENCHMARK(BM_FivePointRansacPerPair)->Args({640, 480})->Args({1600, 1200})->Unit(benchmark::kMillisecond)->UseRealTime();

// One registration: 500 correspondences of a camera 3 m above the seafloor, 1 px of noise,
// a given percentage of outliers.
void BM_P3pRansacPerProblem(benchmark::State& state) {
  std::mt19937 random(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1, 1);
  const Rigid3d cam_from_world(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                               Eigen::Vector3d(0.2, -0.1, 3.0));
  std::vector<Eigen::Vector3d> bearings, points;
  const double outliers = state.range(0) / 100.0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d point(2 * uniform(random), 1.5 * uniform(random), 0.3 * uniform(random));
    Eigen::Vector3d bearing = (cam_from_world * point).normalized();
    bearing = (bearing + Eigen::Vector3d(normal(random), normal(random), normal(random)) / 420.0).normalized();
    if (i < outliers * 500) bearing = Eigen::Vector3d(uniform(random), uniform(random), 1).normalized();
    bearings.push_back(bearing);
    points.push_back(point);
  }
  AbsolutePoseOptions options;
  options.max_error_rad = std::atan(4.0 / 420.0);
  std::size_t inliers = 0;
  for (auto _ : state) inliers = EstimateAbsolutePose(bearings, points, options)->inliers.size();
  state.counters["inliers"] = static_cast<double>(inliers);
}
BENCHMARK(BM_P3pRansacPerProblem)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();

// One pair's relative pose behind the simulator's flat port: 400 matches of a floor 1.5-4.5 m
// away seen from 0.6 m apart, 0.2 px of noise, 20% wrong. Solver 0: the verification's virtual
// camera (the rays' directions as central bearings, EstimateTwoViewGeometry with its homography
// test); 1: the generalized 17-point relative pose on the rays (EstimateNonCentralRelativePose).
void BM_RelativePoseBehindAFlatPort(benchmark::State& state) {
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 1280, 960, 833.4);
  camera.camera_id = 1;
  camera.housing = sim::SimulatedPort(PortType::kFlat);
  const Rigid3d cam1(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero());
  const Rigid3d cam2(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())) *
                         Eigen::Quaterniond(Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ())),
                     Eigen::Vector3d(-0.6, 0.05, 0.02));
  std::mt19937 random(5);
  std::uniform_real_distribution<double> x(0, 1280), y(0, 960), depth(1.5, 4.5), unit(0, 1);
  std::normal_distribution<double> noise(0, 0.2);
  FeatureKeypoints keypoints1, keypoints2;
  FeatureMatches matches;
  std::vector<Ray3d> rays1, rays2;
  while (matches.size() < 400) {
    const std::optional<Ray3d> ray = camera.RayFromImg(Eigen::Vector2d(x(random), y(random)));
    if (!ray) continue;
    const Eigen::Vector3d point = cam1.Inverse() * (ray->origin + depth(random) * ray->direction);
    const std::optional<Eigen::Vector2d> seen1 = camera.ImgFromPoint(cam1 * point);
    std::optional<Eigen::Vector2d> seen2 = camera.ImgFromPoint(cam2 * point);
    if (!seen1 || !seen2 || !camera.IsInImage(*seen2)) continue;
    if (unit(random) < 0.2) seen2 = Eigen::Vector2d(x(random), y(random));
    const Eigen::Vector2d pixel1 = *seen1 + Eigen::Vector2d(noise(random), noise(random));
    const Eigen::Vector2d pixel2 = *seen2 + Eigen::Vector2d(noise(random), noise(random));
    keypoints1.push_back({static_cast<float>(pixel1.x()), static_cast<float>(pixel1.y())});
    keypoints2.push_back({static_cast<float>(pixel2.x()), static_cast<float>(pixel2.y())});
    rays1.push_back(*camera.RayFromImg(pixel1));
    rays2.push_back(*camera.RayFromImg(pixel2));
    matches.push_back({static_cast<point2D_t>(matches.size()), static_cast<point2D_t>(matches.size())});
  }
  NonCentralRelativePoseOptions options;
  options.max_error_rad = camera.AngleOfPixels(TwoViewOptions{}.max_error_px);
  std::size_t inliers = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      inliers = EstimateTwoViewGeometry(camera, keypoints1, camera, keypoints2, matches, {}).inlier_matches.size();
    } else {
      const std::optional<NonCentralRelativePose> pose = EstimateNonCentralRelativePose(rays1, rays2, options);
      inliers = pose ? pose->inliers.size() : 0;
    }
  }
  state.counters["inliers"] = static_cast<double>(inliers);
}
BENCHMARK(BM_RelativePoseBehindAFlatPort)->ArgName("solver")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// A lawnmower survey: `lines` lines of `per_line` downward images 1 m apart, 2.5 m between
// lines, 3 m above a seafloor of points every 0.15 m (about 700 per image, tracks of about 6:
// the simulator's medium preset), with noisy poses and points and 6-DoF priors.
struct SyntheticSurvey {
  Reconstruction truth, noisy;
  std::map<image_t, PosePrior> priors;
};

SyntheticSurvey MakeSurvey(int num_images, bool with_points = true, PortType port = PortType::kNone) {
  const int lines = std::max(2, static_cast<int>(std::sqrt(num_images * 1.0 / 2.5)));
  const int per_line = (num_images + lines - 1) / lines;
  std::mt19937 random(11);
  std::normal_distribution<double> normal;
  SyntheticSurvey survey;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 420);
  camera.camera_id = 1;
  if (port != PortType::kNone) camera.housing = sim::SimulatedPort(port);
  survey.truth.AddCamera(camera);
  const Eigen::Quaterniond cam_from_world_rotation(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  std::map<std::pair<int, int>, std::vector<TrackElement>> tracks;  // by grid cell
  constexpr double kSpacing = 0.15;
  image_t id = 0;
  for (int line = 0; line < lines; ++line) {
    for (int k = 0; k < per_line && static_cast<int>(id) < num_images; ++k) {
      Image image;
      image.image_id = ++id;
      image.name = "img" + std::to_string(id);
      image.camera_id = 1;
      const Eigen::Vector3d centre(line % 2 ? per_line - k : k, 2.5 * line, 3.0);
      image.cam_from_world = Rigid3d(cam_from_world_rotation, -(cam_from_world_rotation * centre));
      for (int gx = static_cast<int>((centre.x() - 2.5) / kSpacing); with_points && gx * kSpacing < centre.x() + 2.5;
           ++gx) {
        for (int gy = static_cast<int>((centre.y() - 2) / kSpacing); gy * kSpacing < centre.y() + 2; ++gy) {
          const Eigen::Vector3d point(gx * kSpacing, gy * kSpacing, 0.05 * std::sin(gx * 0.7 + gy * 1.3));
          const auto pixel = camera.ImgFromPoint(image.cam_from_world * point);
          if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() > 640 || pixel->y() > 480) continue;
          Point2D point2D;
          point2D.xy = *pixel + 0.5 * Eigen::Vector2d(normal(random), normal(random));
          tracks[{gx, gy}].push_back({id, static_cast<point2D_t>(image.points2D.size())});
          image.points2D.push_back(point2D);
        }
      }
      survey.truth.AddImage(image);
      survey.truth.RegisterImage(id);
      PosePrior prior;
      prior.cam_from_world = image.cam_from_world;
      prior.cam_from_world.translation += 0.3 * Eigen::Vector3d(normal(random), normal(random), normal(random));
      prior.covariance = Matrix6d::Identity() * 0.09;
      survey.priors[id] = prior;
    }
  }
  for (const auto& [cell, track] : tracks) {
    if (track.size() < 2) continue;
    const Eigen::Vector3d xyz(cell.first * kSpacing, cell.second * kSpacing, 0.05 * std::sin(cell.first * 0.7 + cell.second * 1.3));
    survey.truth.AddPoint3D(xyz, track);
  }
  survey.noisy = survey.truth;
  for (const image_t image_id : survey.noisy.RegisteredImageIds()) {
    survey.noisy.GetImage(image_id).cam_from_world.translation += 0.02 * Eigen::Vector3d(normal(random), normal(random), normal(random));
  }
  return survey;
}

void BM_BundleAdjustmentIteration(benchmark::State& state) {
  const SyntheticSurvey survey = MakeSurvey(static_cast<int>(state.range(0)), true, static_cast<PortType>(state.range(2)));
  BundleAdjustmentOptions options;
  options.max_iterations = 1;
  options.threads = static_cast<int>(state.range(1));
  std::size_t residuals = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Reconstruction model = survey.noisy;
    state.ResumeTiming();
    residuals = RunBundleAdjustment(options, survey.priors, &model).residuals;
  }
  state.counters["images"] = static_cast<double>(survey.truth.NumRegisteredImages());
  state.counters["points"] = static_cast<double>(survey.truth.Points3D().size());
  state.counters["residuals"] = static_cast<double>(residuals);
}
// One Levenberg-Marquardt iteration, with the problem's set-up (which every adjustment pays);
// port 1 and 2: the camera behind the simulator's flat or dome port, every residual projected
// through it.
BENCHMARK(BM_BundleAdjustmentIteration)
    ->ArgNames({"images", "threads", "port"})
    ->Args({1000, 1, 0})
    ->Args({1000, 2, 0})
    ->Args({1000, 1, 1})
    ->Args({1000, 1, 2})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2);

// The global bundle adjustment of a whole survey to convergence, by the reduced camera system's
// solver: 0 sparse Schur (SuiteSparse's Cholesky), 1 ITERATIVE_SCHUR with SCHUR_JACOBI, 2 sparse
// Schur on the selected tracks (then the other points alone), 3 sparse Schur to a tolerance of
// 1e-10 (the minimum itself, to tell a solver that stops early). The start is what a merged model
// holds: centres 2 cm, rotations 0.2 degrees and points 1 cm off. The counters give the error
// left against the truth, so that the faster solver is also seen to be as accurate.
void BM_GlobalBundleAdjustment(benchmark::State& state) {
  const SyntheticSurvey survey = MakeSurvey(static_cast<int>(state.range(0)));
  Reconstruction start = survey.noisy;
  std::mt19937 random(17);
  std::normal_distribution<double> normal;
  for (const image_t image_id : start.RegisteredImageIds()) {
    const Eigen::Vector3d axis(normal(random), normal(random), normal(random));
    Image& image = start.GetImage(image_id);
    image.cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * M_PI / 180, axis.normalized())) *
                                    image.cam_from_world.rotation;
  }
  std::vector<point3D_t> point_ids;
  for (const auto& [point_id, point] : start.Points3D()) point_ids.push_back(point_id);
  std::sort(point_ids.begin(), point_ids.end());  // seeded noise in a fixed order
  for (const point3D_t point_id : point_ids) {
    start.GetPoint3D(point_id).xyz += 0.01 * Eigen::Vector3d(normal(random), normal(random), normal(random));
  }
  const int solver = static_cast<int>(state.range(1));
  BundleAdjustmentOptions options;
  options.threads = static_cast<int>(state.range(2));
  if (solver == 1) options.iterative_from_images = 1;
  if (solver == 3) {
    options.function_tolerance = 1e-10;
    options.max_iterations = 300;
  }
  TrackSelectionOptions selection;
  selection.above_observations = solver == 2 ? 0 : std::numeric_limits<std::size_t>::max();
  Reconstruction model;
  int iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    model = start;
    state.ResumeTiming();
    iterations = AdjustGlobally(options, selection, survey.priors, &model).poses.iterations;
  }
  double squared_centre_error = 0, rotation_error_deg = 0;
  for (const image_t image_id : model.RegisteredImageIds()) {
    const Image& truth = survey.truth.GetImage(image_id);
    const Image& adjusted = model.GetImage(image_id);
    squared_centre_error += (adjusted.CentreInWorld() - truth.CentreInWorld()).squaredNorm();
    rotation_error_deg += adjusted.cam_from_world.rotation.angularDistance(truth.cam_from_world.rotation) * 180 / M_PI;
  }
  const double images = static_cast<double>(model.NumRegisteredImages());
  state.counters["images"] = images;
  state.counters["iterations"] = iterations;
  state.counters["centre_rms_mm"] = 1000 * std::sqrt(squared_centre_error / images);
  state.counters["rotation_mean_deg"] = rotation_error_deg / images;
}
BENCHMARK(BM_GlobalBundleAdjustment)
    ->ArgNames({"images", "solver", "threads"})
    ->ArgsProduct({{1000, 2000}, {0, 1, 2, 3}, {2}})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

// The hierarchical mapper's pose graph: every image a vertex with a weak prior, an edge to every
// image within 3 m (sub-model relative poses: 1 cm and 0.1 degree of noise); the navigation's
// error independent (drift:0) or under the drift model (drift:1, the default).
void BM_PoseGraph(benchmark::State& state) {
  const SyntheticSurvey survey = MakeSurvey(static_cast<int>(state.range(0)), false);
  std::mt19937 random(13);
  std::normal_distribution<double> normal;
  PoseGraph graph;
  std::vector<image_t> ids = survey.truth.RegisteredImageIds();
  for (const image_t id : ids) {
    graph.cams_from_world[id] = survey.priors.at(id).cam_from_world;
    graph.priors[id] = survey.priors.at(id);
    graph.capture_order.push_back(id);
  }
  for (std::size_t a = 0; a < ids.size(); ++a) {
    const Image& first = survey.truth.GetImage(ids[a]);
    for (std::size_t b = a + 1; b < ids.size(); ++b) {
      const Image& second = survey.truth.GetImage(ids[b]);
      if ((first.CentreInWorld() - second.CentreInWorld()).norm() > 3.0) continue;
      RelativePoseEdge edge{ids[a], ids[b], second.cam_from_world * first.cam_from_world.Inverse(), 100};
      edge.cam2_from_cam1.translation += 0.01 * Eigen::Vector3d(normal(random), normal(random), normal(random));
      graph.edges.push_back(edge);
    }
  }
  PoseGraphOptions options;
  options.threads = 1;
  options.navigation_error.kind =
      state.range(1) ? NavigationErrorModel::Kind::kDrift : NavigationErrorModel::Kind::kIndependent;
  for (auto _ : state) {
    state.PauseTiming();
    PoseGraph solved = graph;
    state.ResumeTiming();
    OptimizePoseGraph(options, &solved);
  }
  state.counters["vertices"] = static_cast<double>(ids.size());
  state.counters["edges"] = static_cast<double>(graph.edges.size());
}
BENCHMARK(BM_PoseGraph)
    ->ArgsProduct({{10000}, {0, 1}})
    ->ArgNames({"", "drift"})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2);

// Normalized-cut clustering of the view graph of a survey (edges to every image within 3 m,
// weighted by a made-up inlier count that falls with distance).
void BM_SpectralClustering(benchmark::State& state) {
  const SyntheticSurvey survey = MakeSurvey(static_cast<int>(state.range(0)), false);
  ViewGraph graph;
  const std::vector<image_t> ids = survey.truth.RegisteredImageIds();
  for (std::size_t a = 0; a < ids.size(); ++a) {
    for (std::size_t b = a + 1; b < ids.size(); ++b) {
      const double distance =
          (survey.truth.GetImage(ids[a]).CentreInWorld() - survey.truth.GetImage(ids[b]).CentreInWorld()).norm();
      if (distance <= 3.0) graph.AddPair(ids[a], ids[b], 300, static_cast<int>(300 * (1 - distance / 3.5)));
    }
  }
  std::size_t clusters = 0;
  for (auto _ : state) clusters = ClusterViewGraph(graph, {}, ClusteringOptions()).size();
  state.counters["images"] = static_cast<double>(ids.size());
  state.counters["clusters"] = static_cast<double>(clusters);
}
BENCHMARK(BM_SpectralClustering)->Arg(10000)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// PatchMatch stereo per image: a depth map of a rendered seafloor view (the `easy` preset's
// terrain and appearance, a pinhole camera of the given size looking down from 3 m) against the
// four views 0.4 m along and across the line, on two threads; the search range that of the
// terrain below; on one level and coarse to fine from half the size. With port 1 the camera is
// behind the simulator's flat port, its images undistorted for 3 m, matched along the rays in
// water. Figures: s per image and per megapixel, the pixels with a depth and their relative
// depth error (median, 90th percentile) against the terrain along each pixel's ray.
void BM_PatchMatchPerImage(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  const sim::SimulationOptions options = sim::PresetOptions("easy");
  const sim::Terrain terrain(options.terrain, Eigen::Vector2d(-4, -4), Eigen::Vector2d(4, 4), 0.0, 1);
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, width, height, 0.8 * width);
  StereoCamera stereo_camera(PinholeIntrinsics(camera));
  std::optional<Undistorter> undistorter;
  if (state.range(3) != 0) {
    camera.housing = sim::SimulatedPort(PortType::kFlat);
    // The undistorted pinhole of the camera in water (UndistortedCamera scales it to the image).
    const Camera pinhole = UndistortedCamera(camera, 0.0);
    undistorter.emplace(camera, pinhole, 3.0);
    stereo_camera =
        StereoCamera::Refractive(PinholeIntrinsics(pinhole), width, height, camera.housing, 3.0, 1.5, 6.0, 2);
  }
  const sim::Renderer renderer(terrain, camera, options.appearance, 1);
  const Eigen::Quaterniond looking_down(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const auto view = [&](double x, double y) {
    StereoView stereo;
    const Eigen::Vector3d centre(x, y, terrain.Height(x, y) + 3.0);
    stereo.cam_from_world = Rigid3d(looking_down, -(looking_down * centre));
    stereo.camera = stereo_camera;
    cv::Mat rendered = renderer.Render(stereo.cam_from_world, 1), grey;
    if (undistorter) rendered = undistorter->Apply(rendered);
    cv::cvtColor(rendered, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(stereo.image, CV_32F, 1.0 / 255);
    return stereo;
  };
  const StereoView reference = view(0, 0);
  const std::vector<StereoView> sources = {view(0.4, 0), view(-0.4, 0), view(0, 0.4), view(0, -0.4)};
  DepthInitialization initialization;
  initialization.min_depth = 1.5;
  initialization.max_depth = 4.5;
  initialization.plane_in_camera = Eigen::Hyperplane<double, 3>(Eigen::Vector3d(0, 0, -1), 3.0);
  PatchMatchOptions patch_match;
  patch_match.threads = 2;
  patch_match.coarsest_side = state.range(2) > 1 ? width >> (state.range(2) - 1) : 0;  // levels - 1 halvings
  DepthMap map;
  for (auto _ : state) map = ComputeDepthMap(reference, sources, initialization, patch_match);
  // Against the terrain's depth along each pixel's ray.
  const Rigid3d world_from_cam = reference.cam_from_world.Inverse();
  std::vector<double> errors;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float depth = map.DepthAt(x, y);
      Eigen::Vector3d hit;
      const std::optional<PixelRay> ray = reference.camera.RayAt(x + 0.5, y + 0.5);
      if (!(depth > 0) || !ray ||
          !terrain.Intersect(world_from_cam * ray->origin, world_from_cam.rotation * ray->direction, &hit)) {
        continue;
      }
      const double truth = (reference.cam_from_world * hit).z();
      errors.push_back(std::abs(depth - truth) / truth);
    }
  }
  state.counters["valid_fraction"] = static_cast<double>(map.ValidPixels()) / (width * height);
  state.counters["depth_error_median"] = Percentile(errors, 0.5);
  state.counters["depth_error_p90"] = Percentile(errors, 0.9);
  state.counters["s_per_Mpx"] = benchmark::Counter(width * height / 1e6 * state.iterations(),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PatchMatchPerImage)
    ->ArgNames({"width", "height", "levels", "port"})
    ->Args({640, 480, 1, 0})
    ->Args({640, 480, 2, 0})
    ->Args({640, 480, 3, 0})
    ->Args({640, 480, 2, 1})
    ->Args({1600, 1200, 1, 0})
    ->Args({1600, 1200, 2, 0})
    ->Args({1600, 1200, 3, 0})
    ->Args({1600, 1200, 3, 1})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace uwsfm

BENCHMARK_MAIN();
