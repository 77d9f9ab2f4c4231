#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/colmap_model.h"
#include "io/ground_truth.h"
#include "mapper/evaluation.h"
#include "mapper/map_stage.h"
#include "pipeline/run_pipeline.h"
#include "pipeline/run_state.h"
#include "sim/simulation.h"
#include "tests/pipeline/pipeline_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

std::vector<std::string> StagesWith(const RunSummary& summary, StageOutcome::Status status) {
  std::vector<std::string> stages;
  for (const StageOutcome& stage : summary.stages) {
    if (stage.status == status) stages.push_back(stage.stage);
  }
  return stages;
}

// A workspace's model and its trajectory error against gt_poses.csv: metric (rigid) and shape
// (after a similarity).
struct ModelAgainstTruth {
  explicit ModelAgainstTruth(const Workspace& workspace)
      : model(ReadModel(workspace.Sparse())),
        truth(ReadGroundTruthPoses(workspace.GroundTruth().string())),
        metric(EvaluateTrajectory(model, truth, /*metric=*/true, true)),
        shape(EvaluateTrajectory(model, truth, /*metric=*/false, true)) {}
  Reconstruction model;
  std::map<std::string, Rigid3d> truth;
  std::optional<TrajectoryError> metric, shape;
};

TEST(RunPipeline, EveryStageRunsAndWritesItsProducts) {
  const Workspace& workspace = testing::RunSurvey();
  const RunState state = ReadRunState(workspace);
  for (const std::string_view stage : kRunStages) {
    ASSERT_TRUE(state.stages.count(std::string(stage))) << stage;
    EXPECT_GT(state.stages.at(std::string(stage)).peak_memory_mb, 10) << stage;
    EXPECT_FALSE(state.stages.at(std::string(stage)).summary.empty()) << stage;
  }
  for (const char* file : {"clusters/0000/images.txt", "reports/clusters.json", "sparse/cameras.txt", "sparse/images.bin", "sparse/points3D.txt", "reports/eval.json",
                           "reports/map.json", "reports/report.html", "reports/stage_log.md", "reports/trajectory.svg",
                           "reports/trajectory.png", "reports/view_graph.svg", "reports/clusters.png",
                           "reports/constraints.svg", "reports/points.png", "export/colmap/images.txt",
                           "export/points.ply", "export/trajectory.csv", "export/trajectory.geojson",
                           "export/openmvs/sparse/cameras.txt", "export/openmvs/stereo/patch-match.cfg",
                           "export/dem.tif", "export/orthomosaic.tif"}) {
    EXPECT_TRUE(std::filesystem::exists(workspace.root / file)) << file;
  }
  // What a user gets of the 40-image rendered survey (normalize, extract, match, map), against
  // its truth. Achieved: all 36 registered, ATE 0.011 m rigid (0.94 m with no alignment: the
  // navigation's offset, which the model's frame comes from), 0.0094 m after a similarity,
  // scale 1.0018, rotation 0.13 degrees, RE 0.21 px; mean track length 4.11 (2.98 before tracks
  // were completed and merged and features seen twice only left out). With the incremental local
  // solver (before it was the default): 0.017 m rigid, 0.0092 m after a similarity.
  const ModelAgainstTruth evaluated(workspace);
  const Reconstruction& model = evaluated.model;
  const auto& truth = evaluated.truth;
  EXPECT_EQ(model.NumRegisteredImages(), truth.size());
  const auto& metric = evaluated.metric;
  const auto& shape = evaluated.shape;
  ASSERT_TRUE(metric && shape);
  Reconstruction measured = model;
  measured.UpdatePointErrors();
  std::printf("%zu of %zu registered; ATE rigid %.4f m, no alignment %.4f m, similarity %.4f m, scale %.4f, "
              "rotation %.3f deg, RE %.3f px, mean track length %.3f\n",
              model.NumRegisteredImages(), truth.size(), metric->ate_m, metric->unaligned_ate_m, shape->ate_m,
              metric->scale, metric->rotation_deg, measured.MeanReprojectionError(), model.MeanTrackLength());
  EXPECT_LT(metric->ate_m, 0.033);
  EXPECT_LT(metric->unaligned_ate_m, 1.9);
  EXPECT_LT(shape->ate_m, 0.017);
  EXPECT_NEAR(metric->scale, 1.0, 0.009);
  EXPECT_LT(metric->rotation_deg, 0.24);
  EXPECT_LT(measured.MeanReprojectionError(), 0.4);
  EXPECT_GT(model.MeanTrackLength(), 3.5);
  const std::string log = testing::ReadText(workspace.Reports() / "stage_log.md");
  for (const std::string_view stage : kRunStages) EXPECT_NE(log.find("| " + std::string(stage) + " |"), std::string::npos);
  // By the default local solver, which did not fall back.
  const auto map = nlohmann::json::parse(testing::ReadText(workspace.Reports() / "map.json"));
  EXPECT_GE(map["hierarchical"]["local_solvers"].value("global", 0), 1) << map["hierarchical"].dump();
  EXPECT_EQ(map["hierarchical"]["global_fallbacks"], 0);
}

