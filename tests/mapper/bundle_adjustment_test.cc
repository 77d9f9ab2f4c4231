#include "mapper/bundle_adjustment.h"

#include <algorithm>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "mapper/cost_functions.h"
#include "mapper/global_adjustment.h"
#include "mapper/point_refinement.h"
#include "mapper/prior_alignment.h"
#include "mapper/track_selection.h"
#include "tests/geometry/looking_down.h"

namespace uwsfm {
namespace {

// Eight downward fisheye cameras 3 m above a rough seafloor, 300 points seen by all.
struct Scene {
  Reconstruction truth, noisy;
  std::map<image_t, PosePrior> priors;
};

// Image `id` at `cam_from_world` seeing every point (keypoints with noise), registered, with a
// prior 5 cm off; the draws in the order the scenes were first written with.
void AddImageSeeingAll(image_t id, const Rigid3d& cam_from_world, const std::vector<Eigen::Vector3d>& points,
                       double pixel_noise, std::mt19937& random, std::normal_distribution<double>& normal,
                       Scene* scene) {
  const Camera& camera = scene->truth.GetCamera(1);
  Image image;
  image.image_id = id;
  image.name = "img" + std::to_string(id);
  image.camera_id = 1;
  image.cam_from_world = cam_from_world;
  for (const Eigen::Vector3d& point : points) {
    Point2D point2D;
    point2D.xy = *camera.ImgFromPoint(cam_from_world * point) + pixel_noise * Eigen::Vector2d(normal(random), normal(random));
    image.points2D.push_back(point2D);
  }
  scene->truth.AddImage(image);
  scene->truth.RegisterImage(id);
  PosePrior prior;
  prior.cam_from_world = cam_from_world;
  prior.cam_from_world.translation += 0.05 * Eigen::Vector3d(normal(random), normal(random), normal(random));
  prior.covariance = Matrix6d::Identity() * 0.01;  // 0.1 m, 0.1 rad
  scene->priors[id] = prior;
}

// Every point in a track of all the images.
void AddTracksOfAll(const std::vector<Eigen::Vector3d>& points, image_t num_images, Scene* scene) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<TrackElement> track;
    for (image_t id = 1; id <= num_images; ++id) track.push_back({id, static_cast<point2D_t>(i)});
    scene->truth.AddPoint3DWithId(i + 1, Point3D{points[i], {0, 0, 0}, -1, track});
  }
}

Scene MakeScene(unsigned seed, double pixel_noise) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1, 1);
  Scene scene;
  Camera camera = MakeDefaultCamera(CameraModelId::kOpenCVFisheye, 640, 480, 420);
  camera.camera_id = 1;
  camera.params[4] = 0.01;
  scene.truth.AddCamera(camera);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 300; ++i) points.emplace_back(2 * uniform(random), 1.5 * uniform(random), -50 + 0.3 * uniform(random));
  for (image_t id = 1; id <= 8; ++id) {
    const Eigen::Vector3d centre(-1.2 + 0.35 * id, 0.3 * std::sin(id), -47);
    const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                            Eigen::AngleAxisd(0.05 * normal(random), Eigen::Vector3d::UnitY()));
    AddImageSeeingAll(id, Rigid3d(world_from_cam.inverse(), -(world_from_cam.inverse() * centre)), points,
                      pixel_noise, random, normal, &scene);
  }
  AddTracksOfAll(points, 8, &scene);
  // The noisy start: poses off by a few centimetres and tenths of a degree, points by 5 cm.
  scene.noisy = scene.truth;
  for (const image_t id : scene.noisy.RegisteredImageIds()) {
    Rigid3d& pose = scene.noisy.GetImage(id).cam_from_world;
    pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.005, Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized())) * pose.rotation;
    pose.translation += 0.03 * Eigen::Vector3d(normal(random), normal(random), normal(random));
  }
  for (point3D_t id = 1; id <= points.size(); ++id) {
    scene.noisy.GetPoint3D(id).xyz += 0.05 * Eigen::Vector3d(normal(random), normal(random), normal(random));
  }
  return scene;
}

double MeanCentreError(const Reconstruction& a, const Reconstruction& b) {
  double sum = 0;
  for (const image_t id : a.RegisteredImageIds()) sum += (a.GetImage(id).CentreInWorld() - b.GetImage(id).CentreInWorld()).norm();
  return sum / a.NumRegisteredImages();
}

