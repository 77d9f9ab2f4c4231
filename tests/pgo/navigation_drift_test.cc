#include "pgo/navigation_drift.h"

#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

// A lawnmower of `count` images 0.5 m apart on lines of 40 m, registered at their true centres,
// and priors that are the truth plus a drift (random walk of q per sqrt(m), or a Gauss-Markov
// process of marginal std sigma and correlation length L) plus white noise.
struct DriftScene {
  Reconstruction model;
  std::map<image_t, PosePrior> priors;
};

DriftScene MakeDriftScene(int count, double q, double length_m, double white_m, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  DriftScene scene;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  camera.camera_id = 1;
  scene.model.AddCamera(camera);
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();
  const double step = 0.5;
  const double phi = std::isinf(length_m) ? 1.0 : std::exp(-step / length_m);
  const double step_std = std::isinf(length_m) ? q * std::sqrt(step) : q * std::sqrt(length_m / 2) * std::sqrt(1 - phi * phi);
  for (int i = 0; i < count; ++i) {
    const int line = i / 80, along = i % 80;
    const Eigen::Vector3d centre(line * 6.0, (line % 2 ? 79 - along : along) * step, -50.0);
    Image image;
    image.image_id = static_cast<image_t>(i + 1);
    image.name = "img" + std::to_string(i + 1);
    image.camera_id = 1;
    image.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), -centre);
    scene.model.AddImage(image);
    scene.model.RegisterImage(image.image_id);
    if (i > 0) drift = phi * drift + step_std * Eigen::Vector2d(normal(random), normal(random));
    PosePrior prior;
    const Eigen::Vector3d noisy = centre + Eigen::Vector3d(drift.x() + white_m * normal(random), drift.y() + white_m * normal(random), 0);
    prior.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), -noisy);
    prior.covariance = Matrix6d::Identity();
    prior.time_s = i * 1.0;
    scene.priors[image.image_id] = prior;
  }
  return scene;
}

TEST(NavigationDrift, AlongTrackDistancesFollowTheTimesNotTheIds) {
  std::map<image_t, PosePrior> priors;
  const double xs[] = {0.0, 2.0, 1.0};  // ids 1, 2, 3 taken at times 0, 2, 1
  for (int i = 0; i < 3; ++i) {
    PosePrior prior;
    prior.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-xs[i], 0, 0));
    prior.time_s = xs[i];
    priors[i + 1] = prior;
  }
  const auto along_track = AlongTrackDistances(priors);
  EXPECT_DOUBLE_EQ(along_track.at(1), 0.0);
  EXPECT_DOUBLE_EQ(along_track.at(3), 1.0);
  EXPECT_DOUBLE_EQ(along_track.at(2), 2.0);
}

// The bound: the parameters recovered within a factor of 2 of the truth.
TEST(NavigationDrift, ARandomWalksParametersAreRecoveredFromTheModelAgainstTheNavigation) {
  const DriftScene scene = MakeDriftScene(800, 0.02, std::numeric_limits<double>::infinity(), 0.01, 3);
  const DriftParameters parameters = EstimateDriftParameters(RegisteredCentres(scene.model), scene.priors, AlongTrackDistances(scene.priors));
  std::printf("random walk: q %.4f m/sqrt(m) (0.02), white %.4f m (0.01), L %.0f m\n", parameters.random_walk_m_per_sqrt_m,
              parameters.white_std_m, parameters.correlation_length_m);
  EXPECT_TRUE(parameters.estimated);
  EXPECT_EQ(parameters.images, 800);
  EXPECT_GT(parameters.random_walk_m_per_sqrt_m, 0.01);
  EXPECT_LT(parameters.random_walk_m_per_sqrt_m, 0.04);
  EXPECT_GT(parameters.white_std_m, 0.005);
  EXPECT_LT(parameters.white_std_m, 0.02);
  EXPECT_GT(parameters.correlation_length_m, 100.0);  // no mean reversion over the 400 m of track
}

