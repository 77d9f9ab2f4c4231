#include "mapper/global_mapper.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/natural_order.h"
#include "io/database.h"
#include "io/ground_truth.h"
#include "mapper/evaluation.h"
#include "mapper/local_solver.h"
#include "tests/mapper/survey_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

// The hierarchical mapper tests' `medium` survey (simulated once for both).
const std::filesystem::path& Survey() { return testing::MediumSurvey200(); }

// The first `count` images in capture order: one line and a bit, a cluster's size.
std::vector<image_t> FirstImages(const Database& database, std::size_t count) {
  std::vector<DatabaseImage> images = database.ReadAllImages();
  std::sort(images.begin(), images.end(),
            [](const DatabaseImage& a, const DatabaseImage& b) { return NaturalLess(a.name, b.name); });
  std::vector<image_t> ids;
  for (std::size_t k = 0; k < std::min(count, images.size()); ++k) ids.push_back(images[k].image_id);
  return ids;
}

TEST(GlobalMapperOnSurvey, RegistersEveryImageInAMetricModelAsAccurateAsTheIncrementalMappers) {
  const Database database((Survey() / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  const auto truth = ReadGroundTruthPoses((Survey() / "gt_poses.csv").string());
  GlobalMapperReport report;
  Reconstruction model = RunGlobalMapper(database, priors, {}, GlobalMapperOptions{}, &report);

  EXPECT_TRUE(report.passed) << report.failure;
  EXPECT_EQ(report.registered, report.connected);  // every image with a verified pair (incremental: the same)
  EXPECT_GE(report.registered, report.num_images - 2);
  // The noisy two-view geometries: the wrong ones found by the priors or the robust solve.
  EXPECT_GT(report.rotations.rejected_by_priors.size() + report.rotations.outliers.size(), 0.01 * report.pairs);
  EXPECT_EQ(report.rotations.unreached, 0u);
  const auto error = EvaluateTrajectory(model, truth, true, true);
  ASSERT_TRUE(error);
  std::printf("global: %zu of %zu registered, ATE %.4f m (similarity %.4f), rotation %.3f deg, scale %.4f, RE %.3f px, "
              "L %.2f, %zu of %zu pairs against the priors, %zu outliers\n",
              report.registered, report.num_images, error->ate_m, error->similarity_ate_m, error->rotation_deg,
              error->scale, report.mean_reprojection_error_px, report.mean_track_length,
              report.rotations.rejected_by_priors.size(), report.pairs, report.rotations.outliers.size());
  // Achieved: all 196, 0.042 m (0.0036 m after a similarity), 0.047 degrees, scale 1.0044,
  // 0.50 px, L 5.69; 109 of 2,368 pairs left out by the priors, 59 as outliers. The incremental
  // mapper on this survey: 0.041 m (HierarchicalMapperOnSurvey).
  EXPECT_LT(error->ate_m, 0.08);
  EXPECT_NEAR(error->scale, 1.0, 0.009);
  EXPECT_LT(report.mean_reprojection_error_px, 0.75);
  EXPECT_GT(report.mean_track_length, 4.0);
}

// A piece the global solve cannot place: the last 12 of 40 images have no navigation (no
// centre to start global positioning from), so it registers 28 of 40, fails its check, and the
// incremental solver registers all 40 through their matches (P3P needs no prior).
TEST(GlobalMapperOnSurvey, AClusterItCannotSolveFallsBackToTheIncrementalSolverWhichRegistersEveryImage) {
  const Database database((Survey() / "database.db").string());
  std::map<image_t, PosePrior> priors = database.ReadAllPosePriors();
  const std::vector<image_t> images = FirstImages(database, 40);
  for (std::size_t k = 28; k < images.size(); ++k) priors.erase(images[k]);
  LocalSolverOptions options;
  LocalSolverReport report;
  const Reconstruction model = SolveLocally(database, priors, images, options, &report);
  EXPECT_EQ(report.solver, "incremental");
  EXPECT_NE(report.fallback.find("28 of 40 connected images registered"), std::string::npos) << report.fallback;
  EXPECT_EQ(model.NumRegisteredImages(), images.size());
  EXPECT_EQ(report.registered, images.size());
  EXPECT_GT(report.seconds.count("rotation_averaging") + report.seconds.count("local_ba"), 1u);  // both ran

  const Reconstruction global = SolveLocally(database, database.ReadAllPosePriors(), images, options, &report);
  EXPECT_EQ(report.solver, "global");
  EXPECT_TRUE(report.fallback.empty()) << report.fallback;
  EXPECT_EQ(global.NumRegisteredImages(), images.size());
}

TEST(GlobalMapperOnSurvey, PositionFixesWithoutAttitudeAreNamedAsTheReason) {
  const Database database((Survey() / "database.db").string());
  std::map<image_t, PosePrior> fixes = database.ReadAllPosePriors();
  for (auto& [image_id, prior] : fixes) prior.covariance.topLeftCorner<3, 3>().setConstant(INFINITY);
  GlobalMapperReport report;
  const Reconstruction model = RunGlobalMapper(database, fixes, FirstImages(database, 30), GlobalMapperOptions{}, &report);
  EXPECT_FALSE(report.passed);
  EXPECT_NE(report.failure.find("attitude"), std::string::npos) << report.failure;
  EXPECT_EQ(model.NumRegisteredImages(), 0u);
  EXPECT_EQ(report.unregistered.size(), 30u);
}

TEST(LocalSolver, NamesParseAndAnUnknownOneIsNamed) {
  EXPECT_EQ(ParseLocalSolver("global"), LocalSolver::kGlobal);
  EXPECT_EQ(ParseLocalSolver(LocalSolverName(LocalSolver::kIncremental)), LocalSolver::kIncremental);
  try {
    ParseLocalSolver("glomap");
    FAIL() << "accepted";
  } catch (const std::exception& error) {
    EXPECT_NE(std::string(error.what()).find("'glomap'"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace uwsfm
