#include "sim/simulation.h"

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "geometry/triangulation.h"
#include "io/calibration.h"
#include "io/csv_table.h"
#include "io/ground_truth.h"
#include "io/database.h"
#include "io/navigation.h"
#include "io/priors_stage.h"
#include "sim/options_json.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::ReadText;
using testing::TempDir;


sim::SimulationOptions SmallSurvey(const std::string& preset = "easy") {
  sim::SimulationOptions options = sim::PresetOptions(preset);
  options.trajectory.tracks = 2;
  options.trajectory.track_length_m = 6;
  options.width = 480;
  options.height = 360;
  return options;
}

// SIFT matches of two rendered images that pass the ratio test, as pixel pairs in COLMAP's
// convention (pixel centres at +0.5), with thresholds for low-contrast underwater images as the
// extract stage uses them; `keypoints` the first image's count.
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> RatioTestMatches(const std::filesystem::path& image1,
                                                                          const std::filesystem::path& image2,
                                                                          std::size_t* keypoints = nullptr) {
  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create(4000, 3, 0.02);
  std::vector<cv::KeyPoint> points[2];
  cv::Mat descriptors[2];
  for (int k = 0; k < 2; ++k) {
    const cv::Mat image = cv::imread((k == 0 ? image1 : image2).string(), cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(image.empty()) << (k == 0 ? image1 : image2);
    if (image.empty()) return {};
    sift->detectAndCompute(image, cv::noArray(), points[k], descriptors[k]);
  }
  if (keypoints) *keypoints = points[0].size();
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_L2).knnMatch(descriptors[0], descriptors[1], knn, 2);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> matches;
  for (const auto& candidates : knn) {
    if (candidates.size() < 2 || candidates[0].distance > 0.75 * candidates[1].distance) continue;
    const cv::Point2f& p1 = points[0][candidates[0].queryIdx].pt;
    const cv::Point2f& p2 = points[1][candidates[0].trainIdx].pt;
    matches.emplace_back(Eigen::Vector2d(p1.x + 0.5, p1.y + 0.5), Eigen::Vector2d(p2.x + 0.5, p2.y + 0.5));
  }
  return matches;
}

// The images and gt_poses.csv describe the same geometry: SIFT matches between consecutive
// images obey the true epipolar geometry to under a pixel.
TEST(Simulation, RenderedImagesAgreeWithGroundTruthPoses) {
  TempDir dir;
  sim::SimulationOptions options = SmallSurvey();
  options.width = 640;
  options.height = 480;
  const sim::SimulationSummary summary = sim::RunSimulation(options, dir.path());
  ASSERT_GE(summary.num_images, 10u);
  const Camera camera = ReadCameraYaml((dir / "camera.yaml").string());
  const auto truth = ReadGroundTruthPoses((dir / "gt_poses.csv").string());
  std::vector<double> errors_px;
  int pairs = 0;
  for (auto it = truth.begin(); std::next(it) != truth.end() && pairs < 5; ++it, ++pairs) {
    const auto next = std::next(it);
    std::size_t keypoints = 0;
    const auto matched = RatioTestMatches(dir / "images" / it->first, dir / "images" / next->first, &keypoints);
    ASSERT_GT(keypoints, 300u) << "too little texture for SIFT";
    const Rigid3d cam2_from_cam1 = next->second * it->second.Inverse();
    const Eigen::Matrix3d essential = EssentialMatrix(cam2_from_cam1);
    int matches = 0;
    for (const auto& [p1, p2] : matched) {
      const auto f1 = camera.CamFromImg(p1);
      const auto f2 = camera.CamFromImg(p2);
      if (!f1 || !f2) continue;
      const Eigen::Vector3d normal = essential * *f1;
      errors_px.push_back(camera.MeanFocalLength() * std::abs(f2->dot(normal)) / normal.norm());
      ++matches;
    }
    EXPECT_GT(matches, 100) << it->first;
  }
  std::nth_element(errors_px.begin(), errors_px.begin() + errors_px.size() / 2, errors_px.end());
  EXPECT_LT(errors_px[errors_px.size() / 2], 1.0);
}

