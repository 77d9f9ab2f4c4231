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

// A board's corners in grayscale images, to sub-pixel accuracy: a chessboard's by OpenCV's
// sector-based detector (findChessboardCornersSB), all of them or none; a ChArUco board's from
// its ArUco markers (cv::aruco::detectMarkers, then interpolateCornersCharuco), the corners
// next to two markers found, at least kMinCharucoCorners. OpenCV's ChArUco board is made once,
// by the constructor (which throws MakeCharucoBoard's std::invalid_argument); Detect may be
// called from several threads at once.
class BoardDetector {
 public:
  explicit BoardDetector(const CalibrationBoard& board);
  // nullopt where the board is not found (or the image is empty or not 8-bit grayscale).
  std::optional<BoardDetection> Detect(const cv::Mat& gray) const;

 private:
  CalibrationBoard board_;
  cv::Ptr<cv::aruco::CharucoBoard> charuco_;  // for a ChArUco board
};

// OpenCV's ChArUco board of the description (the squares one more than the inner corners).
// Throws std::invalid_argument for an unknown dictionary or one with fewer markers than the
// board's white squares.
cv::Ptr<cv::aruco::CharucoBoard> MakeCharucoBoard(const CalibrationBoard& board);

// The names of OpenCV's predefined ArUco dictionaries, for messages.
std::string ArucoDictionaryNames();

}  // namespace uwsfm
