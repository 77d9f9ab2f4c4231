// The extract, match and normalize stages on simulated surveys with ground truth and on the
// real underwater images in ../shared/data.

#include <fstream>
#include <iostream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "features/color_normalization.h"
#include "features/extract_stage.h"
#include "features/match_stage.h"
#include "io/csv_table.h"
#include "io/ground_truth.h"
#include "io/database.h"
#include "io/image_list.h"
#include "io/priors_stage.h"
#include "io/workspace_images.h"
#include <opencv2/imgcodecs.hpp>
#include "sim/simulation.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::TempDir;


// Fraction of image 1's footprint (on the seafloor plane z = floor) that image 2 sees.
double FootprintOverlap(const Camera& camera, const Rigid3d& cam1_from_world, const Rigid3d& cam2_from_world,
                        double floor_z) {
  const Rigid3d world_from_cam1 = cam1_from_world.Inverse();
  int seen = 0, total = 0;
  for (int gy = 0; gy < 12; ++gy) {
    for (int gx = 0; gx < 16; ++gx) {
      const auto bearing = camera.CamFromImg(Eigen::Vector2d((gx + 0.5) * camera.width / 16, (gy + 0.5) * camera.height / 12));
      if (!bearing) continue;
      const Eigen::Vector3d direction = world_from_cam1.rotation * *bearing;
      if (direction.z() >= 0) continue;
      const Eigen::Vector3d origin = world_from_cam1.translation;
      const Eigen::Vector3d ground = origin + (floor_z - origin.z()) / direction.z() * direction;
      ++total;
      const auto pixel = camera.ImgFromCam(cam2_from_world * ground);
      seen += pixel && camera.IsInImage(*pixel);
    }
  }
  return total ? static_cast<double>(seen) / total : 0.0;
}

sim::SimulationOptions Survey(const std::string& preset, int images, int width, int height) {
  sim::SimulationOptions options = sim::PresetOptions(preset);
  options.approximate_images = images;
  options.width = width;
  options.height = height;
  return options;
}

ExtractOptions Extraction(const std::filesystem::path& root, int max_features) {
  ExtractOptions options;
  options.workspace.root = root;
  options.sift.max_features = max_features;
  return options;
}