// Rendered through a flat port: SIFT matches between consecutive images meet where the true
// poses put them only along the refracted rays. Triangulated from the rays of camera.yaml's
// housing and reprojected through it, they are within a few hundredths of a pixel; the camera
// alone (as if there were no port) puts them most of a pixel off.
TEST(Simulation, RenderedImagesThroughAFlatPortFollowItsRefraction) {
  TempDir dir;
  sim::SimulationOptions options = SmallSurvey();
  options.width = 640;
  options.height = 480;
  options.housing = sim::SimulatedPort(PortType::kFlat);
  const sim::SimulationSummary summary = sim::RunSimulation(options, dir.path());
  ASSERT_GE(summary.num_images, 8u);
  const Camera camera = ReadCameraYaml((dir / "camera.yaml").string());
  ASSERT_EQ(camera.housing.type, PortType::kFlat);
  EXPECT_FALSE(ReadCameraYaml((dir / "camera.inwater.yaml").string()).housing.IsRefractive());
  EXPECT_GT(summary.inwater_rms_px, 0.0);
  Camera bare = camera;
  bare.housing = PortHousing{};
  const auto truth = ReadGroundTruthPoses((dir / "gt_poses.csv").string());
  std::vector<double> refracted_px, bare_px;
  int pairs = 0;
  for (auto it = truth.begin(); std::next(it) != truth.end() && pairs < 4; ++it, ++pairs) {
    const auto next = std::next(it);
    const Rigid3d poses[2] = {it->second, next->second};
    for (const auto& [first, second] : RatioTestMatches(dir / "images" / it->first, dir / "images" / next->first)) {
      const Eigen::Vector2d pixels[2] = {first, second};
      for (const Camera* model : {&camera, static_cast<const Camera*>(&bare)}) {
        std::vector<BearingObservation> rays;
        for (int k = 0; k < 2; ++k) {
          const std::optional<Ray3d> ray = model->RayFromImg(pixels[k]);
          if (ray) rays.push_back({poses[k], ray->direction, ray->origin});
        }
        if (rays.size() < 2) continue;
        const std::optional<Eigen::Vector3d> point = TriangulatePoint(rays);
        if (!point) continue;
        double error = 0;
        for (int k = 0; k < 2; ++k) {
          const std::optional<Eigen::Vector2d> reprojected = model->ImgFromPoint(poses[k] * *point);
          error = std::max(error, reprojected ? (*reprojected - pixels[k]).norm() : 1e3);
        }
        (model == &camera ? refracted_px : bare_px).push_back(error);
      }
    }
  }
  ASSERT_GT(refracted_px.size(), 400u);
  const auto median = [](std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  };
  EXPECT_LT(median(refracted_px), 0.07);  // achieved 0.034 px
  EXPECT_GT(median(bare_px), 0.45);       // 0.91 px
}

TEST(Simulation, NavigationErrorHasTheConfiguredSizeAndGrowsBetweenFixes) {
  sim::SimulationOptions options = sim::PresetOptions("easy");
  options.navigation.usbl_interval_s = 1e9;  // one fix at the start, then dead reckoning only
  options.navigation.heading_bias_deg = 2.0;
  options.navigation.usbl_noise_m = 0.0;
  options.navigation.velocity_noise_mps = 0.0;
  const Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  const sim::Terrain terrain(options.terrain, {-10, -10}, {60, 60}, -50, 1);
  const auto truth = sim::PlanLawnmower(options.trajectory, camera, terrain, 2);
  const auto navigation = sim::SimulateNavigation(truth, options.navigation, 3);
  // Dead reckoning with a 2-degree heading bias and 1% scale error drifts by about
  // hypot(sin 2deg, 0.01) = 3.6% of the distance travelled from the start.
  double travelled = 0;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Eigen::Vector3d& true_position = truth[i].world_from_body.translation;
    travelled += (true_position - truth[i - 1].world_from_body.translation).head<2>().norm();
    const Eigen::Vector2d start = truth[0].world_from_body.translation.head<2>();
    const double error = (navigation[i].position_world.head<2>() - true_position.head<2>()).norm();
    const double from_start = (true_position.head<2>() - start).norm();
    EXPECT_NEAR(error, 0.0357 * from_start, 0.002 * travelled + 0.01) << i;
    // The stated std covers the drift since the fix.
    EXPECT_NEAR(navigation[i].position_std_m->x(), 0.0357 * travelled, 0.003 * travelled + 0.01);
  }
  ASSERT_GT(travelled, 100.0);

  // With fixes every 40 s the error stays bounded and is pulled back at each fix.
  options.navigation = sim::NavigationErrorOptions();
  const auto fixed = sim::SimulateNavigation(truth, options.navigation, 3);
  double squared = 0, worst = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double error = (fixed[i].position_world - truth[i].world_from_body.translation).head<2>().norm();
    squared += error * error;
    worst = std::max(worst, error);
    EXPECT_LT(std::abs(fixed[i].position_world.z() - truth[i].world_from_body.translation.z()), 0.1);
  }
  const double rmse = std::sqrt(squared / truth.size());
  EXPECT_GT(rmse, 0.2);  // locally wrong
  EXPECT_LT(worst, 3.0 * options.navigation.usbl_noise_m);  // globally reasonable
}

