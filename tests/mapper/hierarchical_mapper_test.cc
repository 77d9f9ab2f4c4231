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

// The medium survey mapped by both mappers from one database.
class HierarchicalMapperOnSurvey : public ::testing::Test {
 protected:
  static const std::filesystem::path& Survey() { return testing::MediumSurvey200(); }
};

TEST_F(HierarchicalMapperOnSurvey, RegistersAsManyAsIncrementalAsAccuratelyAndPosesEveryImage) {
  const Database database((Survey() / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  const auto truth = ReadGroundTruthPoses((Survey() / "gt_poses.csv").string());

  IncrementalMapperReport incremental_report;
  Reconstruction incremental = RunIncrementalMapper(database, priors, {}, IncrementalMapperOptions{}, &incremental_report);
  HierarchicalMapperOptions options;
  options.clustering.max_cluster_images = 50;
  options.ablation = true;
  HierarchicalMapperReport report;
  const testing::TempDir jobs;
  Reconstruction hierarchical = RunHierarchicalMapper(database, priors, options, jobs.path(), &report);

  EXPECT_GE(report.clusters.size(), 4u);
  EXPECT_TRUE(report.failed_clusters.empty());
  EXPECT_GE(report.registered, incremental_report.registered);
  // No image without a pose: registered, or flagged with its pose-graph estimate.
  EXPECT_EQ(report.registered + report.interpolated.size(), report.num_images);
  EXPECT_LT(report.mean_reprojection_error_px, 0.75);  // achieved 0.48 px

  const auto ate_incremental = EvaluateTrajectory(incremental, truth, true, true);
  const auto ate_hierarchical = EvaluateTrajectory(hierarchical, truth, true, true);
  ASSERT_TRUE(ate_incremental && ate_hierarchical);
  std::printf("ATE against ground truth: hierarchical %.4f m, incremental %.4f m; scale %.4f, path %.4f, RE %.3f px\n",
              ate_hierarchical->ate_m, ate_incremental->ate_m, ate_hierarchical->scale,
              ate_hierarchical->path_length_ratio, report.mean_reprojection_error_px);
  // Achieved: 0.043 m (its clusters by the global local solver; by the incremental one 0.041),
  // incremental 0.041 m.
  EXPECT_LT(ate_hierarchical->ate_m, 0.08);
  EXPECT_LE(ate_hierarchical->ate_m, 1.1 * ate_incremental->ate_m + 0.005);
  EXPECT_NEAR(ate_hierarchical->path_length_ratio, 1.0, 0.01);
  EXPECT_NEAR(ate_hierarchical->scale, 1.0, 0.009);  // achieved 1.0043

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
  // Achieved: 110 -> 13 -> 0 weak pairs, 78 -> 48 weakly constrained images.
  EXPECT_LE(after.weak_pairs, 0.1 * before.weak_pairs);
  EXPECT_LT(after.few_constraints, 0.8 * before.few_constraints);
  EXPECT_LE(after.few_constraints, 65u);
  EXPECT_EQ(after.few_constraints, std::accumulate(after.constraints_histogram.begin(),
                                                   after.constraints_histogram.lower_bound(options.few_constraints),
                                                   std::size_t{0}, [](std::size_t sum, const auto& bin) { return sum + bin.second; }));

  // The paper's ablation: triangulating at the prior poses is far worse than at the pose graph's.
  ASSERT_EQ(report.ablation.size(), 3u);
  for (const AblationRow& row : report.ablation) {
    std::printf("%s: %zu points, track length %.2f, reprojection error %.3f px (%.3f px over every observation, "
                "%.1f%% dropped)\n", row.method.c_str(), row.points, row.mean_track_length, row.mean_reprojection_error_px,
                row.mean_reprojection_error_all_px, 100 * row.dropped_fraction);
  }
  // Achieved: DT 3.55 px of the points kept (19.3 px over every observation, 29.8% dropped),
  // PGO 0.53 px (5.7 px, 4.2%), PGO-inlier 0.51 px (0.57 px, none dropped).
  EXPECT_GT(report.ablation[0].mean_reprojection_error_px, 4 * report.ablation[2].mean_reprojection_error_px);
  EXPECT_LT(report.ablation[2].mean_reprojection_error_px, 1.0);
  // DT's error over all its observations is not capped by the threshold that drops them.
  EXPECT_GT(report.ablation[0].mean_reprojection_error_all_px, 2.5 * report.ablation[0].mean_reprojection_error_px);
  EXPECT_GT(report.ablation[0].dropped_fraction, 0.15);
  EXPECT_LT(report.ablation[2].dropped_fraction, 0.01);

  // Every cluster is a job folder: image list in, sub-model out.
  EXPECT_TRUE(std::filesystem::exists(jobs.path() / "0000" / "images.txt"));
  EXPECT_TRUE(std::filesystem::exists(jobs.path() / "0000" / "sparse" / "images.txt"));
}

// Bit for bit on one thread. (On more, Ceres' multi-threaded Schur elimination adds the cameras'
// blocks in the order its threads finish: poses then agree to about 1e-9 m, not to the bit.)
TEST_F(HierarchicalMapperOnSurvey, SameResultRunToRun) {
  const Database database((Survey() / "database.db").string());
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

// A revisit's global result is checked at the revisit's registered fraction, a cluster's at its
// own: with a fraction no result can reach, every revisit job falls back to the incremental
// solver and every cluster keeps its global result.
TEST_F(HierarchicalMapperOnSurvey, ARevisitIsCheckedAtItsOwnRegisteredFraction) {
  const Database database((Survey() / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  HierarchicalMapperOptions options;
  options.clustering.max_cluster_images = 50;
  options.weak_areas.rounds = 1;
  options.weak_areas.min_registered_fraction = 1.01;
  HierarchicalMapperReport report;
  RunHierarchicalMapper(database, priors, options, {}, &report);
  ASSERT_EQ(report.cluster_rounds.size(), report.cluster_solvers.size());
  std::size_t revisits = 0;
  for (std::size_t k = 0; k < report.cluster_solvers.size(); ++k) {
    if (report.cluster_solvers[k].empty()) continue;  // a job without a model
    const bool revisit = report.cluster_rounds[k] > 0;
    revisits += revisit;
    EXPECT_EQ(report.cluster_solvers[k], revisit ? "incremental" : "global") << "job " << k;
    EXPECT_EQ(report.cluster_fallbacks[k].empty(), !revisit) << "job " << k << ": " << report.cluster_fallbacks[k];
  }
  EXPECT_GE(revisits, 1u);
}

// The paper's incremental local SfM, one option away: every cluster and revisit job by it, and
// the same survey as with the default (global) local solver.
TEST_F(HierarchicalMapperOnSurvey, IncrementalLocalSolverMapsTheSameSurvey) {
  const Database database((Survey() / "database.db").string());
  const auto priors = database.ReadAllPosePriors();
  const auto truth = ReadGroundTruthPoses((Survey() / "gt_poses.csv").string());
  HierarchicalMapperOptions options;
  options.clustering.max_cluster_images = 50;
  options.weak_areas.rounds = 1;
  options.local_solver = LocalSolver::kIncremental;
  HierarchicalMapperReport report;
  const Reconstruction model = RunHierarchicalMapper(database, priors, options, {}, &report);
  ASSERT_FALSE(report.cluster_solvers.empty());
  for (const std::string& solver : report.cluster_solvers) EXPECT_EQ(solver, "incremental");
  EXPECT_EQ(report.registered, report.num_images);
  const auto error = EvaluateTrajectory(model, truth, true, true);
  ASSERT_TRUE(error);
  std::printf("incremental local solver: ATE %.4f m, scale %.4f, RE %.3f px\n", error->ate_m, error->scale,
              report.mean_reprojection_error_px);
  EXPECT_LT(error->ate_m, 0.08);  // achieved 0.041 m, as with the global local solver
  EXPECT_NEAR(error->scale, 1.0, 0.009);
}

}  // namespace
}  // namespace uwsfm