TEST(BundleAdjustment, ConvergesToTheNoiseLevelInThePriorsFrame) {
  Scene scene = MakeScene(1, 0.5);
  scene.noisy.UpdatePointErrors();
  const double error_before = scene.noisy.MeanReprojectionError();
  const double centre_error_before = MeanCentreError(scene.noisy, scene.truth);
  const BundleAdjustmentReport report = RunBundleAdjustment({}, scene.priors, &scene.noisy);
  EXPECT_FALSE(report.gauge_fixed);
  EXPECT_LT(report.final_cost, report.initial_cost);
  EXPECT_EQ(report.residuals, 8u * 300u);
  scene.noisy.UpdatePointErrors();
  // Mean pixel error of 2-D Gaussian noise with sigma 0.5: 0.5 * sqrt(pi / 2) = 0.63.
  EXPECT_LT(scene.noisy.MeanReprojectionError(), 0.7);
  EXPECT_GT(error_before, 5.0);
  const double centre_error = MeanCentreError(scene.noisy, scene.truth);
  std::printf("mean centre error %.4f m (before %.4f m)\n", centre_error, centre_error_before);
  EXPECT_LT(centre_error, 0.5 * centre_error_before);
  EXPECT_LT(centre_error, 0.07);  // achieved 0.034 m from 0.145 (priors of 5 cm at 3 m)
}

TEST(BundleAdjustment, WeighsThePriorsAgainstTheKeypointsNoise) {
  // At the true poses and points the residuals are the keypoints' noise (the spread is taken
  // before the solve); a model far from them weighs the priors as a pixel would (the noisy
  // start's residuals are of 5 px and more).
  for (const double noise : {0.2, 0.5}) {
    Scene scene = MakeScene(2, noise);
    Reconstruction at_truth = scene.truth;
    for (const image_t id : at_truth.RegisteredImageIds()) {
      at_truth.GetImage(id).points2D = scene.noisy.GetImage(id).points2D;
    }
    const BundleAdjustmentReport report = RunBundleAdjustment({}, scene.priors, &at_truth);
    std::printf("keypoint noise %.1f px: priors weighed against %.3f px\n", noise, report.reprojection_std_px);
    EXPECT_NEAR(report.reprojection_std_px, noise, 0.1 * noise);  // achieved 0.199, 0.497
  }
  Scene scene = MakeScene(2, 0.5);
  EXPECT_EQ(RunBundleAdjustment({}, scene.priors, &scene.noisy).reprojection_std_px, 1.0);
  BundleAdjustmentOptions stated;
  stated.reprojection_std_px = 0.3;
  scene = MakeScene(2, 0.5);
  EXPECT_EQ(RunBundleAdjustment(stated, scene.priors, &scene.noisy).reprojection_std_px, 0.3);
  scene = MakeScene(2, 0.5);
  EXPECT_EQ(RunBundleAdjustment({}, {}, &scene.noisy).reprojection_std_px, 0.0);  // no priors to weigh
}

// The same scene with the world moved by `offset`: the points and the camera centres (and so
// the priors) by offset, the rotations as they were.
void MoveWorld(const Eigen::Vector3d& offset, Scene* scene) {
  for (Reconstruction* model : {&scene->truth, &scene->noisy}) {
    for (const image_t id : model->RegisteredImageIds()) {
      Rigid3d& pose = model->GetImage(id).cam_from_world;
      pose.translation -= pose.rotation * offset;
    }
    for (point3D_t id = 1; id <= model->Points3D().size(); ++id) model->GetPoint3D(id).xyz += offset;
  }
  for (auto& [id, prior] : scene->priors) prior.cam_from_world.translation -= prior.cam_from_world.rotation * offset;
}

