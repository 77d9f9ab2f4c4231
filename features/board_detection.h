#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>

#include "core/calibration_board.h"

namespace uwsfm {

// The corners of a calibration board found in one image: which of BoardCorners(board) each is,
// and where, in pixels with COLMAP's convention (the centre of the top-left pixel at 0.5, 0.5).
struct BoardDetection {
  std::vector<int> corner_ids;
  std::vector<Eigen::Vector2d> pixels;
};

// The fewest ChArUco corners a view is kept with (and not all on one line): a pose and its
// share of the intrinsics need more than the four a homography does.
inline constexpr int kMinCharucoCorners = 8;

// A board's corners in a grayscale image, to sub-pixel accuracy: a chessboard's by OpenCV's
// sector-based detector (findChessboardCornersSB), all of them or none; a ChArUco board's from
// its ArUco markers (cv::aruco::detectMarkers, then interpolateCornersCharuco), the corners
// next to two markers found, at least kMinCharucoCorners. nullopt where the board is not found.
std::optional<BoardDetection> DetectBoard(const cv::Mat& gray, const CalibrationBoard& board);

// OpenCV's ChArUco board of the description (the squares one more than the inner corners).
// Throws std::invalid_argument for an unknown dictionary or one with fewer markers than the
// board's white squares.
cv::Ptr<cv::aruco::CharucoBoard> MakeCharucoBoard(const CalibrationBoard& board);

// The names of OpenCV's predefined ArUco dictionaries, for messages.
std::string ArucoDictionaryNames();

}  // namespace uwsfm
