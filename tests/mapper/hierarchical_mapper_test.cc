#include "mapper/hierarchical_mapper.h"

#include <gtest/gtest.h>

#include <numeric>

#include "io/database.h"
#include "io/ground_truth.h"
#include "mapper/evaluation.h"
#include "tests/mapper/survey_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

// A `medium` survey (a weak line among five) mapped by both mappers from one database.
class HierarchicalMapperOnSurvey : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    sim::SimulationOptions options = sim::PresetOptions("medium");
    options.approximate_images = 200;
    testing::SimulateSurveyWithPriors(options, dir_->path());
  }
  static void TearDownTestSuite() { delete dir_; }
  static testing::TempDir* dir_;
};
testing::TempDir* HierarchicalMapperOnSurvey::dir_ = nullptr;

TEST_F(HierarchicalMapperOnSurvey, RegistersAsManyAsIncrementalAsAccuratelyAndPosesEveryImage) {
  const Database database((dir_->path() / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  const auto truth = ReadGroundTruthPoses((dir_->path() / "gt_poses.csv").string());

  IncrementalMapperReport incremental_report;
  Reconstruction incremental = RunIncrementalMapper(database, priors, {}, IncrementalMapperOptions{}, &incremental_report);
  HierarchicalMapperOptions options;
  options.clustering.max_cluster_images = 50;
  options.ablation = true;
  HierarchicalMapperReport report;
  Reconstruction hierarchical = RunHierarchicalMapper(database, priors, options, dir_->path() / "clusters", &report);

  EXPECT_GE(report.clusters.size(), 4u);
  EXPECT_TRUE(report.failed_clusters.empty());
  EXPECT_GE(report.registered, incremental_report.registered);
  // No image without a pose: registered, or flagged with its pose-graph estimate.
  EXPECT_EQ(report.registered + report.interpolated.size(), report.num_images);
  EXPECT_LT(report.mean_reprojection_error_px, 0.8);

  const auto ate_incremental = EvaluateTrajectory(incremental, truth, true, true);
  const auto ate_hierarchical = EvaluateTrajectory(hierarchical, truth, true, true);
  ASSERT_TRUE(ate_incremental && ate_hierarchical);
  std::printf("ATE against ground truth: hierarchical %.3f m, incremental %.3f m; scale %.4f\n",
              ate_hierarchical->ate_m, ate_incremental->ate_m, ate_hierarchical->scale);
  EXPECT_LE(ate_hierarchical->ate_m, 1.1 * ate_incremental->ate_m + 0.005);
  EXPECT_NEAR(ate_hierarchical->path_length_ratio, 1.0, 0.01);

  // Weak-area revisit: fewer weak pairs and weakly constrained images than the clusters left.
  ASSERT_GE(report.rounds.size(), 2u);
  const RevisitRound& before = report.rounds.front();
  const RevisitRound& after = report.rounds.back();
  std::printf("weak pairs %zu -> %zu, images with few pose-graph constraints %zu -> %zu, unregistered %zu -> %zu\n",
              before.weak_pairs, after.weak_pairs, before.few_constraints, after.few_constraints, before.unregistered,
              after.unregistered);
  for (const RevisitRound* round : {&before, &after}) {
    std::printf("  constraints per image:");
    for (const auto& [edges, images] : round->constraints_histogram) std::printf(" %d:%zu", edges, images);
    std::printf("\n");
  }
  EXPECT_LT(after.weak_pairs, before.weak_pairs);
  EXPECT_LT(after.few_constraints, 0.8 * before.few_constraints);
  EXPECT_EQ(after.few_constraints, std::accumulate(after.constraints_histogram.begin(),
                                                   after.constraints_histogram.lower_bound(options.few_constraints),
                                                   std::size_t{0}, [](std::size_t sum, const auto& bin) { return sum + bin.second; }));

  // The paper's ablation: triangulating at the prior poses is far worse than at the pose graph's.
  ASSERT_EQ(report.ablation.size(), 3u);
  for (const AblationRow& row : report.ablation) {
    std::printf("%s: %zu points, track length %.2f, reprojection error %.3f px\n", row.method.c_str(), row.points,
                row.mean_track_length, row.mean_reprojection_error_px);
  }
  EXPECT_GT(report.ablation[0].mean_reprojection_error_px, 2 * report.ablation[2].mean_reprojection_error_px);
  EXPECT_LT(report.ablation[2].mean_reprojection_error_px, 1.0);

  // Every cluster is a job folder: image list in, sub-model out.
  EXPECT_TRUE(std::filesystem::exists(dir_->path() / "clusters" / "0000" / "images.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir_->path() / "clusters" / "0000" / "sparse" / "images.txt"));
}

// Bit for bit on one thread. (On more, Ceres' multi-threaded Schur elimination adds the cameras'
// blocks in the order its threads finish: poses then agree to about 1e-9 m, not to the bit.)
TEST_F(HierarchicalMapperOnSurvey, SameResultRunToRun) {
  const Database database((dir_->path() / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  HierarchicalMapperOptions options;
  options.clustering.max_cluster_images = 50;
  options.weak_areas.rounds = 1;
  options.threads = 1;
  HierarchicalMapperReport first_report, second_report;
  const Reconstruction first = RunHierarchicalMapper(database, priors, options, {}, &first_report);
  const Reconstruction second = RunHierarchicalMapper(database, priors, options, {}, &second_report);
  ASSERT_EQ(first.NumRegisteredImages(), second.NumRegisteredImages());
  EXPECT_EQ(first.Points3D().size(), second.Points3D().size());
  for (const image_t id : first.RegisteredImageIds()) {
    EXPECT_EQ(first.GetImage(id).cam_from_world.translation, second.GetImage(id).cam_from_world.translation);
  }
}

}  // namespace
}  // namespace uwsfm