TEST(FeaturesOnSimulatedSurvey, OverlappingPairsAreVerifiedWithCorrectInliers) {
  TempDir dir;
  const sim::SimulationOptions simulation = Survey("easy", 45, 640, 480);
  sim::RunSimulation(simulation, dir.path());
  PriorsOptions priors;
  priors.workspace.root = dir.path();
  RunPriors(priors);
  // The pipeline's order: colour normalization first. Without it the co-moving light makes
  // pairs from neighbouring lines (flown in opposite directions) look too different.
  NormalizeOptions normalization;
  normalization.workspace.root = dir.path();
  RunNormalize(normalization);
  ExtractOptions extraction = Extraction(dir.path(), 2500);
  extraction.use_normalized = true;
  const ExtractSummary extracted = RunExtract(extraction);
  EXPECT_TRUE(extracted.failed.empty());
  MatchOptions matching;
  matching.workspace.root = dir.path();
  const MatchSummary matched = RunMatch(matching);
  std::cout << "easy survey: " << matched.pairs << " pairs, " << matched.verified << " verified, "
            << matched.mean_inliers << " inliers each\n";

  Database database((dir / "database.db").string());
  const Camera camera = database.ReadAllCameras().front();
  const auto truth = ReadGroundTruthPoses((dir / "gt_poses.csv").string());
  const auto images = database.ReadAllImages();
  const ViewGraph graph = database.ReadViewGraph();
  int overlapping = 0, overlapping_verified = 0, overlapping_unselected = 0;
  std::size_t inliers = 0, correct = 0;
  for (std::size_t a = 0; a < images.size(); ++a) {
    for (std::size_t b = a + 1; b < images.size(); ++b) {
      const Rigid3d& cam1 = truth.at(images[a].name);
      const Rigid3d& cam2 = truth.at(images[b].name);
      const double floor_z = cam1.InverseTranslation().z() - simulation.trajectory.altitude_m;
      const double overlap = std::min(FootprintOverlap(camera, cam1, cam2, floor_z), FootprintOverlap(camera, cam2, cam1, floor_z));
      const ImagePair* pair = graph.FindPair(images[a].image_id, images[b].image_id);
      const bool verified = pair && pair->num_inliers >= matching.verification.min_inliers;
      if (overlap >= 0.3) {
        ++overlapping;
        overlapping_verified += verified;
        overlapping_unselected += pair == nullptr;
      }
      if (!verified) continue;
      // Every stored inlier against the true relative pose: epipolar error in pixels.
      const auto geometry = database.ReadTwoViewGeometry(images[a].image_id, images[b].image_id);
      const FeatureKeypoints k1 = database.ReadKeypoints(images[a].image_id), k2 = database.ReadKeypoints(images[b].image_id);
      const Rigid3d cam2_from_cam1 = cam2 * cam1.Inverse();
      const Eigen::Matrix3d essential = EssentialMatrix(cam2_from_cam1);
      for (const FeatureMatch& match : geometry->inlier_matches) {
        const auto f1 = camera.CamFromImg(Eigen::Vector2d(k1[match.point2D_idx1].x, k1[match.point2D_idx1].y));
        const auto f2 = camera.CamFromImg(Eigen::Vector2d(k2[match.point2D_idx2].x, k2[match.point2D_idx2].y));
        const Eigen::Vector3d normal = essential * *f1;
        ++inliers;
        correct += camera.MeanFocalLength() * std::abs(f2->dot(normal)) / normal.norm() < 4.0;
      }
    }
  }
  std::cout << overlapping << " pairs overlap by 30% or more, " << overlapping_verified << " of them verified; "
            << correct << " of " << inliers << " inliers within 4 px of the true epipolar geometry; "
            << overlapping_unselected << " overlapping pairs were not selected for matching\n";
  ASSERT_GT(overlapping, 50);
  EXPECT_GE(overlapping_verified, 0.95 * overlapping);
  EXPECT_GE(correct, 0.99 * inliers);
  EXPECT_TRUE(matched.images_without_verified_pair.empty());

  // Debian's COLMAP maps our database: the schema and the verified geometries are real.
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_END_WITHOUT("Debian's colmap is not installed: COLMAP mapping not checked");
  std::filesystem::create_directories(dir / "colmap");
  const auto mapped = testing::RunCommand(colmap + " mapper --database_path " + (dir / "database.db").string() +
                                          " --image_path " + (dir / "normalized").string() + " --output_path " +
                                          (dir / "colmap").string() + " --Mapper.num_threads 2");
  ASSERT_EQ(mapped.exit_code, 0) << mapped.output.substr(mapped.output.size() > 3000 ? mapped.output.size() - 3000 : 0);
  const auto analyzed = testing::RunCommand(colmap + " model_analyzer --path " + (dir / "colmap" / "0").string());
  std::cout << analyzed.output;
  EXPECT_NE(analyzed.output.find("Registered images: "), std::string::npos);
  const std::size_t at = analyzed.output.find("Registered images: ");
  EXPECT_GE(std::stoi(analyzed.output.substr(at + 19)), static_cast<int>(0.8 * images.size()));
}

// Verified inlier matches of a workspace's images, with or without normalization first.
std::size_t VerifiedInliers(const std::filesystem::path& root, bool normalize, PairingOptions pairing, int max_features) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(root.string() + "/database.db" + suffix);
  if (normalize) {
    NormalizeOptions options;
    options.workspace.root = root;
    options.overwrite = true;
    const NormalizeSummary summary = RunNormalize(options);
    std::cout << "  normalization: illumination non-uniformity " << summary.uniformity_before << " -> "
              << summary.uniformity_after << "\n";
    EXPECT_LT(summary.uniformity_after, summary.uniformity_before);
  }
  if (std::filesystem::exists(root / "nav.csv")) {
    PriorsOptions priors;
    priors.workspace.root = root;
    RunPriors(priors);
  }
  ExtractOptions extraction = Extraction(root, max_features);
  extraction.use_normalized = normalize;
  RunExtract(extraction);
  MatchOptions matching;
  matching.workspace.root = root;
  matching.pairing = pairing;
  const MatchSummary summary = RunMatch(matching);
  std::cout << "  " << (normalize ? "normalized" : "original") << ": " << summary.verified << " of " << summary.pairs
            << " pairs verified, " << summary.mean_inliers << " inliers each\n";
  return static_cast<std::size_t>(summary.verified * summary.mean_inliers + 0.5);
}

