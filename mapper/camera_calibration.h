#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"

namespace uwsfm {

// One image's view of a calibration board: its detected corners, in the order of the board's
// corner list (row by row), in pixels.
struct BoardView {
  std::string name;
  std::vector<Eigen::Vector2d> corners;
};

struct CameraCalibration {
  Camera camera;
  std::vector<Rigid3d> cam_from_board;  // per view
  std::vector<double> rms_px;           // per view, of the corners' reprojection errors
  double total_rms_px = 0;              // over every corner
};

// The camera's intrinsics from views of the board in air: OpenCV's calibrateCamera for the
// perspective models (SIMPLE_PINHOLE and SIMPLE_RADIAL with one focal length, RADIAL with two
// radial terms, OPENCV's k1, k2, p1, p2), cv::fisheye::calibrate for OPENCV_FISHEYE. `board` is
// the corners in the board's frame (z = 0). Throws std::invalid_argument for fewer than three
// views or a view whose corners do not match the board's.
CameraCalibration CalibrateInAir(CameraModelId model, int width, int height, const std::vector<Eigen::Vector3d>& board,
                                 const std::vector<BoardView>& views);

// The port from views of the board in water, by least squares on the corners' reprojection
// errors (Ceres): the water views through the port and the air views (`air`, CalibrateInAir's
// result for `air_views`) without it, in one adjustment of the intrinsics, the port and every
// board pose, so that the intrinsics' errors are not taken into the port. Board poses in water
// are started by generalized P3P on the nominal port's rays. Fitted: a flat port's interface
// distance and normal, or a dome's decentring; the glass thickness, a dome's radius and the
// refractive indices are held at `nominal`'s, which also starts the fit. The result's poses
// and errors are the water views'. Throws std::invalid_argument for fewer than three views or a
// nominal housing that is not refractive.
CameraCalibration CalibrateHousing(const CameraCalibration& air, const std::vector<BoardView>& air_views,
                                   const PortHousing& nominal, const std::vector<Eigen::Vector3d>& board,
                                   const std::vector<BoardView>& views);

}  // namespace uwsfm