TEST(Simulation, DeterministicWhateverTheThreadCount) {
  TempDir one, two;
  sim::SimulationOptions options = SmallSurvey("turbid");
  options.threads = 1;
  sim::RunSimulation(options, one.path());
  options.threads = 2;
  sim::RunSimulation(options, two.path());
  for (const char* file : {"nav.csv", "gt_poses.csv", "camera.yaml", "rig.yaml", "sim.json"}) {
    EXPECT_EQ(ReadText(one / file), ReadText(two / file)) << file;
  }
  int images = 0;
  for (const auto& entry : std::filesystem::directory_iterator(one / "images")) {
    EXPECT_EQ(ReadText(entry.path()), ReadText(two / "images" / entry.path().filename().string()));
    ++images;
  }
  EXPECT_GT(images, 5);
  // A different seed gives a different survey.
  TempDir other;
  options.seed = 2;
  sim::RunSimulation(options, other.path());
  EXPECT_NE(ReadText(one / "images" / "img_00001.png"), ReadText(other / "images" / "img_00001.png"));
}

TEST(Simulation, WritesAWorkspaceThePriorsStageReads) {
  TempDir dir;
  sim::SimulationOptions options = SmallSurvey();
  const auto summary = sim::RunSimulation(options, dir.path());
  PriorsOptions priors;
  priors.workspace.root = dir.path();
  const PriorsSummary result = RunPriors(priors);
  EXPECT_EQ(result.num_images, summary.num_images);
  EXPECT_EQ(result.with_attitude, summary.num_images);
  EXPECT_FALSE(result.guessed_camera);
  EXPECT_NEAR(*result.origin_lat_deg, options.origin_lat_deg, 1e-4);
  // The navigation's own error against the truth: what the mapper must beat.
  const auto truth = ReadGroundTruthPoses((dir / "gt_poses.csv").string());
  Database database((dir / "database.db").string());
  double squared = 0;
  for (const DatabaseImage& image : database.ReadAllImages()) {
    const PosePrior prior = *database.ReadPosePrior(image.image_id);
    squared += (prior.CentreInWorld() - truth.at(image.name).InverseTranslation()).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(squared / truth.size()), summary.navigation_rmse_m, 0.02);
  EXPECT_GT(summary.navigation_rmse_m, 0.05);
}