class NormalizationRaisesInliers : public ::testing::TestWithParam<std::string> {};

TEST_P(NormalizationRaisesInliers, OnSimulatedPreset) {
  TempDir dir;
  sim::SimulationOptions simulation = Survey(GetParam(), 40, 480, 360);
  simulation.trajectory.tracks = 3;  // the nodules preset flies 8 long lines: too many for a test
  simulation.square_area = false;
  sim::RunSimulation(simulation, dir.path());
  std::cout << GetParam() << ":\n";
  const std::size_t before = VerifiedInliers(dir.path(), false, {}, 1500);
  const std::size_t after = VerifiedInliers(dir.path(), true, {}, 1500);
  std::cout << GetParam() << ": verified inlier matches " << before << " before normalization, " << after << " after\n";
  EXPECT_GT(after, before);
}

INSTANTIATE_TEST_SUITE_P(Presets, NormalizationRaisesInliers, ::testing::Values("turbid", "nodules"));

TEST(NormalizationRaisesInliersOnRealImages, Haltbrekken) {
  const std::filesystem::path data = testing::SharedDataDir();
  if (data.empty() || !std::filesystem::is_directory(data / "haltbrekken" / "Left")) {
    UWSFM_SKIP_OR_FAIL("../shared/data/haltbrekken is absent: real-image check not run");
  }
  TempDir dir;
  std::filesystem::create_directory_symlink(data / "haltbrekken" / "Left", dir / "images");
  PairingOptions pairing;
  pairing.mode = PairingOptions::Mode::kSequential;
  pairing.window = 4;
  std::cout << "haltbrekken (54 real ROV frames, 1360x1024):\n";
  const std::size_t before = VerifiedInliers(dir.path(), false, pairing, 2000);
  const std::size_t after = VerifiedInliers(dir.path(), true, pairing, 2000);
  std::cout << "haltbrekken: verified inlier matches " << before << " before normalization, " << after << " after\n";
  EXPECT_GT(after, before);
}

TEST(FeaturesOnRealImages, MosaicExample5NearNadirSeafloor) {
  const std::filesystem::path data = testing::SharedDataDir();
  if (data.empty() || !std::filesystem::is_directory(data / "mosaic-example5")) {
    UWSFM_SKIP_OR_FAIL("../shared/data/mosaic-example5 is absent: real-image check not run");
  }
  // Six 4008x2672 frames in two strips (1-2-3, 4-5-6); detection at 1600 px keeps the test short.
  TempDir dir;
  std::filesystem::create_directory_symlink(data / "mosaic-example5", dir / "images");
  ExtractOptions extraction = Extraction(dir.path(), 4000);
  extraction.max_image_size = 1600;
  const ExtractSummary extracted = RunExtract(extraction);
  EXPECT_EQ(extracted.extracted, 6u);
  Database database((dir / "database.db").string());
  for (const FeatureKeypoint& keypoint : database.ReadKeypoints(1)) {
    EXPECT_LE(keypoint.x, 4008.0f);  // full-resolution pixels
    EXPECT_LE(keypoint.y, 2672.0f);
  }
  MatchOptions matching;
  matching.workspace.root = dir.path();
  matching.pairing.mode = PairingOptions::Mode::kExhaustive;
  const MatchSummary matched = RunMatch(matching);
  std::cout << "mosaic-example5: " << matched.verified << " of " << matched.pairs << " pairs verified, "
            << matched.mean_inliers << " inliers each\n";
  // Consecutive frames of each strip are verified (1-2 and 2-3 overlap little: 40 and 17
  // inliers when this was written; 4-5 and 5-6 several hundred), and the strips join (3-4).
  const ViewGraph graph = database.ReadViewGraph();
  for (const auto& [a, b] : std::vector<std::pair<image_t, image_t>>{{1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 6}}) {
    EXPECT_GE(graph.FindPair(a, b)->num_inliers, matching.verification.min_inliers) << a << "-" << b;
  }
  EXPECT_GE(graph.FindPair(5, 6)->num_inliers, 300);
  EXPECT_TRUE(matched.images_without_verified_pair.empty());
}

