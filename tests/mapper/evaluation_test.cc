// The trajectory errors Table 1 reports: a metric model is aligned rigidly, so an error of its
// scale shows in its ATE; its ATE after a similarity (what a model without scale is measured by)
// shows its shape alone.

#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "mapper/evaluation.h"

namespace uwsfm {
namespace {

// Cameras looking down from 5 m over a 4 x 5 grid of 2 m, the model's centres `scale` times the
// truth's, one of them `outlier_m` off along x.
struct Grid {
  Reconstruction model;
  std::map<std::string, Rigid3d> truth;
};

Grid MakeGrid(double scale, double outlier_m) {
  Grid grid;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 500);
  camera.camera_id = 1;
  grid.model.AddCamera(camera);
  const Eigen::Quaterniond looking_down(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  image_t image_id = 1;
  for (int row = 0; row < 4; ++row) {
    for (int column = 0; column < 5; ++column, ++image_id) {
      const Eigen::Vector3d centre(2.0 * column, 2.0 * row, -5.0);
      Image image;
      image.image_id = image_id;
      image.name = "image_" + std::to_string(image_id) + ".png";
      image.camera_id = camera.camera_id;
      Eigen::Vector3d model_centre = scale * centre;
      if (image_id == 7) model_centre.x() += outlier_m;
      image.cam_from_world = Rigid3d(looking_down, -(looking_down * model_centre));
      grid.truth[image.name] = Rigid3d(looking_down, -(looking_down * centre));
      grid.model.AddImage(image);
      grid.model.RegisterImage(image_id);
    }
  }
  return grid;
}

TEST(Evaluation, AMetricModelsScaleErrorShowsInItsAteNotInItsShape) {
  const Grid grid = MakeGrid(1.01, 0.0);
  const auto metric = EvaluateTrajectory(grid.model, grid.truth, true, true);
  ASSERT_TRUE(metric);
  EXPECT_EQ(metric->compared, 20u);
  EXPECT_FALSE(metric->similarity);
  EXPECT_NEAR(metric->scale, 1.0 / 1.01, 1e-9);
  EXPECT_GT(metric->ate_m, 0.02);  // 1% of centres up to 4.5 m from the grid's middle
  EXPECT_LT(metric->similarity_ate_m, 1e-9);

  const auto free = EvaluateTrajectory(grid.model, grid.truth, false, true);
  ASSERT_TRUE(free);
  EXPECT_TRUE(free->similarity);
  EXPECT_LT(free->ate_m, 1e-9);
  EXPECT_DOUBLE_EQ(free->similarity_ate_m, free->ate_m);
}

TEST(Evaluation, TheSimilarityIsFittedWithoutAMisplacedImage) {
  const Grid grid = MakeGrid(1.0, 3.0);
  const auto metric = EvaluateTrajectory(grid.model, grid.truth, true, true);
  ASSERT_TRUE(metric);
  // The one image 3 m off: its error counts in the RMSE, but it does not move the alignment,
  // where the rigid fit by least squares spreads it over every image.
  EXPECT_NEAR(metric->similarity_ate_m, 3.0 / std::sqrt(20.0), 1e-6);
  EXPECT_LT(metric->ate_m, metric->similarity_ate_m);
  EXPECT_GT(metric->max_m, 2.0);
}

// A geo-referenced model 0.5 m east of the truth: no shape error, but the user's world-frame error.
TEST(Evaluation, AMetricModelsErrorWithNoAlignmentIsTheUsers) {
  Grid grid = MakeGrid(1.0, 0.0);
  for (const image_t image_id : grid.model.RegisteredImageIds()) {
    Rigid3d& pose = grid.model.GetImage(image_id).cam_from_world;
    pose.translation -= pose.rotation * Eigen::Vector3d(0.5, 0, 0);  // centre + 0.5 m east
  }
  const auto metric = EvaluateTrajectory(grid.model, grid.truth, true, true);
  ASSERT_TRUE(metric);
  EXPECT_LT(metric->ate_m, 1e-9);
  EXPECT_NEAR(metric->unaligned_ate_m, 0.5, 1e-9);
  const auto free = EvaluateTrajectory(grid.model, grid.truth, false, true);
  ASSERT_TRUE(free);
  EXPECT_TRUE(std::isnan(free->unaligned_ate_m));  // a model without scale has no world frame
}

// The table a user reads: every row has its header's columns, each value under its own name (the
// unaligned error once sat under "rot gt (deg)", with no header of its own).
TEST(Evaluation, TheTablesValuesSitUnderTheirOwnHeaders) {
  Grid grid = MakeGrid(1.0, 0.0);
  for (const image_t image_id : grid.model.RegisteredImageIds()) {
    Rigid3d& pose = grid.model.GetImage(image_id).cam_from_world;
    pose.translation -= pose.rotation * Eigen::Vector3d(0.5, 0, 0);
  }
  ModelEvaluation row;
  row.label = "sparse";
  row.vs_truth = EvaluateTrajectory(grid.model, grid.truth, true, true);
  ASSERT_TRUE(row.vs_truth);
  const auto cells = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream stream(line);
    std::string cell;
    std::getline(stream, cell, '|');  // before the first bar
    while (std::getline(stream, cell, '|')) cells.push_back(cell.substr(1, cell.size() - 2));
    return cells;
  };
  std::stringstream table(EvaluationTable({row}));
  std::string header, rule, values;
  std::getline(table, header);
  std::getline(table, rule);
  std::getline(table, values);
  const std::vector<std::string> names = cells(header), numbers = cells(values);
  ASSERT_EQ(names.size(), numbers.size()) << header << "\n" << values;
  ASSERT_EQ(cells(rule).size(), names.size());
  std::map<std::string, std::string> by_name;
  for (std::size_t i = 0; i < names.size(); ++i) by_name[names[i]] = numbers[i];
  EXPECT_EQ(by_name.at("unaligned gt (m)"), "0.500");
  EXPECT_EQ(by_name.at("rot gt (deg)"), "0.000");
  EXPECT_EQ(by_name.at("shape gt (mm)"), "0.00");
  EXPECT_EQ(by_name.at("scale gt"), "1.0000");
}

}  // namespace
}  // namespace uwsfm
