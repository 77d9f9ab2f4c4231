#include "pgo/global_positioning.h"

#include <random>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

// Nadir cameras 3 m above a floor with 0.2 m of relief, at the given centres, and 40 points per
// square metre on the floor: each camera observes the points within 2 m of its nadir (a 67-degree
// field of view), its bearings 1 mrad off (half a pixel at f = 500). Position priors of 0.3 m
// (independent: the test of the solver, not of a navigation model), also its starting centres.
struct Survey {
  std::map<image_t, Eigen::Quaterniond> rotations;
  std::map<image_t, Eigen::Vector3d> truth, start;
  std::map<image_t, PosePrior> priors;
  std::vector<BearingTrack> tracks;
};

Survey MakeSurvey(const std::vector<Eigen::Vector2d>& ground_positions, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> bearing_noise(0, 1e-3), prior_noise(0, 0.3);
  Survey survey;
  const Eigen::Quaterniond down(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));  // world_from_cam
  Eigen::Vector2d low = ground_positions.front(), high = low;
  for (std::size_t k = 0; k < ground_positions.size(); ++k) {
    const image_t image_id = static_cast<image_t>(k + 1);
    survey.truth[image_id] = Eigen::Vector3d(ground_positions[k].x(), ground_positions[k].y(), 3.0);
    survey.rotations[image_id] = down.conjugate();
    PosePrior prior;
    const Eigen::Vector3d centre =
        survey.truth[image_id] + Eigen::Vector3d(prior_noise(random), prior_noise(random), prior_noise(random));
    prior.cam_from_world = Rigid3d(down.conjugate(), -(down.conjugate() * centre));
    prior.covariance.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 0.3 * 0.3;
    survey.priors[image_id] = prior;
    survey.start[image_id] = centre;
    low = low.cwiseMin(ground_positions[k]);
    high = high.cwiseMax(ground_positions[k]);
  }
  std::uniform_real_distribution<double> uniform(0, 1);
  const Eigen::Vector2d extent = high - low + Eigen::Vector2d(4, 4);
  const int count = static_cast<int>(40 * extent.x() * extent.y());
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d xy =
        low - Eigen::Vector2d(2, 2) + extent.cwiseProduct(Eigen::Vector2d(uniform(random), uniform(random)));
    const Eigen::Vector3d point(xy.x(), xy.y(), 0.1 * std::sin(xy.x()) + 0.1 * std::cos(1.3 * xy.y()));
    BearingTrack track;
    for (const auto& [image_id, centre] : survey.truth) {
      if ((point - centre).head<2>().norm() > 2.0) continue;
      const Eigen::Vector3d bearing = survey.rotations[image_id] * (point - centre);
      const Eigen::Vector3d noise(bearing_noise(random), bearing_noise(random), 0);
      const Eigen::Vector3d noisy = bearing.normalized() + noise;
      track.push_back({image_id, noisy.normalized()});
    }
    if (track.size() >= 2) survey.tracks.push_back(track);
  }
  return survey;
}

double MeanError(const std::map<image_t, Eigen::Vector3d>& estimate, const std::map<image_t, Eigen::Vector3d>& truth) {
  double sum = 0;
  for (const auto& [image_id, centre] : estimate) sum += (centre - truth.at(image_id)).norm();
  return sum / estimate.size();
}

// A 10 x 10 lawnmower grid, 1 m between images and lines.
TEST(GlobalPositioning, CentresFromBearingsAtKnownRotationsInThePriorsFrame) {
  std::vector<Eigen::Vector2d> grid;
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 10; ++x) grid.emplace_back(y % 2 ? 9 - x : x, y);
  }
  const Survey survey = MakeSurvey(grid, 3);
  GlobalPositioningReport report;
  const GlobalPositions positions =
      PositionGlobally(survey.rotations, survey.tracks, survey.priors, survey.start, {}, &report);
  ASSERT_EQ(positions.centres.size(), 100u);
  const double before = MeanError(survey.start, survey.truth), after = MeanError(positions.centres, survey.truth);
  // The shape: the mean of the errors taken out (what the priors' 100 independent 0.3 m errors
  // leave of the frame, a few cm), then the rest.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (const auto& [image_id, centre] : positions.centres) offset += (centre - survey.truth.at(image_id)) / 100.0;
  double shape = 0;
  for (const auto& [image_id, centre] : positions.centres) {
    shape += (centre - offset - survey.truth.at(image_id)).norm() / 100.0;
  }
  std::printf("%zu cameras, %zu points, %zu observations; centres %.4f m from the truth (start %.4f m), %.4f m "
              "after their mean offset\n",
              report.cameras, report.points, report.observations, after, before, shape);
  EXPECT_LT(after, 0.1);    // achieved 0.057 m: the frame of 100 priors of 0.3 m
  EXPECT_LT(shape, 0.002);  // achieved 0.0005 m (0.0010 at the tolerance of 1e-6, before the scale fit)
  for (std::size_t k = 0; k < survey.tracks.size(); ++k) ASSERT_TRUE(positions.points[k].has_value()) << k;
}