TEST(BundleAdjustment, ASurveyThousandsOfMetresDeepConvergesAsOneNearTheSurface) {
  // The ENU origin is at the sea surface: a nodule field at 4,100 m is 4,100 m from it, where
  // a camera's rotation and translation move its points almost alike.
  Scene near = MakeScene(5, 0.5), deep = MakeScene(5, 0.5);
  const Eigen::Vector3d offset(30, -20, -4050);
  MoveWorld(offset, &deep);
  const BundleAdjustmentReport near_report = RunBundleAdjustment({}, near.priors, &near.noisy);
  const BundleAdjustmentReport deep_report = RunBundleAdjustment({}, deep.priors, &deep.noisy);
  EXPECT_LE(deep_report.iterations, near_report.iterations + 1);
  EXPECT_NEAR(deep_report.final_cost, near_report.final_cost, 1e-6 * near_report.final_cost);
  for (const image_t id : near.noisy.RegisteredImageIds()) {
    EXPECT_LT((deep.noisy.GetImage(id).CentreInWorld() - offset - near.noisy.GetImage(id).CentreInWorld()).norm(), 1e-6);
  }
}

TEST(BundleAdjustment, EachLinearSolverReachesTheSameOptimum) {
  // Dense Schur (8 variable poses < 50), sparse Schur and ITERATIVE_SCHUR: one problem, one
  // minimum. A solver that stopped early or solved a different system would part from it.
  Scene dense = MakeScene(2, 0.5), sparse = MakeScene(2, 0.5), iterative = MakeScene(2, 0.5);
  BundleAdjustmentOptions options;
  options.function_tolerance = 1e-10;
  const double dense_cost = RunBundleAdjustment(options, dense.priors, &dense.noisy).final_cost;
  options.dense_below_images = 1;
  const double sparse_cost = RunBundleAdjustment(options, sparse.priors, &sparse.noisy).final_cost;
  options.iterative_from_images = 1;
  const double iterative_cost = RunBundleAdjustment(options, iterative.priors, &iterative.noisy).final_cost;
  EXPECT_NEAR(sparse_cost, dense_cost, 1e-6 * dense_cost);
  EXPECT_NEAR(iterative_cost, dense_cost, 1e-4 * dense_cost);
  for (const image_t id : dense.noisy.RegisteredImageIds()) {
    const Eigen::Vector3d centre = dense.noisy.GetImage(id).CentreInWorld();
    EXPECT_LT((sparse.noisy.GetImage(id).CentreInWorld() - centre).norm(), 1e-6);
    EXPECT_LT((iterative.noisy.GetImage(id).CentreInWorld() - centre).norm(), 1e-4);  // 0.1 mm at 3 m
  }
}

TEST(BundleAdjustment, WithoutPriorsTheGaugeIsFixedAsCOLMAPDoes) {
  Scene scene = MakeScene(2, 0.3);
  const Rigid3d first = scene.noisy.GetImage(1).cam_from_world;
  const BundleAdjustmentReport report = RunBundleAdjustment({}, {}, &scene.noisy);
  EXPECT_TRUE(report.gauge_fixed);
  EXPECT_EQ(scene.noisy.GetImage(1).cam_from_world.translation, first.translation);
  scene.noisy.UpdatePointErrors();
  EXPECT_LT(scene.noisy.MeanReprojectionError(), 0.45);
}

TEST(BundleAdjustment, RefinesTheFocalLengthWhenAsked) {
  Scene scene = MakeScene(3, 0.3);
  Camera& camera = const_cast<Camera&>(scene.noisy.GetCamera(1));
  camera.params[0] = camera.params[1] = 440;  // 5% off
  BundleAdjustmentOptions options;
  options.refine_focal_length = true;
  RunBundleAdjustment(options, scene.priors, &scene.noisy);
  // From 5% off to within 1%: over a nearly flat floor focal length and depth trade off,
  // and the priors (5 cm noise at 3 m) hold the depth only so well.
  EXPECT_NEAR(scene.noisy.GetCamera(1).params[0], 420, 4.2);
  EXPECT_EQ(scene.noisy.GetCamera(1).params[2], 320);  // principal point held
}

