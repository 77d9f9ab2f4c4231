// Calibration from simulated chessboard and ChArUco images: the camera in air, then its port in
// water, against the truth the images were rendered with.

#include "mapper/camera_calibration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/angles.h"
#include "features/board_detection.h"
#include "sim/board_images.h"

namespace uwsfm {
namespace {

// The board's views: rendered at `poses`, its corners detected; the count found is returned.
std::vector<BoardView> DetectedViews(const Camera& camera, const CalibrationBoard& board,
                                     const std::vector<Rigid3d>& poses) {
  const sim::BoardRenderer renderer(camera, board);
  const BoardDetector detector(board);
  std::vector<BoardView> views;
  for (std::size_t v = 0; v < poses.size(); ++v) {
    const cv::Mat image = renderer.Render(poses[v], 1.0, v + 1);
    const std::optional<BoardDetection> found = detector.Detect(image);
    if (found) views.push_back({"view" + std::to_string(v), found->corner_ids, found->pixels});
  }
  return views;
}

CalibrationBoard Charuco() {
  CalibrationBoard board;
  board.type = BoardType::kCharuco;
  return board;
}

Camera TrueCamera() {
  Camera camera = MakeDefaultCamera(CameraModelId::kOpenCV, 800, 600, 620);
  camera.camera_id = 1;
  camera.params = {620.0, 618.5, 402.3, 297.8, -0.18, 0.04, 0.0004, -0.0003};
  return camera;
}

TEST(BoardDetection, FindsNothingWhereThereIsNoBoard) {
  for (const CalibrationBoard& board : {CalibrationBoard{}, Charuco()}) {
    const BoardDetector detector(board);
    EXPECT_FALSE(detector.Detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))));
    EXPECT_FALSE(detector.Detect(cv::Mat()));
  }
  CalibrationBoard unknown = Charuco();
  unknown.dictionary = "DICT_9X9_1";
  EXPECT_THROW(BoardDetector{unknown}, std::invalid_argument);
}

// A ChArUco board half out of view: the corners it shows, each named by its id and found where
// the truth projects it. Achieved over 10 views (5 partial, 468 corners): every corner id right,
// 0.110 px RMS, 0.37 px at most.
TEST(BoardDetection, NamesTheCornersOfAChArUcoBoardPartlyOutOfView) {
  const CalibrationBoard board = Charuco();
  const std::vector<Eigen::Vector3d> corners = BoardCorners(board);
  const Camera camera = TrueCamera();
  const std::vector<Rigid3d> poses = sim::BoardPoses(camera, board, 10, 0.4, 1.0, 3);
  const sim::BoardRenderer renderer(camera, board);
  const BoardDetector detector(board);
  std::size_t views = 0, partial = 0, found = 0;
  double squared = 0, worst = 0;
  for (std::size_t v = 0; v < poses.size(); ++v) {
    const std::optional<BoardDetection> detection = detector.Detect(renderer.Render(poses[v], 1.0, v + 1));
    if (!detection) continue;
    ++views;
    if (detection->corner_ids.size() < corners.size()) ++partial;
    for (std::size_t k = 0; k < detection->corner_ids.size(); ++k) {
      const Eigen::Vector2d truth = *camera.ImgFromPoint(poses[v] * corners[detection->corner_ids[k]]);
      const double error = (detection->pixels[k] - truth).norm();
      squared += error * error;
      worst = std::max(worst, error);
      ++found;
    }
  }
  std::printf("%zu of %zu views found, %zu partial, %zu corners, %.3f px RMS, %.3f px at most\n", views, poses.size(),
              partial, found, std::sqrt(squared / found), worst);
  EXPECT_GE(views, 9u);
  EXPECT_GE(partial, 2u);               // the test sees partial views
  EXPECT_LT(std::sqrt(squared / found), 0.15);
  EXPECT_LT(worst, 0.5);                // a wrong id would be a square (about 30 px) off
}

