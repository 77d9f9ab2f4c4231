// The navigation priors against the truth (issue #29): what they add (a metric, geo-referenced
// model) and what they must not take on (the navigation's drift, bending the model's shape).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "io/database.h"
#include "io/ground_truth.h"
#include "mapper/evaluation.h"
#include "mapper/hierarchical_mapper.h"
#include "mapper/incremental_mapper.h"
#include "tests/mapper/survey_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

// The 200-image `medium` survey with the navigation of a preset (sim/navigation_error.h),
// without its USBL fixes where asked, from the simulator's seed.
std::filesystem::path SurveyWithNavigation(const std::string& navigation, bool without_fixes = false,
                                           std::uint64_t seed = 1) {
  const std::string name = "navigation-" + navigation + (without_fixes ? "-unfixed" : "") +
                           (seed != 1 ? "-seed" + std::to_string(seed) : "") + "-survey";
  return testing::BuildOnce(name, [&](const auto& dir) {
    sim::SimulationOptions options = sim::PresetOptions("medium");
    options.approximate_images = 200;
    options.seed = seed;
    sim::ApplyNavigationPreset(navigation, &options.navigation);
    if (without_fixes) options.navigation.usbl_interval_s = 0;
    testing::SimulateSurveyWithPriors(options, dir);
  });
}

HierarchicalMapperOptions WithModel(NavigationErrorModel::Kind kind, bool altimeter = true) {
  HierarchicalMapperOptions options;
  // As the map stage does: one bundle-adjustment setting for the clusters and the merged model.
  options.local.bundle_adjustment.navigation_error.kind = kind;
  options.local.bundle_adjustment.use_altitude_priors = altimeter;
  options.global.bundle_adjustment = options.local.bundle_adjustment;
  options.global_ba = options.local.bundle_adjustment;
  return options;
}

struct Mapped {
  Reconstruction model;
  TrajectoryError error;
  HierarchicalMapperReport report;
};

Mapped MapWithPriors(const std::filesystem::path& survey, const std::map<image_t, PosePrior>& priors,
                     NavigationErrorModel::Kind kind, bool altimeter = true) {
  const Database database((survey / "database.db").string());
  Mapped mapped;
  const testing::TempDir jobs;
  mapped.model = RunHierarchicalMapper(database, priors, WithModel(kind, altimeter), jobs.path(), &mapped.report);
  const auto error = EvaluateTrajectory(mapped.model, ReadGroundTruthPoses((survey / "gt_poses.csv").string()), true, true);
  EXPECT_TRUE(error);
  if (error) mapped.error = *error;
  return mapped;
}

// The true poses of the images `model` registered: two models' shapes compared on the same images.
std::map<std::string, Rigid3d> TruthOfRegistered(const Reconstruction& model, const std::map<std::string, Rigid3d>& truth) {
  std::map<std::string, Rigid3d> registered;
  for (const image_t id : model.RegisteredImageIds()) {
    const std::string& name = model.GetImage(id).name;
    if (truth.count(name)) registered.emplace(name, truth.at(name));
  }
  return registered;
}

// The navigation's camera-centre RMSE against the truth.
double NavigationRmse(const std::filesystem::path& survey, const std::map<image_t, PosePrior>& priors) {
  const Database database((survey / "database.db").string());
  const auto truth = ReadGroundTruthPoses((survey / "gt_poses.csv").string());
  double sum = 0;
  int count = 0;
  for (const DatabaseImage& image : database.ReadAllImages()) {
    if (!priors.count(image.image_id) || !truth.count(image.name)) continue;
    sum += (priors.at(image.image_id).CentreInWorld() - truth.at(image.name).InverseTranslation()).squaredNorm();
    ++count;
  }
  return std::sqrt(sum / count);
}