// Behind a port: eight cameras 3 m above a floor of +-1 m relief (ranges 2-4 m, which a port's
// refraction needs to show), 300 points each seen through the port by all of them; the start
// as MakeScene's.
Scene MakePortScene(const PortHousing& housing, double pixel_noise) {
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1, 1);
  Scene scene;
  Camera camera = MakeDefaultCamera(CameraModelId::kOpenCVFisheye, 1280, 960, 840);
  camera.camera_id = 1;
  camera.housing = housing;
  scene.truth.AddCamera(camera);
  std::vector<Rigid3d> poses;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d centre(-0.6 + 0.17 * k, 0.15 * std::sin(k), 3);
    const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                            Eigen::AngleAxisd(0.05 * normal(random), Eigen::Vector3d::UnitY()));
    poses.emplace_back(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
  }
  std::vector<Eigen::Vector3d> points;
  while (points.size() < 300) {
    const Eigen::Vector3d point(1.2 * uniform(random), 1.0 * uniform(random), uniform(random));
    if (std::all_of(poses.begin(), poses.end(), [&](const Rigid3d& pose) {
          const auto pixel = camera.ImgFromPoint(pose * point);
          return pixel && camera.IsInImage(*pixel);
        })) {
      points.push_back(point);
    }
  }
  for (image_t id = 1; id <= 8; ++id) AddImageSeeingAll(id, poses[id - 1], points, pixel_noise, random, normal, &scene);
  AddTracksOfAll(points, 8, &scene);
  scene.noisy = scene.truth;
  for (point3D_t id = 1; id <= points.size(); ++id) {
    scene.noisy.GetPoint3D(id).xyz += 0.02 * Eigen::Vector3d(normal(random), normal(random), normal(random));
  }
  return scene;
}

// Started 1 cm and 1.5 degrees off (flat) or at a centred dome (the truth 4.5 mm off), the port
// is found from the spread of ranges; held at the start, the residuals stay above the noise
// (0.26 and 0.24 px against 0.23).
TEST(BundleAdjustment, RefinesAFlatPortsDistanceAndTiltAndADomesDecentring) {
  PortHousing flat;
  flat.type = PortType::kFlat;
  flat.interface_distance = 0.05;
  flat.glass_thickness = 0.03;
  flat.interface_normal = Eigen::AngleAxisd(1.5 * M_PI / 180, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  PortHousing dome;
  dome.type = PortType::kDome;
  dome.dome_centre = Eigen::Vector3d(0.004, -0.002, 0.001);
  dome.dome_radius = 0.05;
  dome.glass_thickness = 0.008;
  for (const PortHousing& truth : {flat, dome}) {
    Scene scene = MakePortScene(truth, 0.2);
    PortHousing start = truth;
    start.interface_distance = 0.04;
    start.interface_normal = Eigen::Vector3d::UnitZ();
    start.dome_centre.setZero();
    scene.noisy.GetCamera(1).housing = start;
    Reconstruction held = scene.noisy;
    BundleAdjustmentOptions options;
    options.refine_housing = true;
    RunBundleAdjustment(options, scene.priors, &scene.noisy);
    RunBundleAdjustment({}, scene.priors, &held);
    scene.noisy.UpdatePointErrors();
    held.UpdatePointErrors();
    const PortHousing& refined = scene.noisy.GetCamera(1).housing;
    std::printf("%s: distance %.5f m, normal %.4f deg off, centre %.5f m off; RE %.3f px (held at the start: %.3f px)\n",
                std::string(PortTypeName(truth.type)).c_str(), refined.interface_distance,
                std::acos(std::min(1.0, refined.interface_normal.dot(truth.interface_normal))) * 180 / M_PI,
                (refined.dome_centre - truth.dome_centre).norm(), scene.noisy.MeanReprojectionError(),
                held.MeanReprojectionError());
    EXPECT_EQ(refined.glass_thickness, truth.glass_thickness);  // held
    if (truth.type == PortType::kFlat) {
      EXPECT_NEAR(refined.interface_distance, 0.05, 0.002);  // achieved 1.2 mm off, from 10
      EXPECT_NEAR(refined.interface_normal.norm(), 1.0, 1e-12);
      EXPECT_LT(std::acos(std::min(1.0, refined.interface_normal.dot(truth.interface_normal))),
                0.3 * M_PI / 180);  // achieved 0.005 degrees, from 1.5
    } else {
      EXPECT_EQ(refined.dome_radius, truth.dome_radius);  // held
      EXPECT_LT((refined.dome_centre - truth.dome_centre).norm(), 0.001);  // achieved 0.49 mm, from 4.5
    }
    EXPECT_LT(scene.noisy.MeanReprojectionError(), 0.3);  // 2-D noise of 0.2 px: 0.25 mean; achieved 0.23
    EXPECT_GT(held.MeanReprojectionError(), scene.noisy.MeanReprojectionError());
  }
}

// The spread of the camera centres about their mean: the model's scale.
double CentreSpread(const Reconstruction& model) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const image_t id : model.RegisteredImageIds()) mean += model.GetImage(id).CentreInWorld();
  mean /= model.NumRegisteredImages();
  double spread = 0;
  for (const image_t id : model.RegisteredImageIds()) spread += (model.GetImage(id).CentreInWorld() - mean).norm();
  return spread / model.NumRegisteredImages();
}