TEST(Simulation, GeometryOnlySurveyIsAMappableDatabase) {
  TempDir dir;
  sim::SimulationOptions options = sim::PresetOptions("easy");
  options.geometry_only = true;
  options.approximate_images = 200;
  const sim::SimulationSummary summary = sim::RunSimulation(options, dir.path());
  EXPECT_NEAR(static_cast<double>(summary.num_images), 200, 40);
  EXPECT_FALSE(std::filesystem::exists(dir / "images"));
  Database database((dir / "database.db").string());
  EXPECT_EQ(database.NumImages(), summary.num_images);
  const ViewGraph graph = database.ReadViewGraph();
  EXPECT_EQ(graph.NumPairs(), summary.geometry.num_pairs);
  EXPECT_GT(summary.geometry.mean_keypoints, 300);
  // Each pair's geometry was estimated from its own noisy keypoints, as `match` verifies: close
  // to the true relative pose, not it; the outlier matches were mostly rejected.
  const auto truth = ReadGroundTruthPoses((dir / "gt_poses.csv").string());
  const Camera camera = database.ReadAllCameras().front();
  const auto images = database.ReadAllImages();
  const auto true_cam2_from_cam1 = [&](const ImagePair& pair) {
    return truth.at(images[pair.image_id2 - 1].name) * truth.at(images[pair.image_id1 - 1].name).Inverse();
  };
  std::vector<double> direction_errors, rotation_errors_deg;
  std::size_t inliers = 0, matches = 0;
  for (const auto& [pair_id, pair] : graph.Pairs()) {
    const auto geometry = database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2);
    ASSERT_TRUE(geometry.has_value());
    inliers += geometry->inlier_matches.size();
    matches += database.ReadMatches(pair.image_id1, pair.image_id2).size();
    const Rigid3d truth_2_from_1 = true_cam2_from_cam1(pair);
    direction_errors.push_back((geometry->cam2_from_cam1.translation - truth_2_from_1.translation.normalized()).norm());
    rotation_errors_deg.push_back(geometry->cam2_from_cam1.rotation.angularDistance(truth_2_from_1.rotation) * 180 / M_PI);
    const FeatureKeypoints k1 = database.ReadKeypoints(pair.image_id1);
    for (const FeatureMatch& match : geometry->inlier_matches) {
      EXPECT_TRUE(camera.IsInImage(Eigen::Vector2d(k1[match.point2D_idx1].x, k1[match.point2D_idx1].y)));
    }
  }
  std::sort(direction_errors.begin(), direction_errors.end());
  std::sort(rotation_errors_deg.begin(), rotation_errors_deg.end());
  const std::size_t n = direction_errors.size();
  const double off_by_5_deg =
      static_cast<double>(rotation_errors_deg.end() - std::upper_bound(rotation_errors_deg.begin(), rotation_errors_deg.end(), 5.0)) / n;
  std::printf("%zu pairs: translation direction error median %.4f; rotation error median %.3f deg, %.1f%% of the pairs "
              "more than 5 deg off; %.1f%% of the matches inliers (10%% outliers added)\n",
              n, direction_errors[n / 2], rotation_errors_deg[n / 2], 100 * off_by_5_deg, 100.0 * inliers / matches);
  // Achieved at 200 images: 0.0048, 0.42 degrees, 10.3% (wide-baseline pairs at the edge of the
  // overlap, a strip of 18 to 75 matches on a near-planar floor), 91.3%.
  EXPECT_GT(direction_errors[n / 2], 1e-6);  // estimated, not the truth
  EXPECT_LT(direction_errors[n / 2], 0.01);
  EXPECT_LT(rotation_errors_deg[n / 2], 0.8);
  EXPECT_LT(off_by_5_deg, 0.2);
  EXPECT_LT(static_cast<double>(inliers) / matches, 0.93);  // 1 / 1.1 of the matches are true

  // The truth on request: the true relative pose of every pair.
  sim::SimulationOptions exact = options;
  exact.geometry.true_geometry = true;
  TempDir exact_dir;
  sim::RunSimulation(exact, exact_dir.path());
  const Database exact_database((exact_dir / "database.db").string());
  const ViewGraph exact_graph = exact_database.ReadViewGraph();
  ASSERT_GT(exact_graph.NumPairs(), 0u);
  for (const auto& [pair_id, pair] : exact_graph.Pairs()) {
    const auto geometry = exact_database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2);
    ASSERT_TRUE(geometry.has_value());
    const Rigid3d truth_2_from_1 = true_cam2_from_cam1(pair);
    EXPECT_LT((geometry->cam2_from_cam1.translation - truth_2_from_1.translation.normalized()).norm(), 1e-9);
  }
  // `uwsfm priors` takes the image list from the database.
  PriorsOptions priors;
  priors.workspace.root = dir.path();
  EXPECT_EQ(RunPriors(priors).with_prior, summary.num_images);
}

TEST(Simulation, OverridesReachEveryParameterAndAreChecked) {
  sim::SimulationOptions options = sim::PresetOptions("nodules");
  EXPECT_EQ(options.seafloor_depth_m, 4100);
  sim::ApplyOverride("appearance.backscatter_per_m=0.3", &options);
  sim::ApplyOverride("trajectory.cross_track=true", &options);
  sim::ApplyOverride("terrain.sediment_rgb=[0.1,0.2,0.3]", &options);
  EXPECT_EQ(options.appearance.backscatter_per_m, 0.3);
  EXPECT_TRUE(options.trajectory.cross_track);
  EXPECT_EQ(options.terrain.sediment_rgb, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_THROW(sim::ApplyOverride("appearance.nonsense=1", &options), InputError);
  EXPECT_THROW(sim::ApplyOverride("trajectory.tracks=many", &options), InputError);
  EXPECT_THROW(sim::ApplyOverride("trajectory", &options), InputError);
  EXPECT_THROW(sim::PresetOptions("murky"), InputError);
  // The port too: a dome decentred by --set, and one the camera is outside of refused by name.
  options.housing = sim::SimulatedPort(PortType::kDome);
  sim::ApplyOverride("housing.dome_centre=[0.005,0,0]", &options);
  EXPECT_EQ(options.housing.dome_centre, Eigen::Vector3d(0.005, 0, 0));
  EXPECT_THROW(sim::ApplyOverride("housing.type=WEDGE", &options), InputError);
  sim::SimulationOptions outside = options;
  sim::ApplyOverride("housing.dome_centre=[0,0,0.06]", &outside);
  TempDir dir;
  EXPECT_EQ(testing::InputErrorOf([&] { sim::RunSimulation(outside, dir.path()); }),
            "housing (--port, --set housing.*): dome_centre must lie within dome_radius of the camera centre");
  // sim.json round-trips every field.
  const sim::SimulationOptions back = sim::FromJson(sim::ToJson(options));
  EXPECT_EQ(sim::ToJson(back), sim::ToJson(options));
}

}  // namespace
}  // namespace uwsfm