// A workspace whose images are symbolic links to files elsewhere (a read-only data set): the
// images keep their names, and nothing is written outside the workspace.
TEST(Normalize, LinkedImagesAreWrittenInsideTheWorkspaceAndTheirTargetsAreUntouched) {
  TempDir data, dir;
  sim::SimulationOptions simulation = Survey("easy", 0, 320, 240);
  simulation.trajectory.tracks = 1;
  simulation.trajectory.track_length_m = 3;
  sim::RunSimulation(simulation, data.path());
  std::filesystem::create_directories(dir / "linked" / "images");
  std::map<std::string, std::string> originals;
  for (const std::string& name : ListImages(data / "images")) {
    std::filesystem::create_symlink(data / "images" / name, dir / "linked" / "images" / name);
    originals[name] = testing::ReadText(data / "images" / name);
  }
  std::filesystem::create_directory_symlink(dir / "linked" / "images", dir / "images");  // a link to links
  for (const std::string& name : ListImages(dir / "images")) EXPECT_TRUE(originals.count(name)) << name;
  NormalizeOptions options;
  options.workspace.root = dir.path();
  const NormalizeSummary summary = RunNormalize(options);
  EXPECT_EQ(summary.written, originals.size());
  for (const auto& [name, bytes] : originals) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "normalized" / name)) << name;
    EXPECT_EQ(testing::ReadText(data / "images" / name), bytes) << name;
  }
  EXPECT_NE(testing::InputErrorOf([&] { PathInside(dir / "normalized", "../images/x.png"); }).find("leads out of"),
            std::string::npos);
}

TEST(Extract, CorruptTruncatedAndMissingImagesAreNamedAndSkipped) {
  TempDir dir;
  sim::SimulationOptions simulation = Survey("easy", 0, 320, 240);
  simulation.trajectory.tracks = 1;
  simulation.trajectory.track_length_m = 3;
  sim::RunSimulation(simulation, dir.path());
  const std::string png = testing::ReadText(dir / "images" / "img_00001.png");
  testing::WriteText(dir / "images" / "zero.png", "");
  testing::WriteText(dir / "images" / "truncated.png", png.substr(0, png.size() / 2));
  testing::WriteText(dir / "images" / "text.png", "not an image at all");
  const cv::Mat image = cv::Mat(240, 320, CV_8UC3, cv::Scalar(50, 100, 150));
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", image, jpeg);
  testing::WriteText(dir / "images" / "truncated.jpg", std::string(jpeg.begin(), jpeg.begin() + jpeg.size() / 2));
  cv::imwrite((dir / "images" / "small.png").string(), cv::Mat(100, 100, CV_8UC3, cv::Scalar(1, 2, 3)));
  {
    Database database((dir / "database.db").string());
    EnsureDatabaseImages(Workspace{dir.path()}, CameraModelId::kSimpleRadial, &database);
  }
  std::filesystem::remove(dir / "images" / "img_00002.png");  // listed in the database, gone from disk

  const ExtractSummary summary = RunExtract(Extraction(dir.path(), 500));
  std::vector<std::string> failed_names;
  for (const std::string& failure : summary.failed) failed_names.push_back(failure.substr(0, failure.find(':')));
  EXPECT_EQ(failed_names, (std::vector<std::string>{"img_00002.png", "small.png", "text.png", "truncated.jpg",
                                                    "truncated.png", "zero.png"}));
  EXPECT_EQ(summary.extracted, summary.num_images - 6);
  EXPECT_GT(summary.extracted, 2u);
  // A re-run keeps what is done and tries the failures again.
  const ExtractSummary again = RunExtract(Extraction(dir.path(), 500));
  EXPECT_EQ(again.already_done, summary.extracted);
  EXPECT_EQ(again.failed.size(), 6u);
}

}  // namespace
}  // namespace uwsfm
