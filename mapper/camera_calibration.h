#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"

namespace uwsfm {

// One image's view of a calibration board: the corners detected, in pixels, and which of the
// board's corners (an index into its list) each is; all of a chessboard's, a ChArUco board's seen.
struct BoardView {
  std::string name;
  std::vector<int> corner_ids;
  std::vector<Eigen::Vector2d> corners;
};

struct CameraCalibration {
  Camera camera;
  std::vector<Rigid3d> cam_from_board;  // per view
  std::vector<double> rms_px;           // per view, of the corners' reprojection errors
  std::vector<bool> used;               // per view: false for one left out of the fit
  double total_rms_px = 0;              // over every corner of the views used
};

// A view in air whose corners' RMS error is more than this many times the median view's is
// left out and the camera fitted again without it: a board seen small and at a grazing angle,
// whose corners the detector places poorly, would otherwise pull the intrinsics.
inline constexpr double kViewRejectionRatio = 2.5;

// The camera's intrinsics from views of the board in air: OpenCV's calibrateCamera for the
// perspective models (SIMPLE_PINHOLE and SIMPLE_RADIAL with one focal length, RADIAL with two
// radial terms, OPENCV's k1, k2, p1, p2), cv::fisheye::calibrate for OPENCV_FISHEYE. `board` is
// the corners in the board's frame (z = 0). Views beyond kViewRejectionRatio are left out (their
// poses and errors those of the first fit). Throws std::invalid_argument for fewer than three
// views, or a view with fewer than six corners or a corner id not on the board.
CameraCalibration CalibrateInAir(CameraModelId model, int width, int height, const std::vector<Eigen::Vector3d>& board,
                                 const std::vector<BoardView>& views);

// The port from views of the board in water, by least squares on the corners' reprojection
// errors (Ceres): the water views through the port and the air views (`air`, CalibrateInAir's
// result for `air_views`; those it used) without it, in one adjustment of the intrinsics, the port and every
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