TEST(BundleAdjustment, TheAltimeterHoldsTheScaleWherePositionFixesAreOff) {
  Scene scene = MakeScene(4, 0.3);
  // Navigation 5% too small about its centre, as a DVL with a scale error leaves it; the
  // altimeter right: each camera's height above the points seen about its nadir.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& [id, prior] : scene.priors) mean += prior.CentreInWorld();
  mean /= scene.priors.size();
  for (auto& [id, prior] : scene.priors) {
    const Eigen::Vector3d centre = mean + 0.95 * (prior.CentreInWorld() - mean);
    prior.cam_from_world.translation = -(prior.cam_from_world.rotation * centre);
    prior.covariance = Matrix6d::Identity() * 0.0025;  // 5 cm, overconfident as fused navigation is
    const Image& image = scene.truth.GetImage(id);
    double height = 0;
    int count = 0;
    for (const Point2D& point2D : image.points2D) {
      const Eigen::Vector3d ray = scene.truth.GetPoint3D(point2D.point3D_id).xyz - image.CentreInWorld();
      if (-ray.z() < std::cos(30 * M_PI / 180) * ray.norm()) continue;
      height += -ray.z();
      ++count;
    }
    prior.altitude_m = height / count;
    prior.altitude_std_m = 0.03;
  }
  Scene without = scene;
  BundleAdjustmentOptions options;
  RunBundleAdjustment(options, scene.priors, &scene.noisy);
  options.use_altitude_priors = false;
  RunBundleAdjustment(options, without.priors, &without.noisy);
  const double true_spread = CentreSpread(scene.truth);
  EXPECT_NEAR(CentreSpread(scene.noisy) / true_spread, 1.0, 0.01);
  EXPECT_LT(CentreSpread(without.noisy) / true_spread, 0.97);  // the fixes' scale, without it
}

// A 60-image lawnmower 3 m over a rolling seafloor, each camera seeing the points in its view,
// with priors 5 cm off and an exact altimeter. The model starts 3% too large, as incremental
// growth can leave it: every camera and point moving together is the adjustment's slowest mode
// (Levenberg-Marquardt damps it by each parameter's own curvature), and started there a flat-port
// survey's final adjustment stopped 2% off in one of three runs (MapperBehindAPortOnSurvey). So
// the whole model starts at the altimeter's scale. This small scene converges from 3% off either
// way (0.9993 without the start); what is checked here is that start: achieved 1/1.03 to 0.11%
// (bound 0.3%: the floor's curvature under the footprint), the true scale to 0.09% after (0.2%).
TEST(BundleAdjustment, AWholeModelOffInScaleStartsAtTheAltimetersScale) {
  std::mt19937 random(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0, 1);
  const auto floor = [](double x, double y) { return 0.3 * std::sin(0.7 * x) * std::cos(0.5 * y); };
  Scene scene;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  camera.camera_id = 1;
  scene.truth.AddCamera(camera);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 4000; ++i) {
    const double x = -2 + 14 * uniform(random), y = -2 + 12.5 * uniform(random);
    points.emplace_back(x, y, floor(x, y));
  }
  std::vector<std::vector<TrackElement>> tracks(points.size());
  image_t id = 1;
  for (int line = 0; line < 6; ++line) {
    for (int step = 0; step < 10; ++step, ++id) {
      const double x = line % 2 == 0 ? step : 9 - step, y = 1.5 * line;
      const Eigen::Vector3d centre(x, y, floor(x, y) + 3.0);
      const Rigid3d cam_from_world = testing::LookingDownFrom(centre, 0.0);
      Image image;
      image.image_id = id;
      image.name = "img" + std::to_string(id);
      image.camera_id = 1;
      image.cam_from_world = cam_from_world;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const auto pixel = camera.ImgFromPoint(cam_from_world * points[i]);
        if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() > 640 || pixel->y() > 480) continue;
        tracks[i].push_back({id, static_cast<point2D_t>(image.points2D.size())});
        Point2D point2D;
        point2D.xy = *pixel + 0.3 * Eigen::Vector2d(normal(random), normal(random));
        image.points2D.push_back(point2D);
      }
      scene.truth.AddImage(image);
      scene.truth.RegisterImage(id);
      PosePrior prior;
      prior.cam_from_world = cam_from_world;
      prior.cam_from_world.translation += 0.05 * Eigen::Vector3d(normal(random), normal(random), normal(random));
      prior.covariance = Matrix6d::Identity() * 0.01;
      prior.altitude_m = 3.0;
      prior.altitude_std_m = 0.03;
      scene.priors[id] = prior;
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (tracks[i].size() >= 2) scene.truth.AddPoint3DWithId(i + 1, Point3D{points[i], {0, 0, 0}, -1, tracks[i]});
  }
  scene.noisy = scene.truth;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const image_t image_id : scene.noisy.RegisteredImageIds()) mean += scene.noisy.GetImage(image_id).CentreInWorld();
  mean /= scene.noisy.NumRegisteredImages();
  TransformReconstruction(Sim3d(1.03, Eigen::Quaterniond::Identity(), (1 - 1.03) * mean), &scene.noisy);

  const BundleAdjustmentReport report = RunBundleAdjustment(BundleAdjustmentOptions(), scene.priors, &scene.noisy);
  std::printf("rescaled by %.5f; scale after %.5f\n", report.rescaled_by,
              CentreSpread(scene.noisy) / CentreSpread(scene.truth));
  EXPECT_NEAR(report.rescaled_by, 1 / 1.03, 3e-3);
  EXPECT_NEAR(CentreSpread(scene.noisy) / CentreSpread(scene.truth), 1.0, 2e-3);
}