// The same rendered survey's database mapped again with the paper's incremental local SfM in
// the clusters: as many images, as accurate. Achieved: all 36, ATE 0.017 m rigid, 0.0092 m
// after a similarity (the global local solver's: 0.011 m and 0.0094 m).
TEST(RunPipeline, TheIncrementalLocalSolverMapsTheRenderedSurveyAsWell) {
  testing::TempDir dir;
  const Workspace workspace = testing::CopyOfRunSurvey(dir.path());
  MapOptions options = RunConfig{}.map;
  options.workspace = workspace;
  options.hierarchical.local_solver = LocalSolver::kIncremental;
  options.threads = 2;
  RunMap(options);
  const auto map = nlohmann::json::parse(testing::ReadText(workspace.Reports() / "map.json"));
  EXPECT_GE(map["hierarchical"]["local_solvers"].value("incremental", 0), 1) << map["hierarchical"].dump();
  EXPECT_FALSE(map["hierarchical"]["local_solvers"].contains("global"));
  const ModelAgainstTruth incremental(workspace);
  EXPECT_EQ(incremental.model.NumRegisteredImages(), incremental.truth.size());
  ASSERT_TRUE(incremental.metric && incremental.shape);
  std::printf("incremental local solver: %zu of %zu registered; ATE rigid %.4f m, similarity %.4f m\n",
              incremental.model.NumRegisteredImages(), incremental.truth.size(), incremental.metric->ate_m,
              incremental.shape->ate_m);
  EXPECT_LT(incremental.metric->ate_m, 0.033);
  EXPECT_LT(incremental.shape->ate_m, 0.017);
}

TEST(RunPipeline, ARerunDoesNothingAndChangedOptionsRedoFromTheirStage) {
  testing::TempDir dir;
  RunOptions run;
  run.workspace = testing::CopyOfRunSurvey(dir / "ws");
  run.threads = 2;
  const std::string model_before = testing::ReadText(run.workspace.Sparse() / "images.txt");

  const RunSummary again = RunPipeline(run);
  EXPECT_TRUE(again.NothingToDo());
  EXPECT_EQ(StagesWith(again, StageOutcome::Status::kSkipped).size(), kRunStages.size());
  EXPECT_EQ(testing::ReadText(run.workspace.Sparse() / "images.txt"), model_before);

  run.config.report.png_width = 900;  // the report's options: the report and what follows
  const RunSummary changed = RunPipeline(run);
  EXPECT_EQ(StagesWith(changed, StageOutcome::Status::kRan), (std::vector<std::string>{"report", "export"}));
  EXPECT_TRUE(RunPipeline(run).NothingToDo());

  run.from = "map";
  const RunSummary from_map = RunPipeline(run);
  EXPECT_EQ(StagesWith(from_map, StageOutcome::Status::kRan),
            (std::vector<std::string>{"map", "dense", "eval", "report", "export"}));
  EXPECT_EQ(StagesWith(from_map, StageOutcome::Status::kSkipped),
            (std::vector<std::string>{"priors", "normalize", "extract", "match", "cluster"}));

  run.from = "mapping";
  EXPECT_NE(testing::InputErrorOf([&] { RunPipeline(run); }).find("--from mapping: unknown stage"), std::string::npos);
}

TEST(RunPipeline, AStageThatFailsLeavesTheRecordsBeforeIt) {
  testing::TempDir dir;
  RunOptions run;
  run.workspace = testing::CopyOfRunSurvey(dir / "ws");
  run.threads = 2;
  run.config.exports.formats = {"colmap", "shapefile"};
  EXPECT_NE(testing::InputErrorOf([&] { RunPipeline(run); }).find("export format 'shapefile': unknown"),
            std::string::npos);
  const RunState state = ReadRunState(run.workspace);
  EXPECT_TRUE(state.stages.count("report"));
  EXPECT_FALSE(state.stages.count("export"));
}

TEST(RunPipeline, AGeometryOnlySurveySkipsTheImageStages) {
  testing::TempDir dir;
  const RunSummary summary = [&] {
    // Geometry-only: the database holds features and matches, there is no images/ folder.
    sim::SimulationOptions simulation = sim::PresetOptions("easy");
    simulation.geometry_only = true;
    simulation.approximate_images = 60;
    sim::RunSimulation(simulation, dir.path());
    RunOptions run;
    run.workspace.root = dir.path();
    run.threads = 2;
    return RunPipeline(run);
  }();
  EXPECT_EQ(StagesWith(summary, StageOutcome::Status::kNotApplicable),
            (std::vector<std::string>{"normalize", "extract", "match", "dense"}));
  EXPECT_TRUE(std::filesystem::exists(dir / "export/dem.tif"));
  EXPECT_FALSE(std::filesystem::exists(dir / "export/orthomosaic.tif"));  // no images to project
  EXPECT_TRUE(std::filesystem::exists(dir / "export/points.ply"));         // coloured by height
}

}  // namespace
}  // namespace uwsfm
