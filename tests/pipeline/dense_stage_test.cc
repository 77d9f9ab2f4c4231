// The dense stage on the rendered survey `uwsfm run` made (tests/pipeline/pipeline_fixture.h:
// the `easy` preset's terrain, 36 registered images at 320x240, 3 m above the floor), against
// the terrain the simulator rendered; and its resumption.

#include "dense/dense_stage.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "dense/dense_evaluation.h"
#include "tests/pipeline/pipeline_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

// Achieved: every registered image with a depth map, the cloud 6.9 mm from the true surface at
// the median and 14.5 mm at the 90th percentile (the depth maps' ground sampling distance is
// 15.8 mm; after a similarity, 4.3 mm: most of the rest is the sparse model's scale, 1.0029, at
// 3 m), 80% of the floor seen twice covered within 1 cm, the DEM 6.8 mm from the truth at the
// median (the sparse DEM 6.1 mm: this floor is smooth), the top of the one boulder in view
// 27.5 mm low (0.56 m across, 35 px; the medium survey's 640x480 and 1600x1200 maps see one of
// the same size 27 and 18 mm low, RESULTS.md). 320x240 views are matched on one level.
// Bounds about 2x.
TEST(DenseStage, TheRunSurveysCloudAndDemLieOnTheTrueSeafloor) {
  const Workspace& workspace = testing::RunSurvey();
  for (const char* file : {"points.ply", "dem.tif", "orthomosaic.tif", "shaded_relief.png"}) {
    EXPECT_TRUE(std::filesystem::exists(workspace.Dense() / file)) << file;
  }
  const std::optional<DenseEvaluation> evaluation = EvaluateDense(workspace);
  ASSERT_TRUE(evaluation);
  std::printf("%s\n", DenseEvaluationLine(*evaluation).c_str());
  EXPECT_GT(evaluation->points, 150000u);
  EXPECT_LT(evaluation->median_distance_m, 0.014);
  EXPECT_LT(evaluation->p90_distance_m, 0.028);
  EXPECT_LT(evaluation->shape_median_distance_m, 0.009);
  EXPECT_GT(evaluation->completeness, 0.6);  // twice the uncovered fraction
  ASSERT_TRUE(evaluation->dense_dem);
  EXPECT_LT(evaluation->dense_dem->median_m, 0.013);
  ASSERT_EQ(evaluation->boulders, 1u);
  EXPECT_LT(evaluation->boulder_median_error_m, 0.055);
}

// A depth map lost or cut (a kill mid-write leaves only a temporary file; a disk error a short
// file) is computed again, the others kept: the same cloud as the uninterrupted run.
TEST(DenseStage, ResumesWithTheDepthMapsAnEarlierRunWroteWhole) {
  testing::TempDir dir;
  const Workspace workspace = testing::CopyOfRunSurvey(dir / "ws");
  const std::filesystem::path maps = workspace.Dense() / "depth_maps";
  std::filesystem::remove(maps / "img_00003.png.dmap");
  std::filesystem::remove(maps / "img_00020.png.dmap");
  const std::string bytes = testing::ReadText(maps / "img_00011.png.dmap");
  testing::WriteText(maps / "img_00011.png.dmap", bytes.substr(0, bytes.size() / 2));
  DenseOptions options;
  options.workspace = workspace;
  options.threads = 2;
  const DenseSummary summary = RunDense(options);
  EXPECT_EQ(summary.computed, 3u);
  EXPECT_EQ(summary.already_done, summary.images - 3);
  EXPECT_TRUE(summary.failed.empty());
  EXPECT_EQ(testing::ReadText(workspace.Dense() / "points.ply"), testing::ReadText(testing::RunSurvey().Dense() / "points.ply"));
}

}  // namespace
}  // namespace uwsfm