// Achieved in water (20 views at 0.35-1.6 m, adjusted with the air views): the flat port's
// distance 0.7 mm off (from 10) and its normal 0.07 degrees (from 1), 0.11 px; the dome's
// centre 0.40 mm off (from 3.6), 0.14 px.
TEST(CameraCalibration, FromSimulatedBoardsRecoversTheIntrinsicsInAirAndTheFlatPortAndTheDomesDecentringInWater) {
  const CalibrationBoard board;
  const std::vector<Eigen::Vector3d> corners = BoardCorners(board);
  const Camera truth = TrueCamera();
  const std::vector<BoardView> in_air = DetectedViews(truth, board, sim::BoardPoses(truth, board, 14, 0.5, 1.1, 1));
  ASSERT_GE(in_air.size(), 12u);  // the sector detector finds nearly every rendered board
  const CameraCalibration air = CalibrateInAir(CameraModelId::kOpenCV, truth.width, truth.height, corners, in_air);
  std::printf("in air: %zu views, RMS %.3f px; f %.2f %.2f, c %.2f %.2f, k1 %.4f\n", in_air.size(), air.total_rms_px,
              air.camera.params[0], air.camera.params[1], air.camera.params[2], air.camera.params[3],
              air.camera.params[4]);
  // Achieved: 0.114 px, f 0.08% off, the principal point 0.4 and 0.45 px off, k1 0.004 off.
  EXPECT_LT(air.total_rms_px, 0.2);
  EXPECT_NEAR(air.camera.params[0], truth.params[0], 0.002 * truth.params[0]);
  EXPECT_NEAR(air.camera.params[2], truth.params[2], 1.0);
  EXPECT_NEAR(air.camera.params[3], truth.params[3], 1.0);
  EXPECT_NEAR(air.camera.params[4], truth.params[4], 0.01);

  PortHousing flat;
  flat.type = PortType::kFlat;
  flat.interface_distance = 0.03;
  flat.glass_thickness = 0.012;
  flat.interface_normal = Eigen::AngleAxisd(1.0 * kDegToRad, Eigen::Vector3d(1, 1, 0).normalized()) * Eigen::Vector3d::UnitZ();
  PortHousing dome;
  dome.type = PortType::kDome;
  dome.dome_centre = Eigen::Vector3d(0.003, -0.002, 0.002);
  dome.dome_radius = 0.05;
  dome.glass_thickness = 0.008;
  for (const PortHousing& port : {flat, dome}) {
    Camera in_water = truth;
    in_water.housing = port;
    const std::vector<BoardView> views =
        DetectedViews(in_water, board, sim::BoardPoses(in_water, board, 20, 0.35, 1.6, 2));
    ASSERT_GE(views.size(), 12u);
    PortHousing nominal = port;  // the drawing's: a flat port 1 cm off and square, a centred dome
    nominal.interface_distance = 0.02;
    nominal.interface_normal = Eigen::Vector3d::UnitZ();
    nominal.dome_centre.setZero();
    const CameraCalibration fitted = CalibrateHousing(air, in_air, nominal, corners, views);
    const PortHousing& found = fitted.camera.housing;
    const double normal_error = std::acos(std::min(1.0, found.interface_normal.dot(port.interface_normal)));
    std::printf("%s: %zu views, RMS %.3f px; distance %.4f m, normal %.3f deg off, centre %.2f mm off\n",
                std::string(PortTypeName(port.type)).c_str(), views.size(), fitted.total_rms_px,
                found.interface_distance, normal_error / kDegToRad, 1e3 * (found.dome_centre - port.dome_centre).norm());
    EXPECT_LT(fitted.total_rms_px, 0.15);
    EXPECT_EQ(fitted.rms_px.size(), views.size());
    if (port.type == PortType::kFlat) {
      EXPECT_NEAR(found.interface_distance, 0.03, 0.003);
      EXPECT_LT(normal_error, 0.5 * kDegToRad);
    } else {
      EXPECT_LT((found.dome_centre - port.dome_centre).norm(), 0.001);
    }
  }
}

