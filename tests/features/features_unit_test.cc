#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "features/descriptor_matching.h"
#include "features/extract_stage.h"
#include "features/pairing.h"
#include "features/sift.h"
#include "geometry/two_view.h"

namespace uwsfm {
namespace {

cv::Mat TexturedImage(int width, int height, unsigned seed) {
  cv::Mat image(height, width, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2.0);
  cv::normalize(image, image, 0, 255, cv::NORM_MINMAX);
  return image;
}

TEST(Sift, KeypointsFollowCOLMAPsConventionsAndDescriptorsAreRootSift) {
  const cv::Mat image = TexturedImage(320, 240, 1);
  SiftOptions options;
  options.max_features = 300;
  FeatureKeypoints keypoints;
  FeatureDescriptors descriptors;
  ExtractSift(image, cv::Mat(), options, &keypoints, &descriptors);
  ASSERT_EQ(keypoints.size(), 300u);
  ASSERT_EQ(descriptors.rows(), 300);
  ASSERT_EQ(descriptors.cols(), 128);
  for (Eigen::Index r = 0; r < descriptors.rows(); ++r) {
    // RootSIFT: the squares of the unit descriptor sum to one, stored x 512.
    EXPECT_NEAR(descriptors.row(r).cast<double>().norm(), 512.0, 20.0);
  }
  for (const FeatureKeypoint& keypoint : keypoints) {
    EXPECT_GT(keypoint.x, 0.0f);
    EXPECT_LT(keypoint.x, 320.0f);
    EXPECT_GT(std::hypot(keypoint.a11, keypoint.a21), 0.5f);  // scale = sigma
  }
  // A mask keeps features out.
  cv::Mat mask = cv::Mat::zeros(240, 320, CV_8UC1);
  mask(cv::Rect(0, 0, 160, 240)).setTo(255);
  ExtractSift(image, mask, options, &keypoints, &descriptors);
  for (const FeatureKeypoint& keypoint : keypoints) EXPECT_LT(keypoint.x, 165.0f);
  // Upright: orientation 0, so a11 = scale and a21 = 0.
  options.upright = true;
  ExtractSift(image, cv::Mat(), options, &keypoints, &descriptors);
  for (const FeatureKeypoint& keypoint : keypoints) EXPECT_NEAR(keypoint.a21, 0.0f, 1e-6);
}

TEST(Sift, DomainSizePoolingMatchesAsWellAsSift) {
  const cv::Mat image = TexturedImage(320, 240, 2);
  cv::Mat rotated;
  cv::warpAffine(image, rotated, cv::getRotationMatrix2D(cv::Point2f(160, 120), 20, 1.1), image.size());
  for (const bool dsp : {false, true}) {
    SiftOptions options;
    options.max_features = 500;
    options.domain_size_pooling = dsp;
    FeatureKeypoints k1, k2;
    FeatureDescriptors d1, d2;
    ExtractSift(image, cv::Mat(), options, &k1, &d1);
    ExtractSift(rotated, cv::Mat(), options, &k2, &d2);
    const FeatureMatches matches = MatchDescriptors(NormalizedDescriptors(d1), NormalizedDescriptors(d2), {});
    EXPECT_GT(matches.size(), 100u) << (dsp ? "DSP-SIFT" : "SIFT");
  }
}

TEST(SelectSpreadKeypoints, EveryCellGetsItsShare) {
  std::vector<cv::KeyPoint> keypoints;
  // A strong cluster in the top-left corner and weak points everywhere.
  for (int i = 0; i < 1000; ++i) keypoints.emplace_back(cv::Point2f(5 + i % 30, 5 + i / 30), 2.f, 0.f, 1.0f);
  for (int i = 0; i < 400; ++i) keypoints.emplace_back(cv::Point2f(5 + (i % 20) * 15, 5 + (i / 20) * 11), 2.f, 0.f, 0.1f);
  const auto selected = SelectSpreadKeypoints(keypoints, 96, cv::Size(320, 240), 4, 3);
  ASSERT_EQ(selected.size(), 96u);
  int weak = 0;
  for (const cv::KeyPoint& keypoint : selected) weak += keypoint.response < 0.5f;
  EXPECT_GE(weak, 80);  // 11 of 12 cells hold only weak points; each keeps its 8
}

TEST(MatchDescriptors, MutualNearestNeighboursPassingTheRatioTest) {
  std::mt19937 random(4);
  std::normal_distribution<float> normal;
  DescriptorMatrix a(300, 128), b(400, 128);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = normal(random);
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = normal(random);
  // b[2i + 1] is a noisy copy of a[i] for the first 200.
  for (int i = 0; i < 200; ++i) {
    for (int k = 0; k < 128; ++k) b(2 * i + 1, k) = a(i, k) + 0.1f * normal(random);
  }
  for (DescriptorMatrix* m : {&a, &b}) m->rowwise().normalize();
  const FeatureMatches matches = MatchDescriptors(a, b, {});
  ASSERT_EQ(matches.size(), 200u);
  for (const FeatureMatch& match : matches) EXPECT_EQ(match.point2D_idx2, 2 * match.point2D_idx1 + 1);
  DescriptorMatchOptions flann;
  flann.method = DescriptorMatchOptions::Method::kFlann;
  const FeatureMatches approximate = MatchDescriptors(a, b, flann);
  EXPECT_GE(approximate.size(), 190u);  // approximate: a few may be missed
  for (const FeatureMatch& match : approximate) EXPECT_EQ(match.point2D_idx2, 2 * match.point2D_idx1 + 1);
  DescriptorMatchOptions strict;
  strict.max_distance = 0.05;  // tighter than the copies' noise
  EXPECT_LT(MatchDescriptors(a, b, strict).size(), 10u);
}

// Bearings of random points seen from two cameras, as keypoints of a pinhole camera.
struct TwoViewScene {
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  FeatureKeypoints keypoints1, keypoints2;
  FeatureMatches matches;
  Rigid3d cam2_from_cam1;
};

TwoViewScene MakeScene(bool planar, int num_points, double outlier_fraction, unsigned seed) {
  TwoViewScene scene;
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::normal_distribution<double> noise(0, 0.5);
  scene.cam2_from_cam1 = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                                 Eigen::Vector3d(-0.8, 0.1, 0.05));
  for (int i = 0; i < num_points; ++i) {
    const Eigen::Vector3d point(uniform(random) * 2.5, uniform(random) * 2, planar ? 5.0 : 5 + 2 * uniform(random));
    const auto p1 = scene.camera.ImgFromCam(point), p2 = scene.camera.ImgFromCam(scene.cam2_from_cam1 * point);
    scene.keypoints1.push_back({float(p1->x() + noise(random)), float(p1->y() + noise(random))});
    scene.keypoints2.push_back({float(p2->x() + noise(random)), float(p2->y() + noise(random))});
    const bool outlier = uniform(random) * 0.5 + 0.5 < outlier_fraction;
    scene.matches.push_back({static_cast<point2D_t>(i), static_cast<point2D_t>(outlier ? (i * 7 + 3) % num_points : i)});
  }
  return scene;
}

TEST(EstimateTwoViewGeometry, RecoversThePoseAndTheInliers) {
  const TwoViewScene scene = MakeScene(false, 300, 0.3, 5);
  const TwoViewGeometry geometry =
      EstimateTwoViewGeometry(scene.camera, scene.keypoints1, scene.camera, scene.keypoints2, scene.matches, {});
  EXPECT_EQ(geometry.config, TwoViewGeometry::kCalibrated);
  // With 30% outliers and 0.5 px noise the pose is good to about half a degree: ample for
  // verification (the mapper refines poses in bundle adjustment).
  EXPECT_LT(geometry.cam2_from_cam1.rotation.angularDistance(scene.cam2_from_cam1.rotation), 0.015);
  EXPECT_LT((geometry.cam2_from_cam1.translation - scene.cam2_from_cam1.translation.normalized()).norm(), 0.06);
  int true_inliers = 0;
  for (const FeatureMatch& match : geometry.inlier_matches) true_inliers += match.point2D_idx1 == match.point2D_idx2;
  EXPECT_GE(true_inliers, static_cast<int>(geometry.inlier_matches.size()) - 3);  // a few outliers may lie on epipolar lines
  EXPECT_GT(geometry.inlier_matches.size(), 180u);
  // The stored E and F agree with the inliers.
  for (const FeatureMatch& match : geometry.inlier_matches) {
    const Eigen::Vector3d x1(scene.keypoints1[match.point2D_idx1].x, scene.keypoints1[match.point2D_idx1].y, 1);
    const Eigen::Vector3d x2(scene.keypoints2[match.point2D_idx2].x, scene.keypoints2[match.point2D_idx2].y, 1);
    const Eigen::Vector3d line = geometry.F * x1;
    EXPECT_LT(std::abs(x2.dot(line)) / line.head<2>().norm(), 6.0);
  }
}

TEST(EstimateTwoViewGeometry, FlatSeafloorIsPlanarAndNoiseIsDegenerate) {
  const TwoViewScene plane = MakeScene(true, 200, 0.2, 6);
  const TwoViewGeometry planar =
      EstimateTwoViewGeometry(plane.camera, plane.keypoints1, plane.camera, plane.keypoints2, plane.matches, {});
  EXPECT_EQ(planar.config, TwoViewGeometry::kPlanar);
  EXPECT_GT(planar.inlier_matches.size(), 140u);  // of about 160 true matches
  TwoViewScene noise = MakeScene(false, 200, 1.0, 7);
  for (FeatureMatch& match : noise.matches) match.point2D_idx2 = (match.point2D_idx1 * 37 + 11) % 200;
  const TwoViewGeometry degenerate =
      EstimateTwoViewGeometry(noise.camera, noise.keypoints1, noise.camera, noise.keypoints2, noise.matches, {});
  EXPECT_EQ(degenerate.config, TwoViewGeometry::kDegenerate);
  EXPECT_TRUE(degenerate.inlier_matches.empty());
}

// max_error_px is each observation's distance from the point the match triangulates to. A match
// whose second keypoint is moved e px across its epipolar line sits about e/2 px from it in each
// image: at 4 px, e = 7 px is an inlier and e = 11 px is not. (The same threshold on the sum of
// the two observations' errors, as OpenGV scores them, would refuse e above 5.7 px.)
TEST(EstimateTwoViewGeometry, TheThresholdIsEachObservationsError) {
  TwoViewScene scene = MakeScene(false, 300, 0.0, 8);
  const Eigen::Matrix3d E = EssentialMatrix(scene.cam2_from_cam1);
  const auto move_across_epipolar_line = [&](int i, double pixels) {
    const FeatureKeypoint& k1 = scene.keypoints1[i];
    const Eigen::Vector3d line = E * *scene.camera.CamFromImg(Eigen::Vector2d(k1.x, k1.y));  // normalized plane
    // Either side of the line in turn: a shift all to one side would look like another pose.
    const Eigen::Vector2d across = line.head<2>().normalized() * (i % 2 ? pixels : -pixels);
    scene.keypoints2[i].x += static_cast<float>(across.x());
    scene.keypoints2[i].y += static_cast<float>(across.y());
  };
  for (int i = 0; i < 10; ++i) move_across_epipolar_line(i, 7.0);
  for (int i = 10; i < 20; ++i) move_across_epipolar_line(i, 11.0);
  TwoViewOptions options;
  options.max_error_px = 4.0;
  const TwoViewGeometry geometry =
      EstimateTwoViewGeometry(scene.camera, scene.keypoints1, scene.camera, scene.keypoints2, scene.matches, options);
  ASSERT_EQ(geometry.config, TwoViewGeometry::kCalibrated);
  int moved_7 = 0, moved_11 = 0;
  for (const FeatureMatch& match : geometry.inlier_matches) {
    moved_7 += match.point2D_idx1 < 10;
    moved_11 += match.point2D_idx1 >= 10 && match.point2D_idx1 < 20;
  }
  EXPECT_GE(moved_7, 8);  // of 10 (0.5 px noise on top)
  EXPECT_LE(moved_11, 2);
  EXPECT_GE(geometry.inlier_matches.size(), 285u);  // and the 280 others
}

// The detection size follows the feature budget where it is not given: a 12-megapixel seafloor
// frame is detected at about 2,000 px for 8,192 features, a small frame at its own size.
TEST(DetectionSize, ChosenFromTheImageAndTheFeatureBudgetUnlessGiven) {
  ExtractOptions options;
  EXPECT_EQ(DetectionSize(4008, 2672, options), 1995);
  EXPECT_EQ(DetectionSize(2672, 4008, options), 1995);
  EXPECT_EQ(DetectionSize(640, 480, options), 640);
  options.sift.max_features = 4096;
  EXPECT_EQ(DetectionSize(4008, 2672, options), 1411);
  options.sift.max_features = 100000;
  EXPECT_EQ(DetectionSize(8000, 6000, options), 3200);  // at most max_chosen_size
  options.max_image_size = 1600;
  EXPECT_EQ(DetectionSize(4008, 2672, options), 1600);
  EXPECT_EQ(DetectionSize(1000, 800, options), 1000);
  options.max_image_size = -1;
  EXPECT_EQ(DetectionSize(4008, 2672, options), 4008);
}

TEST(Pairing, ModesSelectTheExpectedPairs) {
  std::vector<DatabaseImage> images;
  std::map<image_t, PosePrior> priors;
  for (image_t id = 1; id <= 12; ++id) {
    images.push_back({id, "img_" + std::to_string(id) + ".png", 1});
    if (id != 12) priors[id].cam_from_world.translation = Eigen::Vector3d(-1.0 * id, 0, 0);  // a line, 1 m apart
  }
  PairingOptions options;
  options.mode = PairingOptions::Mode::kExhaustive;
  EXPECT_EQ(SelectPairs(options, images, priors, 3.0, 0.9).size(), 66u);
  options.mode = PairingOptions::Mode::kSequential;
  options.window = 2;
  const auto sequential = SelectPairs(options, images, priors, 3.0, 0.9);
  EXPECT_EQ(sequential.size(), 21u);  // natural order: img_9 is followed by img_10
  EXPECT_NE(std::find(sequential.begin(), sequential.end(), std::make_pair(image_t{9}, image_t{10})), sequential.end());
  options.mode = PairingOptions::Mode::kSpatial;
  options.radius_m = 2.5;
  const auto spatial = SelectPairs(options, images, priors, std::nullopt, 0.9);
  // Images 1..11 within 2.5 m: 10 + 9 pairs; image 12 (no prior) with its 2 predecessors in name order.
  EXPECT_EQ(spatial.size(), 19u + 2u);

  // GPS fixes alone (no attitude, no altitude above ground): no footprint, so the nearest
  // neighbours whatever their distance (a street photo 20 m on still sees the same houses).
  std::map<image_t, PosePrior> gps;
  for (image_t id = 1; id <= 12; ++id) {
    gps[id].cam_from_world.translation = Eigen::Vector3d(-20.0 * id, 0, 0);
    gps[id].covariance.topLeftCorner<3, 3>().diagonal().setConstant(std::numeric_limits<double>::infinity());
  }
  options.radius_m = 0;
  options.max_neighbours = 3;
  const auto nearest = SelectPairs(options, images, gps, std::nullopt, 0.9);
  EXPECT_GE(nearest.size(), 11u + 10u);  // each image with its 3 nearest, 20 to 60 m away
  for (const auto& [a, b] : nearest) EXPECT_LE(b - a, 3u);
  EXPECT_NE(std::find(nearest.begin(), nearest.end(), std::make_pair(image_t{1}, image_t{4})), nearest.end());
  gps[1].covariance.setIdentity();  // one fix with attitude: a vehicle, with the footprint's radius
  EXPECT_TRUE(SelectPairs(options, images, gps, std::nullopt, 0.9).empty());
}

}  // namespace
}  // namespace uwsfm
