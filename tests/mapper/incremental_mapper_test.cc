#include "mapper/incremental_mapper.h"

#include <regex>

#include <gtest/gtest.h>

#include "geometry/alignment.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "io/ground_truth.h"
#include "mapper/evaluation.h"
#include "tests/mapper/survey_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

struct Trajectories {
  std::vector<Eigen::Vector3d> model, truth, navigation;
};

Trajectories Collect(const Reconstruction& model, const std::filesystem::path& root) {
  const auto truth = ReadGroundTruthPoses((root / "gt_poses.csv").string());
  const Database database((root / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  Trajectories trajectories;
  for (const image_t id : model.RegisteredImageIds()) {
    trajectories.model.push_back(model.GetImage(id).CentreInWorld());
    trajectories.truth.push_back(truth.at(model.GetImage(id).name).InverseTranslation());
    trajectories.navigation.push_back(priors.at(id).CentreInWorld());
  }
  return trajectories;
}

// The navigation's own ATE against the truth over the model's images (rigid alignment).
double NavigationAte(const Trajectories& t) {
  const auto truth_from_nav = EstimateRigid3d(t.navigation, t.truth);
  return AlignmentRmse(Sim3d(1.0, truth_from_nav->rotation, truth_from_nav->translation), t.navigation, t.truth);
}

// An `easy` survey of a few hundred images with the simulator's default navigation errors,
// simulated once for every test process of this binary (the tests only read it).
class IncrementalMapperOnSurvey : public ::testing::Test {
 protected:
  static const std::filesystem::path& Survey() {
    static const std::filesystem::path survey = testing::BuildOnce("incremental-mapper-survey", [](const auto& dir) {
      sim::SimulationOptions options = sim::PresetOptions("easy");
      options.approximate_images = 250;
      options.geometry.weak_image_fraction = 0;
      testing::SimulateSurveyWithPriors(options, dir);
    });
    return survey;
  }
};

TEST_F(IncrementalMapperOnSurvey, MetricModelBeatsTheNavigation) {
  const Database database((Survey() / "database.db").string());
  IncrementalMapperReport report;
  const Reconstruction model = RunIncrementalMapper(database, database.ReadAllPosePriors(), {}, {}, &report);
  EXPECT_EQ(report.registered, report.num_images) << "unregistered: " << report.unregistered.size();
  // Pixel noise 0.5 px; two-view geometries estimated from it (sim/geometry_only.h).
  EXPECT_LT(report.mean_reprojection_error_px, 0.75);  // achieved 0.52 px
  const auto truth = ReadGroundTruthPoses((Survey() / "gt_poses.csv").string());
  const auto error = EvaluateTrajectory(model, truth, /*metric=*/true, true);  // rigid: the model is metric
  ASSERT_TRUE(error.has_value());
  const double navigation_ate = NavigationAte(Collect(model, Survey()));
  std::cout << "ATE against ground truth: model " << error->ate_m << " m, navigation " << navigation_ate
            << " m; path length model/truth " << error->path_length_ratio << ", scale " << error->scale << ", RE "
            << report.mean_reprojection_error_px << " px, mean track length " << report.mean_track_length << " ("
            << report.completed_observations << " observations added by completion, " << report.merged_tracks
            << " points merged)\n";
  // The navigation's local errors are gone, and its scale error (percents: a DVL scale error
  // and a few USBL fixes) with them: the altimeter holds the scale. Achieved: ATE 0.033 m
  // (navigation 0.67 m), path length 0.996, scale 1.004.
  EXPECT_LT(error->ate_m, 0.065);
  EXPECT_LT(error->ate_m, 0.1 * navigation_ate);
  EXPECT_NEAR(error->path_length_ratio, 1.0, 0.008);
  EXPECT_NEAR(error->scale, 1.0, 0.008);
  // Tracks as long as COLMAP's triangulator makes them on this database (8.20, measured with
  // Debian's COLMAP 3.8; 8.19 achieved; 7.67 before tracks were completed and merged after each
  // adjustment and features matched in two images only left out).
  EXPECT_GT(report.mean_track_length, 7.95);

  // Debian's COLMAP reads the model and counts what we count.
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_END_WITHOUT("Debian's colmap is not installed: model_analyzer not checked");
  testing::TempDir sparse;
  WriteModelBinary(sparse.path(), model);
  const auto analyzed = testing::RunCommand(colmap + " model_analyzer --path " + sparse.path().string());
  ASSERT_EQ(analyzed.exit_code, 0) << analyzed.output;
  const auto number = [&](const std::string& label) {
    std::smatch match;
    return std::regex_search(analyzed.output, match, std::regex(label + ": ([0-9.]+)")) ? std::stod(match[1]) : -1.0;
  };
  EXPECT_EQ(number("Registered images"), report.registered);
  EXPECT_EQ(number("Points"), report.points);
  EXPECT_NEAR(number("Mean track length"), report.mean_track_length, 1e-4);
  EXPECT_NEAR(number("Mean reprojection error"), report.mean_reprojection_error_px, 1e-3);
}

TEST_F(IncrementalMapperOnSurvey, WithoutPriorsCorrectUpToASimilarity) {
  const Database database((Survey() / "database.db").string());
  IncrementalMapperReport report;
  const Reconstruction model = RunIncrementalMapper(database, {}, {}, {}, &report);
  EXPECT_GE(report.registered, report.num_images - 2);
  const Trajectories t = Collect(model, Survey());
  const auto truth_from_model = EstimateSim3d(t.model, t.truth);
  ASSERT_TRUE(truth_from_model.has_value());
  const double ate = AlignmentRmse(*truth_from_model, t.model, t.truth);
  std::cout << "ATE without priors after a similarity alignment: " << ate << " m\n";
  EXPECT_LT(ate, 0.0035);  // achieved 0.0017 m
}

TEST_F(IncrementalMapperOnSurvey, LooseAndWrongPriorsStillGiveACorrectModel) {
  const Database database((Survey() / "database.db").string());
  // Priors claiming 5 m and 10 degrees of uncertainty, their attitude 3 degrees off and their
  // positions a metre off, each in its own direction.
  std::map<image_t, PosePrior> priors = database.ReadAllPosePriors();
  for (auto& [id, prior] : priors) {
    const Eigen::Vector3d axis = Eigen::Vector3d(std::sin(id), std::cos(2.0 * id), std::sin(3.0 * id)).normalized();
    const Eigen::Vector3d centre = prior.CentreInWorld() + Eigen::Vector3d(std::cos(id), std::sin(id), 0);
    prior.cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(3 * M_PI / 180, axis)) * prior.cam_from_world.rotation;
    prior.cam_from_world.translation = -(prior.cam_from_world.rotation * centre);
    prior.covariance = Matrix6d::Zero();
    prior.covariance.diagonal() << Eigen::Vector3d::Constant(std::pow(10 * M_PI / 180, 2)), Eigen::Vector3d::Constant(25);
  }
  IncrementalMapperReport report;
  const Reconstruction model = RunIncrementalMapper(database, priors, {}, {}, &report);
  EXPECT_EQ(report.registered, report.num_images);
  EXPECT_LT(report.mean_reprojection_error_px, 0.75);  // achieved 0.52 px
  const auto truth = ReadGroundTruthPoses((Survey() / "gt_poses.csv").string());
  const auto error = EvaluateTrajectory(model, truth, /*metric=*/true, true);
  ASSERT_TRUE(error.has_value());
  std::cout << "with loose, wrong priors: ATE " << error->ate_m << " m, scale " << error->scale << ", RE "
            << report.mean_reprojection_error_px << " px\n";
  EXPECT_LT(error->ate_m, 0.047);  // achieved 0.023 m
  EXPECT_NEAR(error->scale, 1.0, 0.006);  // achieved 1.0028
}

// One survey line whose consecutive images overlap by 45%: no three images see one point, so
// P3P never registers a third image. Across the scene plane (the seafloor) every image is posed.
TEST(IncrementalMapperOnAChain, ImagesSharingPointsWithOneOtherArePosedAcrossTheScenePlane) {
  testing::TempDir dir;
  sim::SimulationOptions options = sim::PresetOptions("easy");
  options.square_area = false;
  options.trajectory.tracks = 1;
  options.trajectory.track_length_m = 24;
  options.trajectory.turns = false;
  options.trajectory.forward_overlap = 0.45;
  options.geometry.weak_image_fraction = 0;
  testing::SimulateSurveyWithPriors(options, dir.path());
  const Database database((dir.path() / "database.db").string());
  const auto truth = ReadGroundTruthPoses((dir.path() / "gt_poses.csv").string());

  IncrementalMapperOptions without_bridge;
  without_bridge.plane_bridge_min_inliers = 0;
  IncrementalMapperReport stopped;
  RunIncrementalMapper(database, {}, {}, without_bridge, &stopped);
  ASSERT_GE(stopped.num_images, 8u);
  EXPECT_LE(stopped.registered, stopped.num_images / 2);

  IncrementalMapperReport report;
  const Reconstruction model = RunIncrementalMapper(database, {}, {}, {}, &report);
  EXPECT_EQ(report.registered, report.num_images);
  const auto error = EvaluateTrajectory(model, truth, /*metric=*/false, true);
  ASSERT_TRUE(error.has_value());
  std::cout << stopped.registered << " of " << report.num_images << " by P3P alone; across the plane all, ATE "
            << error->ate_m << " m after a similarity\n";
  EXPECT_LT(error->ate_m, 0.034);  // achieved 0.017 m
}

}  // namespace
}  // namespace uwsfm