TEST(BundleAdjustment, RefinesTheCameraMountingFromTheNavigationAttitude) {
  Scene scene = MakeScene(5, 0.3);
  // The navigation knows each body pose; the drawing's mounting is 1.5 degrees off the truth.
  const Rigid3d body_from_camera(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                                 Eigen::Vector3d(0.4, 0.0, 0.2));
  RigExtrinsic rig;
  rig.nominal = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(1.5 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized())) *
                            body_from_camera.rotation,
                        body_from_camera.translation);
  rig.refined = rig.nominal;
  for (auto& [id, prior] : scene.priors) {
    const Rigid3d body_from_world = body_from_camera * scene.truth.GetImage(id).cam_from_world;
    prior.cam_from_world = rig.nominal.Inverse() * body_from_world;
    prior.covariance = Matrix6d::Identity() * 1e-4;  // 0.6 degrees, 1 cm
  }
  BundleAdjustmentOptions options;
  options.refine_body_from_camera = true;
  RunBundleAdjustment(options, scene.priors, &scene.noisy, {}, nullptr, &rig);
  EXPECT_LT(RotationDistance(rig.refined.rotation, body_from_camera.rotation) * 180 / M_PI, 0.2);
  EXPECT_LT((rig.refined.translation - body_from_camera.translation).norm(), 0.02);
  EXPECT_LT(MeanCentreError(scene.noisy, scene.truth), 0.02);
}

// The cell of a 2D point in a grid of cells_per_side x cells_per_side over its image.
int CellOf(const Point2D& point2D, const Camera& camera, int cells_per_side) {
  const int col = std::clamp(static_cast<int>(point2D.xy.x() / camera.width * cells_per_side), 0, cells_per_side - 1);
  const int row = std::clamp(static_cast<int>(point2D.xy.y() / camera.height * cells_per_side), 0, cells_per_side - 1);
  return row * cells_per_side + col;
}

// The selected observations of each cell of each registered image, and the points in that cell.
struct CellCount {
  int selected = 0, points = 0;
};
std::map<std::pair<image_t, int>, CellCount> CountCells(const Reconstruction& model, const std::vector<point3D_t>& selected,
                                                       int cells_per_side) {
  std::map<std::pair<image_t, int>, CellCount> cells;
  for (const image_t id : model.RegisteredImageIds()) {
    const Image& image = model.GetImage(id);
    const Camera& camera = model.GetCamera(image.camera_id);
    for (const Point2D& point2D : image.points2D) {
      if (!point2D.HasPoint3D()) continue;
      CellCount& cell = cells[{id, CellOf(point2D, camera, cells_per_side)}];
      ++cell.points;
      cell.selected += std::binary_search(selected.begin(), selected.end(), point2D.point3D_id);
    }
  }
  return cells;
}