TEST(NavigationPriorsOnSurvey, ARandomWalkNavigationGivesTheFrameAndScaleAndItsOwnParameters) {
  const std::filesystem::path survey = SurveyWithNavigation("random-walk");
  const Database database((survey / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  const Mapped drift = MapWithPriors(survey, priors, NavigationErrorModel::Kind::kDrift);
  const Mapped independent = MapWithPriors(survey, priors, NavigationErrorModel::Kind::kIndependent);
  const Mapped without_altimeter = MapWithPriors(survey, priors, NavigationErrorModel::Kind::kDrift, false);
  const double navigation = NavigationRmse(survey, priors);
  const DriftParameters& estimated = *drift.report.global_ba_drift;
  std::printf("navigation RMSE %.3f m; shape (similarity ATE): drift %.2f mm, independent %.2f mm; metric ATE %.4f / %.4f m; "
              "scale %.4f / %.4f, without the altimeter %.4f; estimated q %.4f m/sqrt(m), L %.0f m\n",
              navigation, 1e3 * drift.error.similarity_ate_m, 1e3 * independent.error.similarity_ate_m,
              drift.error.unaligned_ate_m, independent.error.unaligned_ate_m, drift.error.scale, independent.error.scale,
              without_altimeter.error.scale, estimated.random_walk_m_per_sqrt_m, estimated.correlation_length_m);
  // Achieved: navigation 0.235 m; shape 2.39 mm with the drift model, 2.42 independent (against
  // the shape without priors: the next test); metric 0.032 m against 0.111 independent (0.14x
  // the navigation's; 0.042 before the altimeter's footprint was a cylinder); scale 1.0031 (the
  // altimeter holds it, dead reckoning's scale being estimated), 1.0011 without the altimeter
  // (dead reckoning's scale then held: 1.039 when it was not).
  EXPECT_LT(drift.error.similarity_ate_m, 1.1 * independent.error.similarity_ate_m);
  EXPECT_LT(drift.error.unaligned_ate_m, 0.25 * navigation);
  EXPECT_LT(drift.error.unaligned_ate_m, 0.6 * independent.error.unaligned_ate_m);
  EXPECT_NEAR(drift.error.scale, 1.0, 0.006);
  EXPECT_NEAR(without_altimeter.error.scale, 1.0, 0.004);
  // The drift's parameters from the data, within a factor of 2 of the simulated 0.02 m/sqrt(m)
  // (achieved 0.0202) and no mean reversion (a random walk).
  EXPECT_TRUE(estimated.estimated);
  EXPECT_GT(estimated.random_walk_m_per_sqrt_m, 0.01);
  EXPECT_LT(estimated.random_walk_m_per_sqrt_m, 0.04);
  EXPECT_GT(estimated.correlation_length_m, 100.0);
}

// One survey's shape is one draw of the keypoints' and the navigation's noise: with priors it
// came out 1.12x the shape without them on the survey above (seed 1), 0.77x on another. The
// issue's target, the priors never bending the shape, is asserted over four such surveys.
TEST(NavigationPriorsOnSurvey, OverRandomWalkSurveysThePriorsLeaveTheShapeAsGoodAsWithoutThem) {
  double sum_of_ratios = 0;
  const std::vector<std::uint64_t> seeds{1, 2, 3, 4};
  for (const std::uint64_t seed : seeds) {
    const std::filesystem::path survey = SurveyWithNavigation("random-walk", false, seed);
    const Database database((survey / "database.db").string());
    const Mapped drift = MapWithPriors(survey, database.ReadAllPosePriors(), NavigationErrorModel::Kind::kDrift);
    IncrementalMapperReport free_report;
    const Reconstruction free_model = RunIncrementalMapper(database, {}, {}, IncrementalMapperOptions{}, &free_report);
    const auto truth = TruthOfRegistered(free_model, ReadGroundTruthPoses((survey / "gt_poses.csv").string()));
    const auto free_error = EvaluateTrajectory(free_model, truth, false, true);
    const auto drift_error = EvaluateTrajectory(drift.model, truth, true, true);
    ASSERT_TRUE(free_error && drift_error);
    const double ratio = drift_error->similarity_ate_m / free_error->similarity_ate_m;
    std::printf("seed %llu: shape on the %zu images without priors registers %.2f mm with priors, %.2f mm without: %.2fx\n",
                static_cast<unsigned long long>(seed), free_error->compared, 1e3 * drift_error->similarity_ate_m,
                1e3 * free_error->similarity_ate_m, ratio);
    // Achieved 1.12x, 0.99x, 0.77x, 0.86x.
    EXPECT_LT(ratio, 1.25) << "seed " << seed;
    sum_of_ratios += ratio;
  }
  // Achieved 0.94x; the bound.
  EXPECT_LT(sum_of_ratios / seeds.size(), 1.05);
}

TEST(NavigationPriorsOnSurvey, USBLFixesPinTheAbsoluteFrameAndWithoutThemTheModelKeepsTheLaunchsWhileTheNavigationDrifts) {
  // The same random walk of 0.05 m per sqrt(m), with and without fixes of 0.1 m every 60 s.
  const std::filesystem::path fixed = SurveyWithNavigation("usbl-fixes");
  const std::filesystem::path unfixed = SurveyWithNavigation("usbl-fixes", /*without_fixes=*/true);
  const auto fixed_priors = Database((fixed / "database.db").string()).ReadAllPosePriors();
  const auto unfixed_priors = Database((unfixed / "database.db").string()).ReadAllPosePriors();
  int fixes = 0;
  for (const auto& [image_id, prior] : fixed_priors) fixes += prior.fix;
  const Mapped with_fixes = MapWithPriors(fixed, fixed_priors, NavigationErrorModel::Kind::kDrift);
  const Mapped without = MapWithPriors(unfixed, unfixed_priors, NavigationErrorModel::Kind::kDrift);
  const double navigation_fixed = NavigationRmse(fixed, fixed_priors);
  const double navigation_unfixed = NavigationRmse(unfixed, unfixed_priors);
  std::printf("%d fixes; navigation RMSE %.3f m with them, %.3f m without; metric ATE %.4f / %.4f m; scale %.4f / %.4f\n",
              fixes, navigation_fixed, navigation_unfixed, with_fixes.error.unaligned_ate_m, without.error.unaligned_ate_m,
              with_fixes.error.scale, without.error.scale);
  // Achieved: 6 fixes; navigation 0.244 m with them, 0.581 m without; metric ATE 0.055 m with
  // the fixes (below their 0.1 m), 0.069 m without them, where the vision carries the launch's
  // frame (its 0.1 m fix) through the whole survey while the navigation drifts away; scale
  // 1.0034 / 1.0039.
  EXPECT_GE(fixes, 4);
  EXPECT_LT(with_fixes.error.unaligned_ate_m, 0.1);
  EXPECT_LT(with_fixes.error.unaligned_ate_m, 0.5 * navigation_fixed);
  EXPECT_LT(without.error.unaligned_ate_m, 0.25 * navigation_unfixed);
  EXPECT_NEAR(with_fixes.error.scale, 1.0, 0.008);
  EXPECT_NEAR(without.error.scale, 1.0, 0.008);
}

}  // namespace
}  // namespace uwsfm