// The same session on a ChArUco board, its views partly out of the image (the corners they show
// near the image's edges). Achieved: in air 11 of 13 views used (two boards seen small and
// grazing left out), 0.122 px, f 0.22% off, the principal point 0.13 px off; the flat port's
// distance under 0.1 mm off (from 10) and its normal 0.034 degrees (from 1), 0.135 px.
TEST(CameraCalibration, FromSimulatedChArUcoBoardsPartlyOutOfViewRecoversTheIntrinsicsAndTheFlatPort) {
  const CalibrationBoard board = Charuco();
  const std::vector<Eigen::Vector3d> corners = BoardCorners(board);
  const Camera truth = TrueCamera();
  const std::vector<BoardView> in_air = DetectedViews(truth, board, sim::BoardPoses(truth, board, 14, 0.5, 1.1, 1));
  ASSERT_GE(in_air.size(), 12u);
  const CameraCalibration air = CalibrateInAir(CameraModelId::kOpenCV, truth.width, truth.height, corners, in_air);
  const auto used = std::count(air.used.begin(), air.used.end(), true);
  std::printf("in air: %zu views, %td used, RMS %.3f px; f %.2f %.2f, c %.2f %.2f, k1 %.4f\n", in_air.size(), used,
              air.total_rms_px, air.camera.params[0], air.camera.params[1], air.camera.params[2],
              air.camera.params[3], air.camera.params[4]);
  EXPECT_GE(used, static_cast<std::ptrdiff_t>(in_air.size()) - 3);  // only boards seen small and grazing left out
  for (std::size_t v = 0; v < in_air.size(); ++v) {
    if (!air.used[v]) {
      EXPECT_GT(air.rms_px[v], 2 * air.total_rms_px);  // the first fit's error: why it was left out
    }
  }
  EXPECT_LT(air.total_rms_px, 0.2);
  EXPECT_NEAR(air.camera.params[0], truth.params[0], 0.004 * truth.params[0]);
  EXPECT_NEAR(air.camera.params[2], truth.params[2], 1.0);
  EXPECT_NEAR(air.camera.params[4], truth.params[4], 0.01);

  Camera in_water = truth;
  in_water.housing.type = PortType::kFlat;
  in_water.housing.interface_distance = 0.03;
  in_water.housing.glass_thickness = 0.012;
  in_water.housing.interface_normal =
      Eigen::AngleAxisd(1.0 * kDegToRad, Eigen::Vector3d(1, 1, 0).normalized()) * Eigen::Vector3d::UnitZ();
  const std::vector<BoardView> views = DetectedViews(in_water, board, sim::BoardPoses(in_water, board, 20, 0.35, 1.6, 2));
  ASSERT_GE(views.size(), 16u);
  PortHousing nominal = in_water.housing;
  nominal.interface_distance = 0.02;
  nominal.interface_normal = Eigen::Vector3d::UnitZ();
  const CameraCalibration fitted = CalibrateHousing(air, in_air, nominal, corners, views);
  const PortHousing& found = fitted.camera.housing;
  const double normal_error = std::acos(std::min(1.0, found.interface_normal.dot(in_water.housing.interface_normal)));
  std::printf("FLAT_PORT: %zu views, RMS %.3f px; distance %.4f m, normal %.3f deg off\n", views.size(),
              fitted.total_rms_px, found.interface_distance, normal_error / kDegToRad);
  EXPECT_LT(fitted.total_rms_px, 0.2);
  EXPECT_NEAR(found.interface_distance, 0.03, 0.001);  // the target
  EXPECT_LT(normal_error, 0.5 * kDegToRad);           // the target
}

}  // namespace
}  // namespace uwsfm