// One survey line of 20 images 0.5 m apart: the bearings hold the spacing, the priors the scale;
// the line neither collapses nor folds.
TEST(GlobalPositioning, ASingleLineDoesNotCollapse) {
  std::vector<Eigen::Vector2d> line;
  for (int x = 0; x < 20; ++x) line.emplace_back(0.5 * x, 0);
  const Survey survey = MakeSurvey(line, 4);
  const GlobalPositions positions = PositionGlobally(survey.rotations, survey.tracks, survey.priors, survey.start, {});
  ASSERT_EQ(positions.centres.size(), 20u);
  double worst_spacing_error = 0;
  for (image_t image_id = 2; image_id <= 20; ++image_id) {
    const double spacing = (positions.centres.at(image_id) - positions.centres.at(image_id - 1)).norm();
    worst_spacing_error = std::max(worst_spacing_error, std::abs(spacing - 0.5));
  }
  const double length = (positions.centres.at(20) - positions.centres.at(1)).norm();
  std::printf("line length %.4f m (true 9.5), worst spacing error %.4f m\n", length, worst_spacing_error);
  EXPECT_NEAR(length, 9.5, 0.17);         // achieved 9.583 m: the scale of 20 priors of 0.3 m
  EXPECT_LT(worst_spacing_error, 0.01);   // achieved 0.0052 m
}

// Priors of 3 m (a deep survey's USBL) weigh little beside the bearings: a solve stopped at a
// loose tolerance must still land where the priors put the frame and the scale, as a tight one does.
TEST(GlobalPositioning, ALooseToleranceStillTakesTheFrameAndScaleFromThePriors) {
  std::vector<Eigen::Vector2d> grid;
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 12; ++x) grid.emplace_back(y % 2 ? 11 - x : x, 1.5 * y);
  }
  Survey survey = MakeSurvey(grid, 6);
  for (auto& [image_id, prior] : survey.priors) prior.covariance.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 9.0;
  GlobalPositioningOptions loose, tight;
  loose.function_tolerance = 1e-3;
  tight.function_tolerance = 1e-10;
  tight.max_iterations = 500;
  const GlobalPositions a = PositionGlobally(survey.rotations, survey.tracks, survey.priors, survey.start, loose);
  const GlobalPositions b = PositionGlobally(survey.rotations, survey.tracks, survey.priors, survey.start, tight);
  const double length_a = (a.centres.at(72) - a.centres.at(1)).norm(), length_b = (b.centres.at(72) - b.centres.at(1)).norm();
  const double apart = MeanError(a.centres, b.centres);
  std::printf("loose and tight solves %.6f m apart, diagonal %.6f against %.6f m\n", apart, length_a, length_b);
  // Achieved 1e-6 m and 1e-7 (without the closed-form scale and translation: 0.108 m, 3e-3);
  // the bounds are what a solver's own noise may leave, 2 mm on a 3 m-std frame.
  EXPECT_LT(apart, 0.002);
  EXPECT_NEAR(length_a / length_b, 1.0, 2e-4);
}

TEST(GlobalPositioning, WithoutTwoPositionPriorsTheFrameIsUnknown) {
  const Survey survey = MakeSurvey({{0, 0}, {0.5, 0}, {1, 0}}, 5);
  std::map<image_t, PosePrior> one{*survey.priors.begin()};
  EXPECT_THROW(PositionGlobally(survey.rotations, survey.tracks, one, survey.start, {}), std::invalid_argument);
}

}  // namespace
}  // namespace uwsfm