TEST(TrackSelection, EveryCellOfEveryImageKeepsItsLongestBestTracks) {
  Scene scene = MakeScene(6, 0.5);
  Reconstruction& model = scene.truth;
  model.UpdatePointErrors();
  TrackSelectionOptions options;
  options.grid_cells = 4;
  options.observations_per_cell = 2;
  // The first image's cells, and the best-fitting point of each.
  const Image& first = model.GetImage(1);
  const auto cell_of = [&](const Point2D& point2D) { return CellOf(point2D, model.GetCamera(1), options.grid_cells); };
  const auto best_in = [&](int cell, point3D_t excluded) {
    point3D_t best = 0;
    for (const Point2D& point2D : first.points2D) {
      if (cell_of(point2D) != cell || point2D.point3D_id == excluded) continue;
      if (best == 0 || model.GetPoint3D(point2D.point3D_id).error < model.GetPoint3D(best).error) best = point2D.point3D_id;
    }
    return best;
  };
  // The best-fitting point of the fullest cell, seen by two images only: a short track loses
  // to the longer ones however well it fits.
  std::map<int, int> points_in_cell;
  for (const Point2D& point2D : first.points2D) ++points_in_cell[cell_of(point2D)];
  const int fullest = std::max_element(points_in_cell.begin(), points_in_cell.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; })->first;
  ASSERT_GT(points_in_cell[fullest], 10);
  const point3D_t short_track = best_in(fullest, 0);
  const std::vector<TrackElement> track = model.GetPoint3D(short_track).track;
  for (std::size_t i = 2; i < track.size(); ++i) model.DeleteObservation(track[i].image_id, track[i].point2D_idx);

  const std::vector<point3D_t> selected = SelectTracks(model, options);
  EXPECT_TRUE(std::is_sorted(selected.begin(), selected.end()));
  EXPECT_EQ(SelectTracks(model, options), selected);
  EXPECT_FALSE(std::binary_search(selected.begin(), selected.end(), short_track));
  // Eight images of 16 cells and 300 points seen by all: a few dozen points hold them all.
  EXPECT_LT(selected.size(), 80u);
  for (const auto& [cell, count] : CountCells(model, selected, options.grid_cells)) {
    EXPECT_GE(count.selected, std::min(count.points, options.observations_per_cell))
        << "image " << cell.first << " cell " << cell.second;
  }
  // The first image visited chose in each of its cells the best-fitting of the long tracks.
  for (const auto& [cell, count] : points_in_cell) {
    EXPECT_TRUE(std::binary_search(selected.begin(), selected.end(), best_in(cell, short_track))) << "cell " << cell;
  }
}

TEST(GlobalAdjustment, OnSelectedTracksHoldsThePosesAndRefinesEveryOtherPoint) {
  Scene scene = MakeScene(1, 0.5);
  Scene whole = scene;
  BundleAdjustmentOptions options;
  options.threads = 1;  // the same sums in the same order, for the comparison to the digit
  const BundleAdjustmentReport whole_report = RunBundleAdjustment(options, whole.priors, &whole.noisy);
  TrackSelectionOptions selection;
  selection.grid_cells = 4;

  // Up to its size the model is adjusted whole, exactly as RunBundleAdjustment does.
  selection.above_observations = scene.noisy.NumObservations();
  Scene same = scene;
  const GlobalAdjustmentReport same_report = AdjustGlobally(options, selection, same.priors, &same.noisy);
  EXPECT_EQ(same_report.selected_points, 0u);
  EXPECT_EQ(same_report.poses.final_cost, whole_report.final_cost);

  selection.above_observations = 0;
  const GlobalAdjustmentReport report = AdjustGlobally(options, selection, scene.priors, &scene.noisy);
  EXPECT_GT(report.selected_points, 0u);
  EXPECT_LT(report.selected_points, 80u);
  EXPECT_EQ(report.selected_observations, 8 * report.selected_points);
  EXPECT_EQ(report.selected_points + report.refined_points, 300u);
  EXPECT_EQ(report.unrefined_points, 0u);
  EXPECT_LT(report.poses.residuals, whole_report.residuals);
  // Poses as good as from every point, and every point fitted at them.
  std::printf("mean centre error %.4f m (all tracks %.4f m)\n", MeanCentreError(scene.noisy, scene.truth),
              MeanCentreError(whole.noisy, whole.truth));
  EXPECT_LT(MeanCentreError(scene.noisy, scene.truth), 1.5 * MeanCentreError(whole.noisy, whole.truth));
  EXPECT_LT(MeanCentreError(scene.noisy, scene.truth), 0.07);  // achieved 0.035 m (all tracks 0.034)
  scene.noisy.UpdatePointErrors();
  whole.noisy.UpdatePointErrors();
  EXPECT_LT(scene.noisy.MeanReprojectionError(), 0.7);
  EXPECT_NEAR(scene.noisy.MeanReprojectionError(), whole.noisy.MeanReprojectionError(), 0.05);
}

