// Priors without attitude (EXIF GPS): a model built up to a similarity goes into the world frame
// by its images' prior centres, a street's roll by the cameras' image down.

#include <random>

#include <gtest/gtest.h>

#include "mapper/prior_alignment.h"

namespace uwsfm {
namespace {

// An upright camera at `centre` looking along the world's `forward` (horizontal): image x to the
// right, image y down, z ahead.
Rigid3d UprightCamera(const Eigen::Vector3d& centre, const Eigen::Vector3d& forward) {
  const Eigen::Vector3d z = forward.normalized(), y = -Eigen::Vector3d::UnitZ(), x = y.cross(z);
  Eigen::Matrix3d world_from_cam;
  world_from_cam << x, y, z;
  const Eigen::Quaterniond cam_from_world(Eigen::Matrix3d(world_from_cam.transpose()));
  return Rigid3d(cam_from_world, -(cam_from_world * centre));
}

struct Walk {
  Reconstruction model;  // in an arbitrary frame: turned, shifted and at a third of the scale
  std::map<image_t, PosePrior> priors;
  std::map<image_t, Rigid3d> truth;
};

// Images every 5 m along a street (or, with `lateral`, zig-zagging across a square), GPS fixes of
// `gps_std` metres.
Walk MakeWalk(int num_images, double lateral, double gps_std, unsigned seed) {
  Walk walk;
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0, gps_std);
  Camera camera = MakeDefaultCamera(CameraModelId::kSimplePinhole, 1024, 768, 900);
  camera.camera_id = 1;
  walk.model.AddCamera(camera);
  const Sim3d model_from_world(1.0 / 3.0, Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized())),
                               Eigen::Vector3d(4, -7, 11));
  const Eigen::Vector3d forward(0.6, 0.8, 0);
  for (int k = 0; k < num_images; ++k) {
    const image_t id = static_cast<image_t>(k + 1);
    const Eigen::Vector3d side = (k % 2 ? lateral : -lateral) * Eigen::Vector3d(0.8, -0.6, 0);
    const Eigen::Vector3d centre = Eigen::Vector3d(100, 200, 35) + 5.0 * k * forward + side;
    walk.truth[id] = UprightCamera(centre, forward);
    Image image;
    image.image_id = id;
    image.camera_id = 1;
    image.name = std::to_string(id) + ".jpg";
    image.cam_from_world = TransformPose(model_from_world, walk.truth[id]);
    walk.model.AddImage(image);
    walk.model.RegisterImage(id);
    PosePrior prior;
    prior.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), -(centre + Eigen::Vector3d(noise(random), noise(random), noise(random))));
    prior.covariance.setZero();
    prior.covariance.topLeftCorner<3, 3>().diagonal().setConstant(std::numeric_limits<double>::infinity());
    prior.covariance.bottomRightCorner<3, 3>().diagonal().setConstant(gps_std * gps_std);
    walk.priors[id] = prior;
  }
  return walk;
}

// The largest error of the aligned model's centres (m) and camera orientations (rad).
std::pair<double, double> Errors(const Walk& walk, const Sim3d& world_from_model) {
  double centre = 0, rotation = 0;
  for (const auto& [id, truth] : walk.truth) {
    const Rigid3d aligned = TransformPose(world_from_model, walk.model.GetImage(id).cam_from_world);
    centre = std::max(centre, (aligned.InverseTranslation() - truth.InverseTranslation()).norm());
    rotation = std::max(rotation, aligned.rotation.angularDistance(truth.rotation));
  }
  return {centre, rotation};
}

TEST(PriorAlignment, AStreetGoesOntoItsGpsTrackUpright) {
  const Walk walk = MakeWalk(20, 0.3, 3.0, 1);  // a person weaving a little
  const auto world_from_model = WorldFromModelByPriorCentres(walk.model, walk.priors, {});
  ASSERT_TRUE(world_from_model.has_value());
  EXPECT_NEAR(world_from_model->scale, 3.0, 0.25);  // 3 sigma of 3 m fixes over 95 m
  const auto [centre, rotation] = Errors(walk, *world_from_model);
  EXPECT_LT(centre, 4.0);                    // within the GPS noise over a 95 m street
  EXPECT_LT(rotation, 5.0 * M_PI / 180.0);   // upright: the roll the line leaves open is right
  // Without the image-down rule the roll about the street is the GPS noise's.
  PriorAlignmentOptions no_line;
  no_line.max_line_ratio = 0;
  const auto noise_only = WorldFromModelByPriorCentres(walk.model, walk.priors, no_line);
  ASSERT_TRUE(noise_only.has_value());
  EXPECT_GT(Errors(walk, *noise_only).second, 10.0 * M_PI / 180.0);
}

TEST(PriorAlignment, ASquareAlignsByItsCentresAndTooLittleSpreadWaits) {
  const Walk square = MakeWalk(20, 15.0, 1.0, 2);
  const auto world_from_model = WorldFromModelByPriorCentres(square.model, square.priors, {});
  ASSERT_TRUE(world_from_model.has_value());
  const auto [centre, rotation] = Errors(square, *world_from_model);
  EXPECT_LT(centre, 1.5);
  EXPECT_LT(rotation, 2.0 * M_PI / 180.0);

  // Three images 10 m along with GPS of 10 m: no alignment yet; at any extent, one.
  const Walk start = MakeWalk(3, 0.0, 10.0, 3);
  EXPECT_FALSE(WorldFromModelByPriorCentres(start.model, start.priors, {}).has_value());
  PriorAlignmentOptions any_extent;
  any_extent.min_extent_stds = 0;
  EXPECT_TRUE(WorldFromModelByPriorCentres(start.model, start.priors, any_extent).has_value());

  // TransformReconstruction moves the poses as the similarity says.
  Reconstruction moved = square.model;
  TransformReconstruction(*world_from_model, &moved);
  for (const auto& [id, image] : moved.Images()) {
    EXPECT_LT((image.cam_from_world.InverseTranslation() -
               TransformPose(*world_from_model, square.model.GetImage(id).cam_from_world).InverseTranslation()).norm(),
              1e-9);
  }
}

}  // namespace
}  // namespace uwsfm
