#include "features/board_detection.h"

#include <opencv2/calib3d.hpp>

namespace uwsfm {

std::optional<std::vector<Eigen::Vector2d>> DetectChessboard(const cv::Mat& gray, int columns, int rows) {
  if (gray.empty() || gray.type() != CV_8UC1) return std::nullopt;
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY;
  if (!cv::findChessboardCornersSB(gray, cv::Size(columns, rows), corners, flags)) return std::nullopt;
  if (corners.size() != static_cast<std::size_t>(columns) * rows) return std::nullopt;
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(corners.size());
  // OpenCV puts pixel centres at integers.
  for (const cv::Point2f& corner : corners) pixels.emplace_back(corner.x + 0.5, corner.y + 0.5);
  return pixels;
}

}  // namespace uwsfm