// Points 5 cm off at exact poses: each refined alone lands where a bundle adjustment with every
// pose held puts it.
TEST(RefinePointsAlone, ReachesTheHeldPoseAdjustmentsOptimum) {
  Scene scene = MakeScene(3, 0.5);
  for (const image_t id : scene.truth.RegisteredImageIds()) {
    scene.noisy.GetImage(id).cam_from_world = scene.truth.GetImage(id).cam_from_world;
  }
  std::vector<point3D_t> ids;
  for (point3D_t id = 1; id <= 300; ++id) ids.push_back(id);

  BundleAdjustmentOptions options;
  options.function_tolerance = 1e-10;  // both to their optimum, for the comparison
  Reconstruction alone = scene.noisy;
  const PointRefinementReport report = RefinePointsAlone(options, ids, &alone);
  EXPECT_EQ(report.refined, 300u);
  EXPECT_EQ(report.failed, 0u);

  Reconstruction held = scene.noisy;
  const std::vector<image_t> registered = held.RegisteredImageIds();
  RunBundleAdjustment(options, scene.priors, &held, {registered.begin(), registered.end()}, nullptr, nullptr, &ids);
  double worst_apart = 0, error_before = 0, error_after = 0;
  for (const point3D_t id : ids) {
    worst_apart = std::max(worst_apart, (alone.GetPoint3D(id).xyz - held.GetPoint3D(id).xyz).norm());
    error_before += (scene.noisy.GetPoint3D(id).xyz - scene.truth.GetPoint3D(id).xyz).norm() / ids.size();
    error_after += (alone.GetPoint3D(id).xyz - scene.truth.GetPoint3D(id).xyz).norm() / ids.size();
  }
  std::printf("refined alone: %.2f iterations a point, %.3g m from the held-pose adjustment's; point error %.4f m "
              "(before %.4f m)\n",
              static_cast<double>(report.iterations) / report.refined, worst_apart, error_after, error_before);
  // Achieved: 9 micrometres apart (the adjustment stops on its whole cost's change, each point
  // here on its own), against 6 mm of error from the truth (80 mm before).
  EXPECT_LT(worst_apart, 2e-5);
  EXPECT_LT(error_after, 0.15 * error_before);
}

TEST(PosePriorCost, IsTheWhitenedPriorError) {
  PosePrior prior;
  prior.cam_from_world = Rigid3d(Eigen::Quaterniond(0.3, 0.9, -0.2, 0.1), Eigen::Vector3d(1, -2, 3));
  prior.covariance = Matrix6d::Identity() * 0.04;
  prior.covariance(0, 0) = 0.01;
  const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ())) * prior.cam_from_world.rotation,
                     prior.cam_from_world.translation + Eigen::Vector3d(0.1, 0, -0.05));
  PosePriorCost cost(prior);
  double residuals[6];
  ASSERT_TRUE(cost(pose.rotation.coeffs().data(), pose.translation.data(), residuals));
  const Vector6d expected = SqrtInformation(prior.covariance) * PosePriorError(pose, prior.cam_from_world);
  EXPECT_LT((Eigen::Map<Vector6d>(residuals) - expected).norm(), 1e-12);
  ASSERT_TRUE(cost(prior.cam_from_world.rotation.coeffs().data(), prior.cam_from_world.translation.data(), residuals));
  EXPECT_LT(Eigen::Map<Vector6d>(residuals).norm(), 1e-12);
}

}  // namespace
}  // namespace uwsfm