TEST(NavigationDrift, AGaussMarkovDriftsCorrelationLengthAndStdAreRecovered) {
  // sigma = q sqrt(L / 2) = 0.5 m at L = 20 m: q = 0.158. The white noise is 5 cm: the drift
  // alone moves 8 cm between neighbours 0.5 m apart, and white noise far below that cannot be
  // told from it (2 cm came out as 4.2).
  const double length = 20, q = 0.5 / std::sqrt(length / 2);
  const DriftScene scene = MakeDriftScene(1600, q, length, 0.05, 5);
  const DriftParameters parameters = EstimateDriftParameters(RegisteredCentres(scene.model), scene.priors, AlongTrackDistances(scene.priors));
  std::printf("Gauss-Markov: L %.1f m (20), std %.3f m (0.5), white %.4f m (0.05)\n", parameters.correlation_length_m,
              parameters.MarginalStd(), parameters.white_std_m);
  EXPECT_GT(parameters.correlation_length_m, length / 2);
  EXPECT_LT(parameters.correlation_length_m, length * 2);
  EXPECT_GT(parameters.MarginalStd(), 0.25);
  EXPECT_LT(parameters.MarginalStd(), 1.0);
  EXPECT_GT(parameters.white_std_m, 0.025);
  EXPECT_LT(parameters.white_std_m, 0.1);
}

// A filter's unmarked fix moves the navigation 0.5 m between two images that vision ties: a jump.
// The same change where the model itself breaks (a featureless gap, the two images untied) is
// the model's: no jump there, so that the drift cannot hold the break open.
TEST(NavigationDrift, AJumpIsFoundOnlyBetweenImagesThatVisionTies) {
  DriftScene scene = MakeDriftScene(160, 0.0, std::numeric_limits<double>::infinity(), 0.003, 7);
  const image_t after = 101;
  for (auto& [image_id, prior] : scene.priors) {
    if (image_id >= after) prior.cam_from_world.translation -= Eigen::Vector3d(0.5, 0, 0);  // centre +0.5 m east
  }
  const CameraCentres centres = RegisteredCentres(scene.model);
  std::vector<image_t> images;
  for (const auto& [image_id, prior] : scene.priors) images.push_back(image_id);
  const auto along_track = AlongTrackDistances(scene.priors);
  const auto all_tied = [](image_t, image_t) { return true; };
  EXPECT_EQ(NavigationJumps(centres, scene.priors, images, along_track, all_tied), std::set<image_t>{after});
  const auto broken_there = [&](image_t a, image_t b) { return std::max(a, b) != after; };
  EXPECT_TRUE(NavigationJumps(centres, scene.priors, images, along_track, broken_there).empty());
}

TEST(NavigationDrift, KnotsSpanTheTrackAndStartAgainAtEveryFix) {
  DriftScene scene = MakeDriftScene(100, 0.02, std::numeric_limits<double>::infinity(), 0.01, 7);
  scene.priors.at(41).fix = true;  // 20 m along the first line
  std::vector<image_t> images;
  for (image_t id = 1; id <= 100; ++id) images.push_back(id);
  const DriftKnots knots(images, scene.priors, AlongTrackDistances(scene.priors), 5.0);
  ASSERT_EQ(knots.Starts().size(), 2u);
  EXPECT_EQ(knots.Starts()[0].image_id, 1u);
  EXPECT_EQ(knots.Starts()[1].image_id, 41u);
  // No step links the segment before the fix to the one it starts.
  for (const DriftKnots::Step& step : knots.Steps()) EXPECT_NE(step.from + 1, knots.Starts()[1].knot);
  EXPECT_EQ(knots.PlaceOf(41).knot, knots.Starts()[1].knot);
  EXPECT_DOUBLE_EQ(knots.PlaceOf(41).weight, 0.0);
  // Image 3 is 1 m along: a fifth of the way from the first knot to the second.
  EXPECT_EQ(knots.PlaceOf(3).knot, 0);
  EXPECT_NEAR(knots.PlaceOf(3).weight, 0.2, 0.02);  // the noisy priors' path is a little longer
}

}  // namespace
}  // namespace uwsfm
